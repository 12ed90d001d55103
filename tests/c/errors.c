/* Every error path of the C API returns its status and a message, never crashes. */
#include <math.h>
#include <stddef.h>

#include "check.h"

static dbtd_params defaults(void) {
    dbtd_params p = {.struct_size = sizeof p};
    CHECK_OK(dbtd_params_default(&p));
    /* A coarse grid keeps model creation cheap; the error paths do not depend on it. */
    p.angular_nodes = 720;
    p.regen_order = 2;
    return p;
}

static void check_version_and_messages(void) {
    CHECK(dbtd_version() == DBTD_VERSION);
    CHECK(dbtd_version() / 1000000 == DBTD_VERSION_MAJOR);
    char api[32];
    snprintf(api, sizeof api, "%d.%d.%d ", DBTD_VERSION_MAJOR, DBTD_VERSION_MINOR,
             DBTD_VERSION_PATCH);
    CHECK(strncmp(dbtd_version_string(), api, strlen(api)) == 0);
    CHECK(strcmp(dbtd_status_name(DBTD_STATUS_OK), "DBTD_STATUS_OK") == 0);
    CHECK(strcmp(dbtd_status_name(DBTD_STATUS_PANIC), "DBTD_STATUS_PANIC") == 0);
    CHECK(strcmp(dbtd_status_name(999), "DBTD_STATUS_UNKNOWN") == 0);
    CHECK(strcmp(dbtd_status_name(-3), "DBTD_STATUS_UNKNOWN") == 0);

    /* A success leaves no message; a failure names the function and the argument. */
    dbtd_params p = defaults();
    CHECK_OK(dbtd_params_validate(&p));
    CHECK(strcmp(dbtd_last_error_message(), "") == 0);
    CHECK_ERROR(dbtd_params_validate(NULL), DBTD_STATUS_NULL_POINTER, "dbtd_params_validate");
    CHECK(strstr(dbtd_last_error_message(), "params") != NULL);

    /* Copying the message: exact size, too small, query with NULL. */
    size_t len = 0;
    char big[256], small[8];
    CHECK_OK(dbtd_last_error_copy(big, sizeof big, &len));
    CHECK(len == strlen(big) && len > sizeof small);
    CHECK(strcmp(big, dbtd_last_error_message()) == 0); /* the copy kept the message */
    CHECK_STATUS(dbtd_last_error_copy(small, sizeof small, &len), DBTD_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == strlen(big) && strlen(small) == sizeof small - 1);
    CHECK(strncmp(small, big, sizeof small - 1) == 0);
    CHECK_STATUS(dbtd_last_error_copy(NULL, 0, &len), DBTD_STATUS_BUFFER_TOO_SMALL);
    CHECK(len == strlen(big));
    CHECK_STATUS(dbtd_last_error_copy(big, sizeof big, NULL), DBTD_STATUS_NULL_POINTER);
    CHECK_STATUS(dbtd_last_error_copy(NULL, 10, &len), DBTD_STATUS_NULL_POINTER);
    CHECK_OK(dbtd_params_validate(&p));
    CHECK_OK(dbtd_last_error_copy(big, sizeof big, &len));
    CHECK(len == 0 && big[0] == '\0');
}

static void check_struct_sizes(void) {
    dbtd_params p = defaults();
    dbtd_params q = p;
    q.struct_size = 0;
    CHECK_ERROR(dbtd_params_validate(&q), DBTD_STATUS_WRONG_STRUCT_SIZE, "struct_size");
    /* The 1.0 layout (without zeta_p) is accepted (tests/c/abi_1_0.c); less is not. */
    q.struct_size = offsetof(dbtd_params, zeta_p);
    CHECK_OK(dbtd_params_validate(&q));
    q.struct_size = offsetof(dbtd_params, zeta_p) - 8;
    CHECK_ERROR(dbtd_params_validate(&q), DBTD_STATUS_WRONG_STRUCT_SIZE, "dbtd_params");
    q.struct_size = 5000;
    CHECK_ERROR(dbtd_params_default(&q), DBTD_STATUS_WRONG_STRUCT_SIZE, "4096");

    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(&p, &m));
    dbtd_outputs o = {.struct_size = 3};
    CHECK_ERROR(dbtd_model_outputs(m, &o), DBTD_STATUS_WRONG_STRUCT_SIZE, "dbtd_outputs");
    dbtd_kinematics k = {.struct_size = 1};
    dbtd_loads l = {.struct_size = sizeof l};
    dbtd_bitrock *b = NULL;
    CHECK_OK(dbtd_bitrock_create(&p, 0.0, 0.0, &b));
    CHECK_ERROR(dbtd_bitrock_evaluate(b, &k, 0.0, 0.0, &l), DBTD_STATUS_WRONG_STRUCT_SIZE, "dbtd_kinematics");
    k.struct_size = sizeof k;
    l.struct_size = 0;
    CHECK_ERROR(dbtd_bitrock_evaluate(b, &k, 0.0, 0.0, &l), DBTD_STATUS_WRONG_STRUCT_SIZE, "dbtd_loads");
    dbtd_stick_slip ss = {.struct_size = 2};
    double w[8] = {0, 1, 0, 1, 0, 1, 0, 1};
    CHECK_ERROR(dbtd_stick_slip_indices(w, 8, 0.1, 1.0, 1.0, &ss), DBTD_STATUS_WRONG_STRUCT_SIZE, "dbtd_stick_slip");
    dbtd_param_info info = {.struct_size = 0};
    CHECK_ERROR(dbtd_param_info_at(0, &info), DBTD_STATUS_WRONG_STRUCT_SIZE, "dbtd_param_info");

    /* A caller built against a newer header (a larger struct) is served: the library
     * writes the fields it knows and leaves the rest alone. */
    struct {
        dbtd_outputs o;
        unsigned char later[32];
    } newer;
    memset(&newer, 0xAB, sizeof newer);
    newer.o.struct_size = sizeof newer;
    CHECK_OK(dbtd_model_outputs(m, &newer.o));
    CHECK(newer.o.struct_size == sizeof newer);
    CHECK(newer.o.n_blades == 4 && newer.o.time == 0.0);
    for (size_t i = 0; i < sizeof newer.later; i++) CHECK(newer.later[i] == 0xAB);
    struct {
        dbtd_params p;
        double later[4];
    } newer_params;
    memset(&newer_params, 0, sizeof newer_params);
    newer_params.p = p;
    newer_params.p.struct_size = sizeof newer_params;
    CHECK_OK(dbtd_params_validate(&newer_params.p));
    dbtd_model_free(m);
    dbtd_bitrock_free(b);
}

static void check_null_pointers(void) {
    dbtd_params p = defaults();
    dbtd_model *m = NULL;
    dbtd_bitrock *b = NULL;
    dbtd_outputs o = {.struct_size = sizeof o};
    dbtd_kinematics k = {.struct_size = sizeof k};
    dbtd_loads l = {.struct_size = sizeof l};
    double v = 0.0, da[16] = {0}, dl[16] = {0};
    size_t n = 0;
    uint8_t buf[16] = {0};
    uint32_t dir = 0;

    CHECK_ERROR(dbtd_params_default(NULL), DBTD_STATUS_NULL_POINTER, "params");
    CHECK_ERROR(dbtd_params_set(NULL, "m", 1.0), DBTD_STATUS_NULL_POINTER, "params");
    CHECK_ERROR(dbtd_params_set(&p, NULL, 1.0), DBTD_STATUS_NULL_POINTER, "name");
    CHECK_ERROR(dbtd_params_get(&p, "m", NULL), DBTD_STATUS_NULL_POINTER, "value");
    CHECK_ERROR(dbtd_params_get(NULL, "m", &v), DBTD_STATUS_NULL_POINTER, "params");
    CHECK_ERROR(dbtd_param_count(NULL), DBTD_STATUS_NULL_POINTER, "count");
    CHECK_ERROR(dbtd_param_info_at(0, NULL), DBTD_STATUS_NULL_POINTER, "info");

    CHECK_ERROR(dbtd_model_create(NULL, &m), DBTD_STATUS_NULL_POINTER, "params");
    CHECK(m == NULL);
    CHECK_ERROR(dbtd_model_create(&p, NULL), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_clone(NULL, &m), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_set_inputs(NULL, 1, 1, 1), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_advance(NULL, 1.0), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_advance_to(NULL, 1.0), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_step(NULL), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_time(NULL, &v), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_outputs(NULL, &o), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_params(NULL, &p), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_blade_depths(NULL, da, dl, 16, &n), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_state_size(NULL, &n), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_save_state(NULL, buf, sizeof buf, &n), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_restore_state(NULL, buf, sizeof buf), DBTD_STATUS_NULL_POINTER, "model");
    CHECK_ERROR(dbtd_model_from_state(NULL, 10, &m), DBTD_STATUS_NULL_POINTER, "buf");
    CHECK_ERROR(dbtd_model_from_state(buf, sizeof buf, NULL), DBTD_STATUS_NULL_POINTER, "model");

    CHECK_OK(dbtd_model_create(&p, &m));
    CHECK_ERROR(dbtd_model_clone(m, NULL), DBTD_STATUS_NULL_POINTER, "copy");
    CHECK_ERROR(dbtd_model_time(m, NULL), DBTD_STATUS_NULL_POINTER, "time");
    CHECK_ERROR(dbtd_model_outputs(m, NULL), DBTD_STATUS_NULL_POINTER, "outputs");
    CHECK_ERROR(dbtd_model_params(m, NULL), DBTD_STATUS_NULL_POINTER, "params");
    CHECK_ERROR(dbtd_model_blade_depths(m, NULL, dl, 16, &n), DBTD_STATUS_NULL_POINTER, "d_a");
    CHECK_ERROR(dbtd_model_blade_depths(m, da, NULL, 16, &n), DBTD_STATUS_NULL_POINTER, "d_l");
    CHECK_ERROR(dbtd_model_blade_depths(m, da, dl, 16, NULL), DBTD_STATUS_NULL_POINTER, "n_blades");
    CHECK_ERROR(dbtd_model_state_size(m, NULL), DBTD_STATUS_NULL_POINTER, "size");
    CHECK_ERROR(dbtd_model_save_state(m, NULL, 100, &n), DBTD_STATUS_NULL_POINTER, "buf");
    CHECK_ERROR(dbtd_model_save_state(m, buf, sizeof buf, NULL), DBTD_STATUS_NULL_POINTER, "size");
    CHECK_ERROR(dbtd_model_restore_state(m, NULL, 100), DBTD_STATUS_NULL_POINTER, "buf");

    CHECK_ERROR(dbtd_bitrock_create(NULL, 0, 0, &b), DBTD_STATUS_NULL_POINTER, "params");
    CHECK_ERROR(dbtd_bitrock_create(&p, 0, 0, NULL), DBTD_STATUS_NULL_POINTER, "bitrock");
    CHECK_ERROR(dbtd_bitrock_clone(NULL, &b), DBTD_STATUS_NULL_POINTER, "bitrock");
    CHECK_ERROR(dbtd_bitrock_evaluate(NULL, &k, 0, 0, &l), DBTD_STATUS_NULL_POINTER, "bitrock");
    CHECK_OK(dbtd_bitrock_create(&p, 0, 0, &b));
    CHECK_ERROR(dbtd_bitrock_evaluate(b, NULL, 0, 0, &l), DBTD_STATUS_NULL_POINTER, "kin");
    CHECK_ERROR(dbtd_bitrock_evaluate(b, &k, 0, 0, NULL), DBTD_STATUS_NULL_POINTER, "loads");
    CHECK_ERROR(dbtd_bitrock_depths(b, NULL, da, dl, 16, &n), DBTD_STATUS_NULL_POINTER, "kin");
    CHECK_ERROR(dbtd_bitrock_commit(NULL, &k, &k), DBTD_STATUS_NULL_POINTER, "bitrock");
    CHECK_ERROR(dbtd_bitrock_commit(b, NULL, &k), DBTD_STATUS_NULL_POINTER, "from");
    CHECK_ERROR(dbtd_bitrock_commit(b, &k, NULL), DBTD_STATUS_NULL_POINTER, "to");
    CHECK_ERROR(dbtd_bitrock_state_size(NULL, &n), DBTD_STATUS_NULL_POINTER, "bitrock");
    CHECK_ERROR(dbtd_bitrock_save_state(b, NULL, 5, &n), DBTD_STATUS_NULL_POINTER, "buf");
    CHECK_ERROR(dbtd_bitrock_restore_state(b, NULL, 5), DBTD_STATUS_NULL_POINTER, "buf");

    CHECK_ERROR(dbtd_dominant_frequency(NULL, 4, 0.1, &v), DBTD_STATUS_NULL_POINTER, "signal");
    CHECK_ERROR(dbtd_dominant_frequency(da, 4, 0.1, NULL), DBTD_STATUS_NULL_POINTER, "frequency");
    CHECK_ERROR(dbtd_stick_slip_indices(NULL, 4, 0.1, 1, 1, NULL), DBTD_STATUS_NULL_POINTER, "omega");
    CHECK_ERROR(dbtd_lvii(1, 1.0, 1.0, NULL), DBTD_STATUS_NULL_POINTER, "lvii");
    CHECK_ERROR(dbtd_whirl(NULL, da, 4, 1.0, &dir, &v), DBTD_STATUS_NULL_POINTER, "x");
    CHECK_ERROR(dbtd_whirl(da, da, 0, 1.0, NULL, &v), DBTD_STATUS_NULL_POINTER, "direction");

    /* Freeing NULL is allowed. */
    dbtd_model_free(NULL);
    dbtd_bitrock_free(NULL);
    dbtd_model_free(m);
    dbtd_bitrock_free(b);
}

static void check_parameters(void) {
    dbtd_params p = defaults();
    double v = 0.0;
    CHECK_ERROR(dbtd_params_set(&p, "no_such_parameter", 1.0), DBTD_STATUS_UNKNOWN_PARAMETER, "no_such_parameter");
    CHECK_ERROR(dbtd_params_get(&p, "K_T", &v), DBTD_STATUS_UNKNOWN_PARAMETER, "K_T");
    CHECK_ERROR(dbtd_params_set(&p, "", 1.0), DBTD_STATUS_UNKNOWN_PARAMETER, "parameter");
    CHECK_ERROR(dbtd_params_set(&p, "k\xff", 1.0), DBTD_STATUS_INVALID_ARGUMENT, "UTF-8");
    CHECK_ERROR(dbtd_params_set(&p, "k_t", NAN), DBTD_STATUS_PARAM_NOT_FINITE, "k_t");
    CHECK_ERROR(dbtd_params_set(&p, "k_t", INFINITY), DBTD_STATUS_PARAM_NOT_FINITE, "k_t");
    CHECK_ERROR(dbtd_params_set(&p, "n_blades", 2.5), DBTD_STATUS_PARAM_NOT_INTEGER, "n_blades");
    /* A whole number no uint32_t holds: the status it always had, the range in the message. */
    CHECK_ERROR(dbtd_params_set(&p, "n_blades", -1.0), DBTD_STATUS_PARAM_NOT_INTEGER, "n_blades = -1 is outside 1..=16");
    CHECK_ERROR(dbtd_params_set(&p, "lateral_cutting", 2.0), DBTD_STATUS_PARAM_NOT_INTEGER, "lateral_cutting");
    CHECK_ERROR(dbtd_params_set(&p, "model", 2.0), DBTD_STATUS_PARAM_OUT_OF_RANGE, "model");
    /* A refused set leaves the struct unchanged. */
    dbtd_params before = defaults();
    CHECK(p.k_t == before.k_t && p.n_blades == before.n_blades);
    CHECK(p.lateral_cutting == before.lateral_cutting && p.model == before.model);

    /* Set and get by name agree with the fields. */
    CHECK_OK(dbtd_params_set(&p, "k_t", 700.0));
    CHECK(p.k_t == 700.0);
    CHECK_OK(dbtd_params_set(&p, "n_blades", 6.0));
    CHECK(p.n_blades == 6);
    CHECK_OK(dbtd_params_set(&p, "model", 1.0));
    CHECK(p.model == DBTD_MODEL_KIND_RGD);
    CHECK_OK(dbtd_params_set(&p, "lateral_cutting", 0.0));
    CHECK(p.lateral_cutting == 0);
    p.w0 = 42e3;
    CHECK_OK(dbtd_params_get(&p, "w0", &v));
    CHECK(v == 42e3);
    CHECK_OK(dbtd_params_get(&p, "start", &v));
    CHECK(v == 0.0);

    /* The table: every name can be read back, in struct order. */
    size_t count = 0;
    CHECK_OK(dbtd_param_count(&count));
    CHECK(count == 54); /* 37 up to 1.3, the 16 blade angles of 1.4 and lateral_stick of 1.5 */
    dbtd_param_info info = {.struct_size = sizeof info};
    for (size_t i = 0; i < count; i++) {
        CHECK_OK(dbtd_param_info_at(i, &info));
        CHECK(info.index == i && info.name && info.unit && info.description);
        CHECK_OK(dbtd_params_get(&p, info.name, &v));
    }
    CHECK_OK(dbtd_param_info_at(0, &info));
    CHECK(strcmp(info.name, "m") == 0 && strcmp(info.unit, "kg") == 0 && info.kind == DBTD_PARAM_KIND_REAL);
    CHECK_OK(dbtd_param_info_at(22, &info));
    CHECK(strcmp(info.name, "n_blades") == 0 && info.kind == DBTD_PARAM_KIND_INTEGER);
    CHECK_OK(dbtd_param_info_at(38, &info));
    CHECK(strcmp(info.name, "blade_angle_deg[2]") == 0 && strcmp(info.unit, "deg") == 0);
    CHECK_ERROR(dbtd_param_info_at(count, &info), DBTD_STATUS_INVALID_ARGUMENT, "out of range");

    /* Validation: one distinct status per kind of core error, naming the parameter. */
    struct {
        const char *name;
        double value;
        dbtd_status status;
    } bad[] = {
        {"m", -1.0, DBTD_STATUS_PARAM_NOT_POSITIVE},
        {"dt", 0.0, DBTD_STATUS_PARAM_NOT_POSITIVE},
        {"c_a", -5.0, DBTD_STATUS_PARAM_NEGATIVE},
        {"w0", -1.0, DBTD_STATUS_PARAM_NEGATIVE},
        {"n_blades", 17.0, DBTD_STATUS_PARAM_OUT_OF_RANGE},
        {"dt", 0.5, DBTD_STATUS_PARAM_OUT_OF_RANGE},
        {"angular_nodes", 7201.0, DBTD_STATUS_PARAM_NOT_MULTIPLE_OF_BLADES},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        dbtd_params q = defaults();
        if (strcmp(bad[i].name, "angular_nodes") == 0) q.n_blades = 4;
        CHECK_OK(dbtd_params_set(&q, bad[i].name, bad[i].value));
        CHECK_ERROR(dbtd_params_validate(&q), bad[i].status, bad[i].name);
        dbtd_model *m = (dbtd_model *)&q; /* must be overwritten with NULL */
        CHECK_ERROR(dbtd_model_create(&q, &m), bad[i].status, bad[i].name);
        CHECK(m == NULL);
        dbtd_bitrock *b = (dbtd_bitrock *)&q;
        CHECK_ERROR(dbtd_bitrock_create(&q, 0.0, 0.0, &b), bad[i].status, bad[i].name);
        CHECK(b == NULL);
    }
    /* Values set by field, bypassing the kind check, are caught too. */
    dbtd_params q = defaults();
    q.k_a = NAN;
    CHECK_ERROR(dbtd_params_validate(&q), DBTD_STATUS_PARAM_NOT_FINITE, "k_a");
    q = defaults();
    q.model = 7;
    CHECK_ERROR(dbtd_params_validate(&q), DBTD_STATUS_PARAM_OUT_OF_RANGE, "model");
    q = defaults();
    q.lateral_cutting = 3;
    CHECK_ERROR(dbtd_params_validate(&q), DBTD_STATUS_PARAM_NOT_INTEGER, "lateral_cutting");
}

static void check_stepping(void) {
    dbtd_params p = defaults();
    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(&p, &m));
    double t = -1.0;
    CHECK_ERROR(dbtd_model_advance(m, 0.0), DBTD_STATUS_BAD_DURATION, "duration");
    CHECK_ERROR(dbtd_model_advance(m, -1.0), DBTD_STATUS_BAD_DURATION, "duration");
    CHECK_ERROR(dbtd_model_advance(m, NAN), DBTD_STATUS_NOT_FINITE, "duration");
    CHECK_ERROR(dbtd_model_advance(m, INFINITY), DBTD_STATUS_NOT_FINITE, "duration");
    CHECK_ERROR(dbtd_model_advance_to(m, -INFINITY), DBTD_STATUS_NOT_FINITE, "t");
    CHECK_OK(dbtd_model_time(m, &t));
    CHECK(t == 0.0);
    CHECK_OK(dbtd_model_advance(m, 0.01));
    CHECK_OK(dbtd_model_time(m, &t));
    CHECK(fabs(t - 0.01) < 1e-12);
    CHECK_ERROR(dbtd_model_advance_to(m, 0.005), DBTD_STATUS_BAD_DURATION, "before");
    CHECK_OK(dbtd_model_advance_to(m, t)); /* to the current time: nothing to do */
    /* A partial last step reaches any time exactly. */
    CHECK_OK(dbtd_model_advance(m, 0.00013));
    CHECK_OK(dbtd_model_time(m, &t));
    CHECK(fabs(t - 0.01013) < 1e-12);
    CHECK_OK(dbtd_model_step(m));
    CHECK_OK(dbtd_model_time(m, &t));
    CHECK(fabs(t - (0.01013 + p.dt)) < 1e-12);

    CHECK_ERROR(dbtd_model_set_inputs(m, NAN, p.v0, p.w0), DBTD_STATUS_NOT_FINITE, "omega0");
    CHECK_ERROR(dbtd_model_set_inputs(m, p.omega0, INFINITY, p.w0), DBTD_STATUS_NOT_FINITE, "v0");
    CHECK_ERROR(dbtd_model_set_inputs(m, p.omega0, p.v0, -INFINITY), DBTD_STATUS_NOT_FINITE, "w0");

    /* Absurd inputs are refused (and the inputs kept): they would only make infinities. */
    CHECK_ERROR(dbtd_model_set_inputs(m, 1e308, 0.0, p.w0), DBTD_STATUS_INVALID_ARGUMENT, "omega0");
    CHECK_ERROR(dbtd_model_set_inputs(m, p.omega0, -2.0, p.w0), DBTD_STATUS_INVALID_ARGUMENT, "v0");
    CHECK_ERROR(dbtd_model_set_inputs(m, p.omega0, p.v0, 1e308), DBTD_STATUS_INVALID_ARGUMENT, "w0");

    /* A step that would overflow the state is refused and the model kept as it was:
       full reverse speed under the heaviest weight throws the bit sideways. */
    dbtd_model *spare = NULL;
    CHECK_OK(dbtd_model_clone(m, &spare));
    dbtd_outputs before = {.struct_size = sizeof before}, after = {.struct_size = sizeof after};
    CHECK_OK(dbtd_model_set_inputs(m, -100.0, 1.0, 1e7));
    CHECK_OK(dbtd_model_outputs(m, &before));
    /* Which check stops it first (a non-finite state, or the axial spring's runaway) depends
       on the stepping's order of checks; either is a refused step. */
    dbtd_status failed = dbtd_model_advance(m, 10.0);
    CHECK(failed == DBTD_STATUS_STEP_FAILED || failed == DBTD_STATUS_AXIAL_RUNAWAY);
    /* The state kept is the last accepted one; outputs never returns NaN with OK. */
    double t_fail = 0.0, t_again = 0.0;
    CHECK_OK(dbtd_model_time(m, &t_fail));
    CHECK(t_fail > before.time && t_fail < before.time + 10.0);
    dbtd_status out = dbtd_model_outputs(m, &after);
    CHECK(out == DBTD_STATUS_OK || out == DBTD_STATUS_OUTPUT_NOT_FINITE);
    if (out == DBTD_STATUS_OK) {
        CHECK(isfinite(after.wob) && isfinite(after.tob) && isfinite(after.top_torque));
    }
    /* The same refused step is refused again, and time does not move. */
    CHECK_STATUS(dbtd_model_advance(m, 1.0), failed);
    CHECK_OK(dbtd_model_time(m, &t_again));
    CHECK(t_again == t_fail);
    /* A weight on bit that throws the bit down without bound is an axial runaway. */
    CHECK_OK(dbtd_model_set_inputs(spare, 0.0, 1.0, 1e7));
    CHECK_OK(dbtd_model_outputs(spare, &before));
    CHECK_ERROR(dbtd_model_advance(spare, 10.0), DBTD_STATUS_AXIAL_RUNAWAY, "axial spring");
    CHECK_OK(dbtd_model_outputs(spare, &after));
    CHECK(after.time > before.time && isfinite(after.z));
    dbtd_model_free(spare);

    /* Per-blade depths: too small a buffer reports the count. */
    double da[16], dl[16];
    size_t n = 0;
    CHECK_ERROR(dbtd_model_blade_depths(m, da, dl, 2, &n), DBTD_STATUS_BUFFER_TOO_SMALL, "4 blades");
    CHECK(n == 4);
    CHECK_STATUS(dbtd_model_blade_depths(m, NULL, NULL, 0, &n), DBTD_STATUS_BUFFER_TOO_SMALL);
    CHECK(n == 4);
    dbtd_model_free(m);

    /* The bit-rock interaction refuses non-finite kinematics and drives. */
    dbtd_bitrock *b = NULL;
    CHECK_ERROR(dbtd_bitrock_create(&p, NAN, 0.0, &b), DBTD_STATUS_NOT_FINITE, "theta0");
    CHECK(b == NULL);
    CHECK_OK(dbtd_bitrock_create(&p, 0.0, 0.0, &b));
    dbtd_kinematics k = {.struct_size = sizeof k, .omega = 1.0, .vz = 0.005};
    dbtd_kinematics bad = k;
    bad.vy = INFINITY;
    dbtd_loads l = {.struct_size = sizeof l};
    CHECK_ERROR(dbtd_bitrock_evaluate(b, &bad, 0.0, 0.0, &l), DBTD_STATUS_NOT_FINITE, "kin.vy");
    CHECK_ERROR(dbtd_bitrock_evaluate(b, &k, NAN, 0.0, &l), DBTD_STATUS_NOT_FINITE, "f_drive");
    CHECK_ERROR(dbtd_bitrock_evaluate(b, &k, 0.0, INFINITY, &l), DBTD_STATUS_NOT_FINITE, "t_drive");
    CHECK_ERROR(dbtd_bitrock_commit(b, &k, &bad), DBTD_STATUS_NOT_FINITE, "to.vy");
    CHECK_ERROR(dbtd_bitrock_depths(b, &k, da, dl, 3, &n), DBTD_STATUS_BUFFER_TOO_SMALL, "blades");
    CHECK(n == 4);
    dbtd_bitrock_free(b);
}

static void check_indices(void) {
    double s[64], v = 0.0, turns = 0.0;
    uint32_t dir = 9;
    for (int i = 0; i < 64; i++) s[i] = (double)(i % 8);
    dbtd_stick_slip ss = {.struct_size = sizeof ss};
    CHECK_ERROR(dbtd_dominant_frequency(s, 64, 0.0, &v), DBTD_STATUS_INVALID_ARGUMENT, "dt");
    CHECK_ERROR(dbtd_dominant_frequency(s, 64, NAN, &v), DBTD_STATUS_NOT_FINITE, "dt");
    CHECK_ERROR(dbtd_stick_slip_indices(s, 64, 0.1, -1.0, 1.0, &ss), DBTD_STATUS_INVALID_ARGUMENT, "frequency");
    CHECK_ERROR(dbtd_stick_slip_indices(s, 64, 0.1, 1.0, NAN, &ss), DBTD_STATUS_NOT_FINITE, "omega0");
    CHECK_ERROR(dbtd_lvii(3, 0.0, 1.0, &v), DBTD_STATUS_INVALID_ARGUMENT, "window");
    CHECK_ERROR(dbtd_lvii(3, 1.0, INFINITY, &v), DBTD_STATUS_NOT_FINITE, "frequency");
    s[17] = NAN;
    CHECK_ERROR(dbtd_dominant_frequency(s, 64, 0.1, &v), DBTD_STATUS_NOT_FINITE, "sample 17");
    CHECK_ERROR(dbtd_stick_slip_indices(s, 64, 0.1, 1.0, 1.0, &ss), DBTD_STATUS_NOT_FINITE, "sample 17");
    CHECK_ERROR(dbtd_whirl(s, s, 64, 1.0, &dir, &turns), DBTD_STATUS_NOT_FINITE, "sample 17");
    /* An empty series is no error: its frequency is 0. */
    CHECK_OK(dbtd_dominant_frequency(NULL, 0, 0.1, &v));
    CHECK(v == 0.0);
}

static void check_states(void) {
    dbtd_params p = defaults();
    dbtd_model *m = NULL, *m2 = NULL;
    dbtd_bitrock *b = NULL;
    CHECK_OK(dbtd_model_create(&p, &m));
    CHECK_OK(dbtd_bitrock_create(&p, 0.0, 0.0, &b));
    CHECK_OK(dbtd_model_advance(m, 0.05));
    size_t size = 0, bsize = 0, got = 0;
    CHECK_OK(dbtd_model_state_size(m, &size));
    CHECK(size > 28);
    uint8_t *state = malloc(size + 16);
    CHECK(state != NULL);
    CHECK_ERROR(dbtd_model_save_state(m, state, size - 1, &got), DBTD_STATUS_BUFFER_TOO_SMALL, "bytes");
    CHECK(got == size);
    CHECK_STATUS(dbtd_model_save_state(m, NULL, 0, &got), DBTD_STATUS_BUFFER_TOO_SMALL);
    CHECK(got == size);
    CHECK_OK(dbtd_model_save_state(m, state, size + 16, &got));
    CHECK(got == size);

    dbtd_outputs ref = {.struct_size = sizeof ref}, now = {.struct_size = sizeof now};
    CHECK_OK(dbtd_model_outputs(m, &ref));
    /* Truncated, altered, foreign: refused, model unchanged, out-handle NULL. */
    CHECK_ERROR(dbtd_model_restore_state(m, state, size - 1), DBTD_STATUS_STATE_TRUNCATED, "truncated");
    CHECK_ERROR(dbtd_model_restore_state(m, state, 10), DBTD_STATUS_STATE_TRUNCATED, "truncated");
    CHECK_ERROR(dbtd_model_restore_state(m, NULL, 0), DBTD_STATUS_STATE_TRUNCATED, "truncated");
    state[size / 2] ^= 0x01;
    CHECK_ERROR(dbtd_model_restore_state(m, state, size), DBTD_STATUS_STATE_CHECKSUM, "checksum");
    m2 = m;
    CHECK_ERROR(dbtd_model_from_state(state, size, &m2), DBTD_STATUS_STATE_CHECKSUM, "checksum");
    CHECK(m2 == NULL);
    state[size / 2] ^= 0x01;
    state[0] = 'X';
    CHECK_ERROR(dbtd_model_restore_state(m, state, size), DBTD_STATUS_STATE_BAD_MAGIC, "magic");
    state[0] = 'D';
    uint8_t version = state[8];
    state[8] = 99; /* format version */
    CHECK_ERROR(dbtd_model_restore_state(m, state, size), DBTD_STATUS_STATE_VERSION, "version");
    state[8] = version;
    CHECK_OK(dbtd_model_outputs(m, &now));
    CHECK(memcmp(&ref, &now, sizeof ref) == 0);

    CHECK_OK(dbtd_bitrock_state_size(b, &bsize));
    uint8_t *bstate = malloc(bsize);
    CHECK(bstate != NULL);
    CHECK_OK(dbtd_bitrock_save_state(b, bstate, bsize, &got));
    CHECK_ERROR(dbtd_model_restore_state(m, bstate, bsize), DBTD_STATUS_STATE_KIND, "kind");
    CHECK_ERROR(dbtd_bitrock_restore_state(b, state, size), DBTD_STATUS_STATE_KIND, "kind");
    CHECK_ERROR(dbtd_bitrock_save_state(b, bstate, bsize - 1, &got), DBTD_STATUS_BUFFER_TOO_SMALL, "bytes");

    /* The intact state (in a longer buffer) restores. */
    CHECK_OK(dbtd_model_restore_state(m, state, size + 16));
    CHECK_OK(dbtd_model_from_state(state, size, &m2));
    CHECK(m2 != NULL);
    free(state);
    free(bstate);
    dbtd_model_free(m);
    dbtd_model_free(m2);
    dbtd_bitrock_free(b);
}

int main(void) {
    check_version_and_messages();
    check_struct_sizes();
    check_null_pointers();
    check_parameters();
    check_stepping();
    check_indices();
    check_states();
    printf("errors: %lu checks passed\n", checks_passed);
    return 0;
}
