/* Drives the FMI 2.0 Co-Simulation functions of the shared library directly (linked
 * against libdbtd.so), as an importer would, without an FMI tool: instantiate, setup, initialise, step, read
 * outputs, save and restore the FMU state, terminate, free. The FMI 2.0 types and
 * signatures are declared here from the standard (fmi2TypesPlatform.h, fmi2FunctionTypes.h).
 * Usage: fmi2_rig <guid> <step_size> <steps> <can_get_set_state 0|1>
 *        <name>=<valueReference> ...   (Real outputs to read) */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
#define fmi2True 1
#define fmi2False 0
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* The functions this rig calls, as the standard declares them (fmi2Functions.h). */
const char *fmi2GetTypesPlatform(void);
const char *fmi2GetVersion(void);
fmi2Component fmi2Instantiate(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                              fmi2Boolean, fmi2Boolean);
void fmi2FreeInstance(fmi2Component);
fmi2Status fmi2SetupExperiment(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
fmi2Status fmi2EnterInitializationMode(fmi2Component);
fmi2Status fmi2ExitInitializationMode(fmi2Component);
fmi2Status fmi2Terminate(fmi2Component);
fmi2Status fmi2GetReal(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
fmi2Status fmi2DoStep(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
fmi2Status fmi2GetFMUstate(fmi2Component, fmi2FMUstate *);
fmi2Status fmi2SetFMUstate(fmi2Component, fmi2FMUstate);
fmi2Status fmi2FreeFMUstate(fmi2Component, fmi2FMUstate *);

static int errors_logged = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    va_list ap;
    va_start(ap, message);
    fprintf(stderr, "[%s %d %s] ", name ? name : "?", (int)status, category ? category : "?");
    vfprintf(stderr, message, ap);
    fprintf(stderr, "\n");
    va_end(ap);
    if (status >= fmi2Error) errors_logged++;
}

#define EXPECT_OK(call)                                                                \
    do {                                                                               \
        fmi2Status s_ = (call);                                                        \
        if (s_ != fmi2OK) {                                                            \
            fprintf(stderr, "fmi2_rig: %s returned %d\n", #call, (int)s_);             \
            return 1;                                                                  \
        }                                                                              \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 6) {
        fprintf(stderr, "usage: fmi2_rig guid step steps can_state name=vr...\n");
        return 2;
    }
    const char *guid = argv[1];
    double h = atof(argv[2]);
    long steps = atol(argv[3]);
    int can_state = atoi(argv[4]);
    int nv = argc - 5;
    enum { MAX_VARS = 512 };
    static fmi2ValueReference vrs[MAX_VARS];
    static char *names[MAX_VARS];
    static fmi2Real values[MAX_VARS], again[MAX_VARS];
    if (nv > MAX_VARS) return 2;
    for (int i = 0; i < nv; i++) {
        char *eq = strchr(argv[5 + i], '=');
        if (eq == NULL) return 2;
        *eq = '\0';
        names[i] = argv[5 + i];
        vrs[i] = (fmi2ValueReference)strtoul(eq + 1, NULL, 10);
    }

    printf("version=%s\nplatform=%s\n", fmi2GetVersion(), fmi2GetTypesPlatform());
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    /* A wrong GUID is refused. */
    fmi2Component bad = fmi2Instantiate("rig", fmi2CoSimulation, "{not-the-guid}", "file:///tmp", &cb, fmi2False, fmi2False);
    if (bad != NULL) {
        fprintf(stderr, "fmi2_rig: a wrong GUID was accepted\n");
        fmi2FreeInstance(bad);
        return 1;
    }
    fmi2Component c = fmi2Instantiate("rig", fmi2CoSimulation, guid, "file:///tmp", &cb, fmi2False, fmi2False);
    if (c == NULL) {
        fprintf(stderr, "fmi2_rig: fmi2Instantiate returned NULL\n");
        return 1;
    }
    EXPECT_OK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    EXPECT_OK(fmi2EnterInitializationMode(c));
    EXPECT_OK(fmi2ExitInitializationMode(c));
    double t = 0.0;
    fmi2FMUstate saved = NULL;
    long half = steps / 2;
    for (long i = 0; i < steps; i++) {
        if (can_state && i == half) EXPECT_OK(fmi2GetFMUstate(c, &saved));
        EXPECT_OK(fmi2DoStep(c, t, h, fmi2True));
        t = (double)(i + 1) * h;
    }
    EXPECT_OK(fmi2GetReal(c, vrs, (size_t)nv, values));
    for (int i = 0; i < nv; i++) {
        printf("%s=%.17g\n", names[i], values[i]);
        if (!isfinite(values[i])) {
            fprintf(stderr, "fmi2_rig: output %s is not finite\n", names[i]);
            return 1;
        }
    }
    if (can_state) {
        /* Back to the middle and on to the end again: the same outputs, bitwise. */
        EXPECT_OK(fmi2SetFMUstate(c, saved));
        t = (double)half * h;
        for (long i = half; i < steps; i++) {
            EXPECT_OK(fmi2DoStep(c, t, h, fmi2False));
            t = (double)(i + 1) * h;
        }
        EXPECT_OK(fmi2GetReal(c, vrs, (size_t)nv, again));
        if (memcmp(values, again, sizeof(fmi2Real) * (size_t)nv) != 0) {
            fprintf(stderr, "fmi2_rig: replay after fmi2SetFMUstate differs\n");
            return 1;
        }
        EXPECT_OK(fmi2FreeFMUstate(c, &saved));
        printf("state_replay=bitwise\n");
    }
    EXPECT_OK(fmi2Terminate(c));
    fmi2FreeInstance(c);
    if (errors_logged) {
        /* The wrong-GUID instantiation is expected to log one error. */
        printf("errors_logged=%d\n", errors_logged);
    }
    printf("fmi2_rig: passed\n");
    return 0;
}
