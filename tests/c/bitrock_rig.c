/* A rig that owns its drill string: the lumped string of the model (Eq. 1) stepped here
 * in C by semi-implicit Euler, with the bit-rock interaction from dbtd_bitrock_* (loads,
 * stuck phase, commit). Stepped the way the library's own model steps, it must follow
 * dbtd_model step for step. Usage: bitrock_rig [steps [name=value ...]] */
#include <math.h>

#include "check.h"

/* A speed that would change sign within a step stops at zero; a held speed stays zero. */
static double advance_speed(double v, double a, double h, uint32_t held) {
    if (held) return 0.0;
    double v1 = v + h * a;
    if (v != 0.0 && v1 * v <= 0.0) return 0.0;
    return v1;
}

int main(int argc, char **argv) {
    long steps = argc > 1 ? atol(argv[1]) : 10000;
    dbtd_params p = {.struct_size = sizeof p};
    CHECK_OK(dbtd_params_default(&p));
    for (int a = 2; a < argc; a++) {
        char name[64];
        const char *eq = strchr(argv[a], '=');
        CHECK(eq != NULL && (size_t)(eq - argv[a]) < sizeof name);
        memcpy(name, argv[a], (size_t)(eq - argv[a]));
        name[eq - argv[a]] = '\0';
        CHECK_OK(dbtd_params_set(&p, name, atof(eq + 1)));
    }
    dbtd_model *model = NULL;
    CHECK_OK(dbtd_model_create(&p, &model));

    /* The string starts where the model starts; top drive and hook at 0. */
    dbtd_outputs o = {.struct_size = sizeof o};
    CHECK_OK(dbtd_model_outputs(model, &o));
    dbtd_kinematics k = {.struct_size = sizeof k, .x = o.x, .y = o.y, .z = o.z, .theta = o.theta,
                         .vx = o.vx, .vy = o.vy, .vz = o.vz, .omega = o.omega};
    double phi = 0.0, z_hook = 0.0;
    const double h = p.dt;
    dbtd_bitrock *bit = NULL;
    CHECK_OK(dbtd_bitrock_create(&p, k.theta, k.z, &bit));

    /* The loads at the start are the model's. */
    dbtd_loads l = {.struct_size = sizeof l};
    double f_drive = p.w0 - p.c_a * (k.vz - p.v0) - p.k_a * (k.z - z_hook);
    double t_drive = -p.c_t * (k.omega - p.omega0) - p.k_t * (k.theta - phi);
    CHECK_OK(dbtd_bitrock_evaluate(bit, &k, f_drive, t_drive, &l));
    CHECK(l.fz == o.wob && l.tb == o.tob && l.fx == o.fx);

    long stuck_steps = 0, first_diff = -1;
    double max_rel = 0.0;
    for (long i = 0; i < steps; i++) {
        f_drive = p.w0 - p.c_a * (k.vz - p.v0) - p.k_a * (k.z - z_hook);
        t_drive = -p.c_t * (k.omega - p.omega0) - p.k_t * (k.theta - phi);
        CHECK_OK(dbtd_bitrock_evaluate(bit, &k, f_drive, t_drive, &l));
        dbtd_kinematics k1 = k;
        k1.vz = advance_speed(k.vz, (f_drive - l.fz) / p.m, h, l.held_axial);
        k1.omega = advance_speed(k.omega, (t_drive - l.tb) / p.j, h, l.held_rotation);
        if (p.model == DBTD_MODEL_KIND_DBTD) {
            k1.vx = k.vx + h * (-p.c_b * k.vx - p.k_b * k.x - l.fx) / p.m;
            k1.vy = k.vy + h * (-p.c_b * k.vy - p.k_b * k.y - l.fy) / p.m;
            k1.x = k.x + h * k1.vx;
            k1.y = k.y + h * k1.vy;
        }
        k1.z = k.z + h * k1.vz;
        k1.theta = k.theta + h * k1.omega;
        phi += 0.5 * h * (p.omega0 + p.omega0);
        z_hook += 0.5 * h * (p.v0 + p.v0);
        CHECK_OK(dbtd_bitrock_commit(bit, &k, &k1));
        k = k1;
        stuck_steps += k.omega == 0.0;

        CHECK_OK(dbtd_model_step(model));
        CHECK_OK(dbtd_model_outputs(model, &o));
        double mine[8] = {k.x, k.y, k.z, k.theta, k.vx, k.vy, k.vz, k.omega};
        double theirs[8] = {o.x, o.y, o.z, o.theta, o.vx, o.vy, o.vz, o.omega};
        for (int v = 0; v < 8; v++) {
            double scale = fmax(fabs(theirs[v]), 1e-6);
            double rel = fabs(mine[v] - theirs[v]) / scale;
            if (rel > max_rel) max_rel = rel;
            if (mine[v] != theirs[v] && first_diff < 0) first_diff = i;
        }
    }
    /* Per-blade depths at the final state agree with the model's. */
    double da[16], dl[16], ma[16], ml[16];
    size_t n = 0, nm = 0;
    CHECK_OK(dbtd_bitrock_depths(bit, &k, da, dl, 16, &n));
    CHECK_OK(dbtd_model_blade_depths(model, ma, ml, 16, &nm));
    CHECK(n == 4 && nm == 4);
    for (size_t b = 0; b < n; b++) {
        CHECK(fabs(da[b] - ma[b]) <= 1e-9 * fmax(fabs(ma[b]), 1e-6));
        CHECK(dl[b] == ml[b] || fabs(dl[b] - ml[b]) <= 1e-9 * fmax(fabs(ml[b]), 1e-6));
    }
    /* The committed steps count the model's lateral contact events (bitwise-equal
       kinematics: the same count; otherwise within a few). */
    uint64_t events = 0;
    uint32_t blades = 0;
    CHECK_OK(dbtd_bitrock_contacts(bit, &events, &blades));
    printf("contact_events=%llu model_contact_events=%llu\n", (unsigned long long)events,
           (unsigned long long)o.contact_events);
    if (first_diff < 0) CHECK(events == o.contact_events && blades == o.blades_in_contact);
    printf("steps=%ld\nstuck_steps=%ld\nmax_relative_difference=%.3g\nfirst_bitwise_difference=%ld\n",
           steps, stuck_steps, max_rel, first_diff);
    CHECK(max_rel < 1e-9);
    dbtd_bitrock_free(bit);
    dbtd_model_free(model);
    printf("bitrock_rig: %lu checks passed\n", checks_passed);
    return 0;
}
