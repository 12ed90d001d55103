/* A program compiled against the 1.0 layout of dbtd_params (no zeta_p, 264 bytes on
 * LP64) keeps working with this library: its struct is read and written only as far as
 * its struct_size, and the fields it lacks take their defaults (no start kick: the
 * start 1.0 had). Under ASan any access past the 1.0 struct fails this rig. */
#include "abi_common.h"

/* The 1.0 dbtd_params. */
typedef struct {
    size_t struct_size;
    PARAMS_1_0_FIELDS;
} params_1_0;

int main(void) {
    CHECK(sizeof(params_1_0) == offsetof(dbtd_params, zeta_p));
    CHECK(offsetof(params_1_0, w0) == offsetof(dbtd_params, w0));

    params_1_0 old = {.struct_size = sizeof old};
    dbtd_params *p = (dbtd_params *)(void *)&old;
    CHECK_OK(dbtd_params_default(p));
    CHECK(old.struct_size == sizeof old);
    CHECK(old.m == 4.2e4 && old.n_blades == 4 && old.w0 == 50e3);
    abi_case(p);
    CHECK(old.k_t == 700.0 && old.angular_nodes == 720 && old.regen_order == 2);
    CHECK_OK(dbtd_params_validate(p));

    /* The missing field reads as its default. */
    double zeta_p = -1.0;
    CHECK_OK(dbtd_params_get(p, "zeta_p", &zeta_p));
    CHECK(zeta_p == 1.0);
    /* A value for the field it lacks would be lost: refused, not dropped silently. */
    CHECK_ERROR(dbtd_params_set(p, "zeta_p", 0.0), DBTD_STATUS_WRONG_STRUCT_SIZE, "zeta_p");
    CHECK_OK(dbtd_params_set(p, "zeta_p", 1.0));

    dbtd_model *m = abi_advanced(p);
    params_1_0 back = {.struct_size = sizeof back};
    CHECK_OK(dbtd_model_params(m, (dbtd_params *)(void *)&back));
    CHECK(back.struct_size == sizeof back && back.k_t == 700.0 && back.angular_nodes == 720);

    /* The same model from the current struct with zeta_p at its default and no start kick
     * (what a 1.0 struct reads as) is the same model. */
    dbtd_params full = abi_current(0.0);
    dbtd_model *n = abi_advanced(&full);
    CHECK(abi_same(m, n));

    /* Smaller than any released layout is still refused. */
    old.struct_size = sizeof old - 8;
    CHECK_ERROR(dbtd_params_validate(p), DBTD_STATUS_WRONG_STRUCT_SIZE, "264");

    dbtd_model_free(m);
    dbtd_model_free(n);
    printf("%lu checks passed\n", checks_passed);
    return 0;
}
