/* A program compiled against the 1.0 layout of dbtd_params (no zeta_p, 264 bytes on
 * LP64) keeps working with this library: its struct is read and written only as far as
 * its struct_size, and the fields it lacks take their defaults (no start kick: the
 * start 1.0 had). Under ASan any access past
 * the 1.0 struct fails this rig. */
#include <math.h>
#include <stddef.h>

#include "check.h"

/* The 1.0 dbtd_params, field for field. */
typedef struct {
    size_t struct_size;
    double m, j, k_a, k_b, k_t, c_a, c_b, c_t, r, b, eps, sigma, zeta, mu, gamma, kappa, l_am,
        l_lm, d_ac, d_lc, k_p, c_contact;
    uint32_t n_blades, regen_order, angular_nodes;
    double dt;
    uint32_t model, lateral_cutting, start;
    double x0, y0, omega0, v0, w0;
} params_1_0;

int main(void) {
    CHECK(sizeof(params_1_0) == offsetof(dbtd_params, zeta_p));
    CHECK(offsetof(params_1_0, w0) == offsetof(dbtd_params, w0));

    params_1_0 old = {.struct_size = sizeof old};
    dbtd_params *p = (dbtd_params *)(void *)&old;
    CHECK_OK(dbtd_params_default(p));
    CHECK(old.struct_size == sizeof old);
    CHECK(old.m == 4.2e4 && old.n_blades == 4 && old.w0 == 50e3);
    old.angular_nodes = 720;
    old.regen_order = 2;
    CHECK_OK(dbtd_params_validate(p));

    /* The missing field reads as its default. */
    double zeta_p = -1.0;
    CHECK_OK(dbtd_params_get(p, "zeta_p", &zeta_p));
    CHECK(zeta_p == 1.0);
    CHECK_OK(dbtd_params_set(p, "k_t", 700.0));
    CHECK(old.k_t == 700.0);
    /* A value for the field it lacks would be lost: refused, not dropped silently. */
    CHECK_ERROR(dbtd_params_set(p, "zeta_p", 0.0), DBTD_STATUS_WRONG_STRUCT_SIZE, "zeta_p");
    CHECK_OK(dbtd_params_set(p, "zeta_p", 1.0));

    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(p, &m));
    CHECK_OK(dbtd_model_advance(m, 0.05));
    params_1_0 back = {.struct_size = sizeof back};
    CHECK_OK(dbtd_model_params(m, (dbtd_params *)(void *)&back));
    CHECK(back.struct_size == sizeof back && back.k_t == 700.0 && back.angular_nodes == 720);

    /* The same model from the current struct with zeta_p at its default and no start kick
     * (what a 1.0 struct reads as) is the same model. */
    dbtd_params full = {.struct_size = sizeof full};
    CHECK_OK(dbtd_params_default(&full));
    full.omega_kick = 0.0;
    full.angular_nodes = 720;
    full.regen_order = 2;
    full.k_t = 700.0;
    dbtd_model *n = NULL;
    CHECK_OK(dbtd_model_create(&full, &n));
    CHECK_OK(dbtd_model_advance(n, 0.05));
    dbtd_outputs a = {.struct_size = sizeof a}, b = {.struct_size = sizeof b};
    CHECK_OK(dbtd_model_outputs(m, &a));
    CHECK_OK(dbtd_model_outputs(n, &b));
    CHECK(a.theta == b.theta && a.z == b.z && a.tob == b.tob);

    /* Smaller than any released layout is still refused. */
    old.struct_size = sizeof old - 8;
    CHECK_ERROR(dbtd_params_validate(p), DBTD_STATUS_WRONG_STRUCT_SIZE, "264");

    dbtd_model_free(m);
    dbtd_model_free(n);
    printf("%lu checks passed\n", checks_passed);
    return 0;
}
