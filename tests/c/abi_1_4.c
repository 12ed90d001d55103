/* A program compiled against the 1.4 layout of dbtd_params (it ends with the blade angles,
 * before lateral_stick of 1.5) keeps working with this library and keeps the results it
 * had: its struct is read and written only as far as its struct_size, and its bit keeps
 * the penalty wall of Eq. 9 whatever the library's default. A 1.5 program chooses the wall
 * with lateral_stick. Under ASan any access past the 1.4 struct fails this rig. */
#include <stddef.h>

#include "check.h"

/* The 1.4 dbtd_params, field for field. */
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
    double blade_angle_deg[16];
} params_1_4;

int main(void) {
    CHECK(sizeof(params_1_4) == offsetof(dbtd_params, lateral_stick));
    CHECK(offsetof(params_1_4, blade_angle_deg) == offsetof(dbtd_params, blade_angle_deg));
    CHECK(DBTD_VERSION >= 1005000);

    params_1_4 old = {.struct_size = sizeof old};
    dbtd_params *p = (dbtd_params *)(void *)&old;
    CHECK_OK(dbtd_params_default(p));
    CHECK(old.struct_size == sizeof old && old.omega_kick == 0.05);
    old.angular_nodes = 720;
    old.regen_order = 2;
    CHECK_OK(dbtd_params_validate(p));

    /* The switch it lacks reads as 0 (the penalty wall); setting it to 0 is a no-op, 1
     * would be lost, so it is refused and the struct is unchanged. */
    double v = -1.0;
    CHECK_OK(dbtd_params_get(p, "lateral_stick", &v));
    CHECK(v == 0.0);
    CHECK_OK(dbtd_params_set(p, "lateral_stick", 0.0));
    params_1_4 before = old;
    CHECK_ERROR(dbtd_params_set(p, "lateral_stick", 1.0), DBTD_STATUS_WRONG_STRUCT_SIZE,
                "lateral_stick");
    CHECK(memcmp(&before, &old, sizeof old) == 0);

    /* Its model runs with the penalty wall: the same as a 1.5 struct with lateral_stick = 0,
     * bitwise, and the model's parameters written back stop at its size. */
    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(p, &m));
    CHECK_OK(dbtd_model_advance(m, 0.05));
    params_1_4 back = {.struct_size = sizeof back};
    CHECK_OK(dbtd_model_params(m, (dbtd_params *)(void *)&back));
    CHECK(back.struct_size == sizeof back && back.angular_nodes == 720);

    dbtd_params full = {.struct_size = sizeof full};
    CHECK_OK(dbtd_params_default(&full));
    full.angular_nodes = 720;
    full.regen_order = 2;
    full.lateral_stick = 0;
    dbtd_model *n = NULL;
    CHECK_OK(dbtd_model_create(&full, &n));
    CHECK_OK(dbtd_model_advance(n, 0.05));
    dbtd_outputs a = {.struct_size = sizeof a}, b = {.struct_size = sizeof b};
    CHECK_OK(dbtd_model_outputs(m, &a));
    CHECK_OK(dbtd_model_outputs(n, &b));
    CHECK(a.theta == b.theta && a.z == b.z && a.x == b.x && a.y == b.y && a.tob == b.tob);
    dbtd_params full_back = {.struct_size = sizeof full_back};
    CHECK_OK(dbtd_model_params(n, &full_back));
    CHECK(full_back.lateral_stick == 0);

    /* A 1.5 struct turns the rigid wall on; a switch that is neither 0 nor 1 is refused,
     * and the bit-rock interaction alone refuses the wall (it cannot stop the bit). */
    full.lateral_stick = 1;
    CHECK_OK(dbtd_params_validate(&full));
    dbtd_model *k = NULL;
    CHECK_OK(dbtd_model_create(&full, &k));
    CHECK_OK(dbtd_model_advance(k, 0.05));
    CHECK_OK(dbtd_model_params(k, &full_back));
    CHECK(full_back.lateral_stick == 1);
    dbtd_bitrock *bit = NULL;
    CHECK_ERROR(dbtd_bitrock_create(&full, 0.0, 0.0, &bit), DBTD_STATUS_PARAM_OUT_OF_RANGE,
                "lateral_stick");
    CHECK(bit == NULL);
    full.lateral_stick = 2;
    CHECK(dbtd_params_validate(&full) != DBTD_STATUS_OK);

    dbtd_model_free(m);
    dbtd_model_free(n);
    dbtd_model_free(k);
    printf("%lu checks passed\n", checks_passed);
    return 0;
}
