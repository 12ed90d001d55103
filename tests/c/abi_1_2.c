/* A program compiled against the 1.2 layout of dbtd_params (1.1's: it ends with zeta_p,
 * before axial_drive and omega_kick) keeps working with this library and keeps the results
 * it had: its struct is read and written only as far as its struct_size, the imposed ROP
 * is its drive and its steady start has no kick. Under ASan any access past the 1.2 struct
 * fails this rig. */
#include <math.h>
#include <stddef.h>

#include "check.h"

/* The 1.2 dbtd_params, field for field. */
typedef struct {
    size_t struct_size;
    double m, j, k_a, k_b, k_t, c_a, c_b, c_t, r, b, eps, sigma, zeta, mu, gamma, kappa, l_am,
        l_lm, d_ac, d_lc, k_p, c_contact;
    uint32_t n_blades, regen_order, angular_nodes;
    double dt;
    uint32_t model, lateral_cutting, start;
    double x0, y0, omega0, v0, w0, zeta_p;
} params_1_2;

int main(void) {
    CHECK(sizeof(params_1_2) == offsetof(dbtd_params, axial_drive));
    CHECK(offsetof(params_1_2, zeta_p) == offsetof(dbtd_params, zeta_p));

    params_1_2 old = {.struct_size = sizeof old};
    dbtd_params *p = (dbtd_params *)(void *)&old;
    CHECK_OK(dbtd_params_default(p));
    CHECK(old.struct_size == sizeof old);
    CHECK(old.zeta_p == 1.0 && old.w0 == 50e3);
    old.angular_nodes = 720;
    old.regen_order = 2;
    CHECK_OK(dbtd_params_validate(p));

    /* The fields it lacks read as the behaviour of 1.2: imposed ROP, no start kick. */
    double v = -1.0;
    CHECK_OK(dbtd_params_get(p, "axial_drive", &v));
    CHECK(v == 0.0);
    CHECK_OK(dbtd_params_get(p, "omega_kick", &v));
    CHECK(v == 0.0);
    /* Setting them to what the struct reads as is a no-op; anything else would be lost,
     * so it is refused and the struct is unchanged. */
    CHECK_OK(dbtd_params_set(p, "omega_kick", 0.0));
    params_1_2 before = old;
    CHECK_ERROR(dbtd_params_set(p, "omega_kick", 0.05), DBTD_STATUS_WRONG_STRUCT_SIZE,
                "omega_kick");
    CHECK_ERROR(dbtd_params_set(p, "axial_drive", 1.0), DBTD_STATUS_WRONG_STRUCT_SIZE,
                "axial_drive");
    CHECK(memcmp(&before, &old, sizeof old) == 0);
    CHECK_OK(dbtd_params_set(p, "k_t", 700.0));
    CHECK(old.k_t == 700.0);

    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(p, &m));
    CHECK_OK(dbtd_model_advance(m, 0.05));
    params_1_2 back = {.struct_size = sizeof back};
    CHECK_OK(dbtd_model_params(m, (dbtd_params *)(void *)&back));
    CHECK(back.struct_size == sizeof back && back.k_t == 700.0 && back.zeta_p == 1.0);

    /* The same model from the 1.3 struct with the imposed ROP and omega_kick = 0 is the
     * same model, bitwise; with the default kick it is another one. */
    dbtd_params full = {.struct_size = sizeof full};
    CHECK_OK(dbtd_params_default(&full));
    CHECK(full.omega_kick == 0.05 && full.axial_drive == DBTD_AXIAL_DRIVE_ROP);
    full.angular_nodes = 720;
    full.regen_order = 2;
    full.k_t = 700.0;
    full.omega_kick = 0.0;
    dbtd_model *n = NULL;
    CHECK_OK(dbtd_model_create(&full, &n));
    CHECK_OK(dbtd_model_advance(n, 0.05));
    full.omega_kick = 0.05;
    dbtd_model *k = NULL;
    CHECK_OK(dbtd_model_create(&full, &k));
    CHECK_OK(dbtd_model_advance(k, 0.05));
    dbtd_outputs a = {.struct_size = sizeof a}, b = {.struct_size = sizeof b},
                 c = {.struct_size = sizeof c};
    CHECK_OK(dbtd_model_outputs(m, &a));
    CHECK_OK(dbtd_model_outputs(n, &b));
    CHECK_OK(dbtd_model_outputs(k, &c));
    CHECK(a.theta == b.theta && a.z == b.z && a.tob == b.tob);
    CHECK(a.theta != c.theta);

    dbtd_model_free(m);
    dbtd_model_free(n);
    dbtd_model_free(k);
    printf("%lu checks passed\n", checks_passed);
    return 0;
}
