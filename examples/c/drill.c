/* Example: drive the dbtd model from C. Runs 20 s at 40 r/min, 18 m/h, 50 kN, then
 * raises the top-drive speed to 120 r/min for 10 s, printing the bit speed, weight on bit
 * and torque on bit once a second, and the mean rate of penetration of each phase.
 * Build and run: make -C examples/c */
#include <stdio.h>
#include <stdlib.h>

#include "dbtd.h"

/* Prints the library's message and exits if a call failed. */
static void check(dbtd_status status, const char *what) {
    if (status != DBTD_STATUS_OK) {
        fprintf(stderr, "%s failed: %s: %s\n", what, dbtd_status_name(status), dbtd_last_error_message());
        exit(1);
    }
}

static double run_phase(dbtd_model *model, double seconds) {
    dbtd_outputs o = {.struct_size = sizeof o};
    check(dbtd_model_outputs(model, &o), "dbtd_model_outputs");
    const double t0 = o.time, z0 = o.z;
    for (int i = 1; i <= (int)seconds; i++) {
        check(dbtd_model_advance_to(model, t0 + i), "dbtd_model_advance_to");
        check(dbtd_model_outputs(model, &o), "dbtd_model_outputs");
        printf("%6.1f s  %7.2f r/min  WOB %7.2f kN  TOB %6.3f kN.m%s\n", o.time, o.rpm, o.wob * 1e-3,
               o.tob * 1e-3, o.stuck ? "  (stuck)" : "");
    }
    return (o.z - z0) / (o.time - t0) * 3600.0;
}

int main(void) {
    const double rpm = 3.14159265358979323846 / 30.0;
    if (dbtd_version() / 1000000 != DBTD_VERSION_MAJOR || dbtd_version() < DBTD_VERSION) {
        fprintf(stderr, "libdbtd %s is not compatible with this header\n", dbtd_version_string());
        return 1;
    }
    printf("dbtd %s\n", dbtd_version_string());

    dbtd_params params = {.struct_size = sizeof params};
    check(dbtd_params_default(&params), "dbtd_params_default");
    /* Fields can be set directly or by name. */
    check(dbtd_params_set(&params, "w0", 50e3), "dbtd_params_set");
    params.lateral_cutting = 1;
    check(dbtd_params_validate(&params), "dbtd_params_validate");

    dbtd_model *model = NULL;
    check(dbtd_model_create(&params, &model), "dbtd_model_create");
    double rop1 = run_phase(model, 20.0);
    check(dbtd_model_set_inputs(model, 120.0 * rpm, params.v0, params.w0), "dbtd_model_set_inputs");
    double rop2 = run_phase(model, 10.0);
    printf("mean ROP: %.2f m/h at 40 r/min, %.2f m/h at 120 r/min\n", rop1, rop2);

    /* Errors are statuses with a message, never crashes. */
    dbtd_status s = dbtd_model_advance(model, -1.0);
    printf("advance(-1): %s (%s)\n", dbtd_status_name(s), dbtd_last_error_message());
    dbtd_model_free(model);
    return 0;
}
