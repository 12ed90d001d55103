/* Many instances on several threads give the same results as one after the other; a
 * handle moves between threads; error messages stay with their thread; a thousand
 * create/free and clone/free cycles. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>

#include "check.h"

#define N_THREADS 6
#define PER_THREAD 2

typedef struct {
    int index;
    dbtd_outputs out[PER_THREAD];
    int failed;
} job;

static dbtd_params params_for(int k) {
    dbtd_params p = {.struct_size = sizeof p};
    if (dbtd_params_default(&p) != DBTD_STATUS_OK) exit(1);
    p.angular_nodes = 1440;
    p.regen_order = 4;
    p.omega0 = (40.0 + 10.0 * k) * 3.14159265358979323846 / 30.0;
    return p;
}

static int run_one(int k, dbtd_outputs *out) {
    dbtd_params p = params_for(k);
    dbtd_model *m = NULL;
    if (dbtd_model_create(&p, &m) != DBTD_STATUS_OK) return 1;
    int bad = dbtd_model_advance(m, 1.5) != DBTD_STATUS_OK;
    out->struct_size = sizeof *out;
    bad |= dbtd_model_outputs(m, out) != DBTD_STATUS_OK;
    dbtd_model_free(m);
    return bad;
}

static void *worker(void *arg) {
    job *j = arg;
    for (int i = 0; i < PER_THREAD; i++) j->failed |= run_one(j->index * PER_THREAD + i, &j->out[i]);
    /* An error here leaves a message on this thread only. */
    if (dbtd_params_validate(NULL) != DBTD_STATUS_NULL_POINTER) j->failed = 1;
    if (strstr(dbtd_last_error_message(), "dbtd_params_validate") == NULL) j->failed = 1;
    return NULL;
}

typedef struct {
    dbtd_model *m;
    double until;
    int failed;
} leg;

static void *advance_leg(void *arg) {
    leg *l = arg;
    l->failed = dbtd_model_advance_to(l->m, l->until) != DBTD_STATUS_OK;
    return NULL;
}

int main(void) {
    static job jobs[N_THREADS];
    pthread_t threads[N_THREADS];
    /* This thread's message must survive the workers' errors. */
    CHECK_STATUS(dbtd_model_advance(NULL, 1.0), DBTD_STATUS_NULL_POINTER);
    for (int i = 0; i < N_THREADS; i++) {
        jobs[i].index = i;
        CHECK(pthread_create(&threads[i], NULL, worker, &jobs[i]) == 0);
    }
    for (int i = 0; i < N_THREADS; i++) CHECK(pthread_join(threads[i], NULL) == 0);
    CHECK(strstr(dbtd_last_error_message(), "dbtd_model_advance") != NULL);
    for (int i = 0; i < N_THREADS; i++) {
        CHECK(!jobs[i].failed);
        for (int k = 0; k < PER_THREAD; k++) {
            dbtd_outputs serial;
            CHECK(run_one(i * PER_THREAD + k, &serial) == 0);
            CHECK(memcmp(&serial, &jobs[i].out[k], sizeof serial) == 0);
            CHECK(fabs(serial.time - 1.5) < 1e-12);
        }
    }
    /* Different speeds gave different runs. */
    CHECK(jobs[0].out[0].theta != jobs[1].out[0].theta);

    /* A handle created here, advanced on two other threads in turn, freed here. */
    dbtd_params p = params_for(0);
    dbtd_model *moved = NULL;
    CHECK_OK(dbtd_model_create(&p, &moved));
    leg legs[2] = {{moved, 0.7, 0}, {moved, 1.5, 0}};
    for (int i = 0; i < 2; i++) {
        pthread_t t;
        CHECK(pthread_create(&t, NULL, advance_leg, &legs[i]) == 0);
        CHECK(pthread_join(t, NULL) == 0);
        CHECK(!legs[i].failed);
    }
    dbtd_outputs here = {.struct_size = sizeof here};
    CHECK_OK(dbtd_model_outputs(moved, &here));
    CHECK(memcmp(&here, &jobs[0].out[0], sizeof here) == 0);
    dbtd_model_free(moved);

    /* Create and free a thousand times, and clone and free a thousand times (on a
     * coarse grid: the history buffers of the default grid take ~10 ms to set up). */
    dbtd_params d = {.struct_size = sizeof d};
    CHECK_OK(dbtd_params_default(&d));
    d.angular_nodes = 720;
    d.regen_order = 2;
    dbtd_model *base = NULL;
    CHECK_OK(dbtd_model_create(&d, &base));
    for (int i = 0; i < 1000; i++) {
        dbtd_model *m = NULL, *c = NULL;
        dbtd_bitrock *b = NULL;
        CHECK_OK(dbtd_model_create(&d, &m));
        CHECK_OK(dbtd_model_clone(base, &c));
        CHECK_OK(dbtd_bitrock_create(&d, 0.0, 0.0, &b));
        CHECK_OK(dbtd_model_step(m));
        dbtd_model_free(m);
        dbtd_model_free(c);
        dbtd_bitrock_free(b);
    }
    dbtd_model_free(base);
    printf("threads: %lu checks passed\n", checks_passed);
    return 0;
}
