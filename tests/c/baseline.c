/* Baseline run through the C API: 40 r/min, 18 m/h, 50 kN (the default parameters, DBTD
 * with lateral cutting), read after every internal step like the Rust core's run summary
 * (second half of the run, torsional spectrum from 10 ms means). Prints the
 * summary as key=value lines for the Rust test to compare with the core.
 * Usage: baseline [duration_s [name=value ...]] (parameter overrides, by name) */
#include <math.h>

#include "check.h"

int main(int argc, char **argv) {
    double duration = argc > 1 ? atof(argv[1]) : 30.0;
    CHECK(duration > 0.0);

    dbtd_params p = {.struct_size = sizeof p};
    CHECK_OK(dbtd_params_default(&p));
    CHECK(fabs(p.omega0 - 40.0 * TEST_PI / 30.0) < 1e-12);
    CHECK(fabs(p.v0 - 18.0 / 3600.0) < 1e-15);
    CHECK(p.w0 == 50e3);
    CHECK(p.lateral_cutting == 1);
    for (int a = 2; a < argc; a++) {
        char name[64];
        const char *eq = strchr(argv[a], '=');
        CHECK(eq != NULL && (size_t)(eq - argv[a]) < sizeof name);
        memcpy(name, argv[a], (size_t)(eq - argv[a]));
        name[eq - argv[a]] = '\0';
        CHECK_OK(dbtd_params_set(&p, name, atof(eq + 1)));
    }

    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(&p, &m));
    CHECK(m != NULL);

    const double sample = p.dt;
    const long n_samples = lround(duration / sample);
    const double window_start = 0.5 * duration;
    const long per_block = lround(0.01 / sample);
    double *omega = malloc(sizeof(double) * (size_t)(n_samples + 1));
    double *means = malloc(sizeof(double) * (size_t)(n_samples / per_block + 1));
    CHECK(omega != NULL && means != NULL);
    long n_means = 0, in_block = 0;
    double block_sum = 0.0;
    long in_window = 0, stuck = 0;
    double t0 = 0.0, z0 = 0.0, theta0 = 0.0;
    uint64_t events0 = 0;
    dbtd_outputs o = {.struct_size = sizeof o};
    for (long i = 0; i <= n_samples; i++) {
        if (i > 0) CHECK_OK(dbtd_model_advance_to(m, (double)i * sample));
        CHECK_OK(dbtd_model_outputs(m, &o));
        if (o.time + 1e-9 >= window_start) {
            if (in_window == 0) {
                t0 = o.time;
                z0 = o.z;
                theta0 = o.theta;
                events0 = o.contact_events;
            }
            omega[in_window++] = o.omega;
            stuck += o.stuck != 0;
            block_sum += o.omega;
            if (++in_block == per_block) {
                means[n_means++] = block_sum / (double)in_block;
                block_sum = 0.0;
                in_block = 0;
            }
        }
    }
    double window = o.time - t0;
    double mean_rop = (o.z - z0) / window * 3600.0;
    double mean_rpm = (o.theta - theta0) / window * 30.0 / TEST_PI;
    double stick_fraction = (double)stuck / (double)in_window;

    double f = 0.0;
    CHECK_OK(dbtd_dominant_frequency(means, (size_t)n_means, (double)per_block * sample, &f));
    dbtd_stick_slip ss = {.struct_size = sizeof ss};
    double lvii = 0.0;
    if (f > 0.0) {
        CHECK_OK(dbtd_stick_slip_indices(omega, (size_t)in_window, sample, f, p.omega0, &ss));
        CHECK_OK(dbtd_lvii(o.contact_events - events0, window, f, &lvii));
    }

    printf("duration=%.17g\n", o.time);
    printf("window_start=%.17g\n", t0);
    printf("mean_rop_m_per_h=%.17g\n", mean_rop);
    printf("mean_rpm=%.17g\n", mean_rpm);
    printf("stick_fraction=%.17g\n", stick_fraction);
    printf("f_torsional_hz=%.17g\n", f);
    printf("ssi=%.17g\n", ss.ssi);
    printf("ssfi=%.17g\n", ss.ssfi);
    printf("lvii=%.17g\n", lvii);
    printf("contact_events=%llu\n", (unsigned long long)(o.contact_events - events0));

    /* Physics-derived facts that hold for any correct run of 30 s or more. */
    if (duration >= 30.0 && p.omega0 == 40.0 * TEST_PI / 30.0) {
        CHECK(fabs(mean_rop - 18.0) / 18.0 < 0.04); /* 15 s window: 4.5 stick-slip cycles */
        CHECK(fabs(mean_rpm - 40.0) / 40.0 < 0.05);
    }
    free(omega);
    free(means);
    dbtd_model_free(m);
    printf("baseline: %lu checks passed\n", checks_passed);
    return 0;
}
