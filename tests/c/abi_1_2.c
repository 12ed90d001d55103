/* A program compiled against the 1.2 layout of dbtd_params (1.1's: it ends with zeta_p,
 * before axial_drive and omega_kick) keeps working with this library and keeps the results
 * it had: its struct is read and written only as far as its struct_size, the imposed ROP
 * is its drive and its steady start has no kick. Under ASan any access past the 1.2 struct
 * fails this rig. */
#include "abi_common.h"

/* The 1.2 dbtd_params. */
typedef struct {
    size_t struct_size;
    PARAMS_1_0_FIELDS;
    double zeta_p;
} params_1_2;

int main(void) {
    CHECK(sizeof(params_1_2) == offsetof(dbtd_params, axial_drive));
    CHECK(offsetof(params_1_2, zeta_p) == offsetof(dbtd_params, zeta_p));

    params_1_2 old = {.struct_size = sizeof old};
    dbtd_params *p = (dbtd_params *)(void *)&old;
    CHECK_OK(dbtd_params_default(p));
    CHECK(old.struct_size == sizeof old);
    CHECK(old.zeta_p == 1.0 && old.w0 == 50e3);
    abi_case(p);
    CHECK(old.k_t == 700.0 && old.angular_nodes == 720 && old.regen_order == 2);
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

    dbtd_model *m = abi_advanced(p);
    params_1_2 back = {.struct_size = sizeof back};
    CHECK_OK(dbtd_model_params(m, (dbtd_params *)(void *)&back));
    CHECK(back.struct_size == sizeof back && back.k_t == 700.0 && back.zeta_p == 1.0);

    /* The same model from the 1.3 struct with the imposed ROP and omega_kick = 0 is the
     * same model, bitwise; with the default kick it is another one. */
    dbtd_params defaults = {.struct_size = sizeof defaults};
    CHECK_OK(dbtd_params_default(&defaults));
    CHECK(defaults.omega_kick == 0.05 && defaults.axial_drive == DBTD_AXIAL_DRIVE_ROP);
    dbtd_params full = abi_current(0.0);
    dbtd_model *n = abi_advanced(&full);
    full = abi_current(0.05);
    dbtd_model *k = abi_advanced(&full);
    CHECK(abi_same(m, n));
    CHECK(!abi_same(m, k));

    dbtd_model_free(m);
    dbtd_model_free(n);
    dbtd_model_free(k);
    printf("%lu checks passed\n", checks_passed);
    return 0;
}
