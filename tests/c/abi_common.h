/* What the old-layout rigs (abi_1_0.c, abi_1_2.c) share: the fields of dbtd_params as
 * released in 1.0, the one case both run, and the check that a model made from an old
 * struct is the model made from the current struct with the same values. */
#ifndef DBTD_TEST_ABI_COMMON_H
#define DBTD_TEST_ABI_COMMON_H

#include <stddef.h>

#include "check.h"

/* dbtd_params 1.0 after struct_size, field for field (later layouts append to it). */
#define PARAMS_1_0_FIELDS                                                                  \
    double m, j, k_a, k_b, k_t, c_a, c_b, c_t, r, b, eps, sigma, zeta, mu, gamma, kappa,   \
        l_am, l_lm, d_ac, d_lc, k_p, c_contact;                                            \
    uint32_t n_blades, regen_order, angular_nodes;                                         \
    double dt;                                                                             \
    uint32_t model, lateral_cutting, start;                                                \
    double x0, y0, omega0, v0, w0

/* The case of both rigs, set through the API so that it works on any layout: a coarse
 * profile (fast), regeneration order 2 and a softer torsional spring. */
static void abi_case(dbtd_params *p) {
    CHECK_OK(dbtd_params_set(p, "angular_nodes", 720.0));
    CHECK_OK(dbtd_params_set(p, "regen_order", 2.0));
    CHECK_OK(dbtd_params_set(p, "k_t", 700.0));
}

/* A model made from `p` and advanced by 50 ms. */
static dbtd_model *abi_advanced(const dbtd_params *p) {
    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(p, &m));
    CHECK_OK(dbtd_model_advance(m, 0.05));
    return m;
}

/* The current struct at its defaults with the case applied and omega_kick as given. */
static dbtd_params abi_current(double omega_kick) {
    dbtd_params full = {.struct_size = sizeof full};
    CHECK_OK(dbtd_params_default(&full));
    abi_case(&full);
    full.omega_kick = omega_kick;
    return full;
}

/* Whether two models are at the same state (bitwise, as far as these outputs show). */
static int abi_same(const dbtd_model *a, const dbtd_model *b) {
    dbtd_outputs x = {.struct_size = sizeof x}, y = {.struct_size = sizeof y};
    CHECK_OK(dbtd_model_outputs(a, &x));
    CHECK_OK(dbtd_model_outputs(b, &y));
    return x.theta == y.theta && x.z == y.z && x.tob == y.tob;
}

#endif
