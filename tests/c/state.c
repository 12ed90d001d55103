/* Save and restore reproduce the outputs bitwise; so do clone and from_state; the
 * bit-rock interaction's state round-trips too. */
#include <math.h>

#include "check.h"

#define N_REC 150

/* Records outputs and per-blade depths every 10 ms for N_REC samples. */
static void record(dbtd_model *m, dbtd_outputs *out, double *depths) {
    double t = 0.0;
    CHECK_OK(dbtd_model_time(m, &t));
    for (int i = 0; i < N_REC; i++) {
        CHECK_OK(dbtd_model_advance_to(m, t + 0.01 * (i + 1)));
        out[i].struct_size = sizeof out[i];
        CHECK_OK(dbtd_model_outputs(m, &out[i]));
        size_t n = 0;
        CHECK_OK(dbtd_model_blade_depths(m, depths + 32 * i, depths + 32 * i + 16, 16, &n));
        CHECK(n == 4);
    }
}

static void same(const dbtd_outputs *a, const double *da, const dbtd_outputs *b, const double *db) {
    CHECK(memcmp(a, b, sizeof(dbtd_outputs) * N_REC) == 0);
    for (int i = 0; i < N_REC; i++)
        for (int k = 0; k < 4; k++) {
            CHECK(memcmp(&da[32 * i + k], &db[32 * i + k], sizeof(double)) == 0);
            CHECK(memcmp(&da[32 * i + 16 + k], &db[32 * i + 16 + k], sizeof(double)) == 0);
        }
}

int main(void) {
    static dbtd_outputs a[N_REC], b[N_REC], c[N_REC], d[N_REC];
    static double da[32 * N_REC], db[32 * N_REC], dc[32 * N_REC], dd[32 * N_REC];

    dbtd_params p = {.struct_size = sizeof p};
    CHECK_OK(dbtd_params_default(&p));
    dbtd_model *m = NULL, *copy = NULL, *loaded = NULL;
    CHECK_OK(dbtd_model_create(&p, &m));
    CHECK_OK(dbtd_model_advance(m, 1.0));
    /* Change the inputs so that the state holds more than the parameters. */
    CHECK_OK(dbtd_model_set_inputs(m, 60.0 * 3.14159265358979323846 / 30.0, p.v0, 45e3));
    CHECK_OK(dbtd_model_advance(m, 0.2345));

    size_t size = 0, written = 0;
    CHECK_OK(dbtd_model_state_size(m, &size));
    uint8_t *state = malloc(size);
    CHECK(state != NULL);
    CHECK_OK(dbtd_model_save_state(m, state, size, &written));
    CHECK(written == size);
    CHECK(memcmp(state, "DBTDSNAP", 8) == 0);
    CHECK_OK(dbtd_model_clone(m, &copy));

    record(m, a, da);
    /* The run went on: the recording is not trivially constant. */
    CHECK(a[0].theta != a[N_REC - 1].theta);

    CHECK_OK(dbtd_model_restore_state(m, state, size));
    double t = 0.0;
    CHECK_OK(dbtd_model_time(m, &t));
    CHECK(fabs(t - 1.2345) < 1e-12);
    record(m, b, db);
    same(a, da, b, db);

    record(copy, c, dc);
    same(a, da, c, dc);

    CHECK_OK(dbtd_model_from_state(state, size, &loaded));
    record(loaded, d, dd);
    same(a, da, d, dd);

    /* The saved state of a restored model is the saved bytes again. */
    CHECK_OK(dbtd_model_restore_state(loaded, state, size));
    uint8_t *again = malloc(size);
    CHECK(again != NULL);
    CHECK_OK(dbtd_model_save_state(loaded, again, size, &written));
    CHECK(written == size && memcmp(state, again, size) == 0);

    /* Restoring replaces the parameters too. */
    dbtd_params other = p;
    other.angular_nodes = 720;
    other.regen_order = 2;
    dbtd_model *small = NULL;
    CHECK_OK(dbtd_model_create(&other, &small));
    CHECK_OK(dbtd_model_restore_state(small, state, size));
    dbtd_params got = {.struct_size = sizeof got};
    CHECK_OK(dbtd_model_params(small, &got));
    CHECK(got.angular_nodes == p.angular_nodes && got.regen_order == p.regen_order);

    /* Bit-rock interaction alone: evaluate, commit, save, restore. */
    dbtd_bitrock *br = NULL, *br2 = NULL;
    CHECK_OK(dbtd_bitrock_create(&p, 0.0, 0.0, &br));
    dbtd_kinematics k0 = {.struct_size = sizeof k0, .x = 1e-4, .omega = p.omega0, .vz = p.v0};
    for (int i = 0; i < 2000; i++) {
        dbtd_kinematics k1 = k0;
        k1.theta += p.dt * k0.omega;
        k1.z += p.dt * k0.vz;
        CHECK_OK(dbtd_bitrock_commit(br, &k0, &k1));
        k0 = k1;
    }
    size_t bsize = 0;
    CHECK_OK(dbtd_bitrock_state_size(br, &bsize));
    uint8_t *bstate = malloc(bsize);
    CHECK(bstate != NULL);
    CHECK_OK(dbtd_bitrock_save_state(br, bstate, bsize, &written));
    CHECK_OK(dbtd_bitrock_clone(br, &br2));
    dbtd_loads l1 = {.struct_size = sizeof l1}, l2 = {.struct_size = sizeof l2};
    dbtd_kinematics probe = k0;
    probe.z += 1e-3;
    CHECK_OK(dbtd_bitrock_evaluate(br, &probe, 5e4, 1e3, &l1));
    CHECK(l1.fz > 0.0 && l1.tb > 0.0);
    /* Commit more history into br, then restore it: it answers as before. */
    dbtd_kinematics k1 = k0;
    k1.z += 2e-3;
    k1.theta += 1.0;
    CHECK_OK(dbtd_bitrock_commit(br, &k0, &k1));
    CHECK_OK(dbtd_bitrock_evaluate(br, &probe, 5e4, 1e3, &l2));
    CHECK(l2.fz != l1.fz);
    CHECK_OK(dbtd_bitrock_restore_state(br, bstate, bsize));
    CHECK_OK(dbtd_bitrock_evaluate(br, &probe, 5e4, 1e3, &l2));
    CHECK(memcmp(&l1, &l2, sizeof l1) == 0);
    CHECK_OK(dbtd_bitrock_evaluate(br2, &probe, 5e4, 1e3, &l2));
    CHECK(memcmp(&l1, &l2, sizeof l1) == 0);

    free(state);
    free(again);
    free(bstate);
    dbtd_model_free(m);
    dbtd_model_free(copy);
    dbtd_model_free(loaded);
    dbtd_model_free(small);
    dbtd_bitrock_free(br);
    dbtd_bitrock_free(br2);
    printf("state: %lu checks passed\n", checks_passed);
    return 0;
}
