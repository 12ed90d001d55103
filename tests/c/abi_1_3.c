/* A program compiled against the 1.3 layout of dbtd_params (it ends with omega_kick, before
 * the blade angles of 1.4) keeps working with this library and keeps the results it had:
 * its struct is read and written only as far as its struct_size, and its blades are
 * equally spaced. A 1.4 program places the blades with blade_angle_deg[]. Under ASan any
 * access past the 1.3 struct fails this rig. */
#include <math.h>
#include <stddef.h>

#include "check.h"

/* The 1.3 dbtd_params, field for field. */
typedef struct {
    size_t struct_size;
    double m, j, k_a, k_b, k_t, c_a, c_b, c_t, r, b, eps, sigma, zeta, mu, gamma, kappa, l_am,
        l_lm, d_ac, d_lc, k_p, c_contact;
    uint32_t n_blades, regen_order, angular_nodes;
    double dt;
    uint32_t model, lateral_cutting, start;
    double x0, y0, omega0, v0, w0, zeta_p;
    uint32_t axial_drive;
    double omega_kick;
} params_1_3;

int main(void) {
    CHECK(sizeof(params_1_3) == offsetof(dbtd_params, blade_angle_deg));
    CHECK(offsetof(params_1_3, omega_kick) == offsetof(dbtd_params, omega_kick));
    CHECK(DBTD_VERSION >= 1004000);

    params_1_3 old = {.struct_size = sizeof old};
    dbtd_params *p = (dbtd_params *)(void *)&old;
    CHECK_OK(dbtd_params_default(p));
    CHECK(old.struct_size == sizeof old && old.omega_kick == 0.05);
    old.angular_nodes = 720;
    old.regen_order = 2;
    CHECK_OK(dbtd_params_validate(p));

    /* The angles it lacks read as equal spacing (all 0); setting one to 0 is a no-op, any
     * other value would be lost, so it is refused and the struct is unchanged. */
    double v = -1.0;
    CHECK_OK(dbtd_params_get(p, "blade_angle_deg[2]", &v));
    CHECK(v == 0.0);
    CHECK_OK(dbtd_params_set(p, "blade_angle_deg[2]", 0.0));
    params_1_3 before = old;
    CHECK_ERROR(dbtd_params_set(p, "blade_angle_deg[2]", 85.0), DBTD_STATUS_WRONG_STRUCT_SIZE,
                "blade_angle_deg[2]");
    CHECK(memcmp(&before, &old, sizeof old) == 0);

    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(p, &m));
    CHECK_OK(dbtd_model_advance(m, 0.05));
    params_1_3 back = {.struct_size = sizeof back};
    CHECK_OK(dbtd_model_params(m, (dbtd_params *)(void *)&back));
    CHECK(back.struct_size == sizeof back && back.omega_kick == 0.05 && back.angular_nodes == 720);

    /* The 1.4 struct with equal angles given is the same model, bitwise; with the blades at
     * 0/85/180/275 degrees (on the 720-node grid: 2 nodes per degree) it is another one. */
    dbtd_params full = {.struct_size = sizeof full};
    CHECK_OK(dbtd_params_default(&full));
    for (int i = 0; i < 16; i++) {
        CHECK(full.blade_angle_deg[i] == 0.0);
    }
    full.angular_nodes = 720;
    full.regen_order = 2;
    const double quarter[4] = {0.0, 90.0, 180.0, 270.0};
    const double unequal[4] = {0.0, 85.0, 180.0, 275.0};
    for (int i = 0; i < 4; i++) {
        full.blade_angle_deg[i] = quarter[i];
    }
    dbtd_model *n = NULL;
    CHECK_OK(dbtd_model_create(&full, &n));
    CHECK_OK(dbtd_model_advance(n, 0.05));
    for (int i = 0; i < 4; i++) {
        full.blade_angle_deg[i] = unequal[i];
    }
    CHECK_OK(dbtd_params_validate(&full));
    dbtd_model *k = NULL;
    CHECK_OK(dbtd_model_create(&full, &k));
    CHECK_OK(dbtd_model_advance(k, 0.05));
    dbtd_outputs a = {.struct_size = sizeof a}, b = {.struct_size = sizeof b},
                 c = {.struct_size = sizeof c};
    CHECK_OK(dbtd_model_outputs(m, &a));
    CHECK_OK(dbtd_model_outputs(n, &b));
    CHECK_OK(dbtd_model_outputs(k, &c));
    CHECK(a.theta == b.theta && a.z == b.z && a.tob == b.tob);
    /* Blade 2's leading gap is 95 degrees, blade 1's 85: it cuts deeper. */
    double d_a[4], d_l[4];
    size_t blades = 0;
    CHECK_OK(dbtd_model_blade_depths(m, d_a, d_l, 4, &blades));
    CHECK(blades == 4 && d_a[1] == d_a[0]);
    CHECK_OK(dbtd_model_blade_depths(k, d_a, d_l, 4, &blades));
    CHECK(d_a[1] > d_a[0] * 1.1);

    /* A bad layout is refused with a message naming the blade. */
    full.blade_angle_deg[2] = 80.0;
    CHECK_ERROR(dbtd_params_validate(&full), DBTD_STATUS_PARAM_OUT_OF_RANGE,
                "blade_angle_deg[3] = 80");
    full.blade_angle_deg[2] = 180.0;
    full.blade_angle_deg[3] = 0.0;
    CHECK_ERROR(dbtd_params_validate(&full), DBTD_STATUS_PARAM_OUT_OF_RANGE, "n_blades = 4");
    CHECK_ERROR(dbtd_params_set(&full, "blade_angle_deg[17]", 1.0), DBTD_STATUS_UNKNOWN_PARAMETER,
                "blade_angle_deg[17]");

    dbtd_model_free(m);
    dbtd_model_free(n);
    dbtd_model_free(k);
    printf("%lu checks passed\n", checks_passed);
    return 0;
}
