/*
 * Cross-platform check of the FMU binaries: loads DBTD and BitRock from one binaries/
 * folder, instantiates both, runs 1 s of the paper's baseline through DBTD (1 ms steps)
 * and 10 steady steps of BitRock, and prints the results with 17 digits, one "name value"
 * per line, for scripts/cross-check.sh to compare with the native build's.
 *
 *   driver DIR EXT DBTD_GUID BITROCK_GUID     (loads DIR/DBTD.EXT and DIR/BitRock.EXT)
 *
 * The FMI 2.0 types come from include/dbtd_fmi2.h (declared from the standard); value
 * references are those of the modelDescription.xml files.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

#include "../../include/dbtd_fmi2.h"

typedef fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                     const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*Setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*Simple)(fmi2Component);
typedef fmi2Status (*RealIO)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*RealSet)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef const char *(*Text)(void);

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list ap;
    (void)env;
    fprintf(stderr, "[%s] %s (%d): ", name ? name : "", category ? category : "", (int)status);
    va_start(ap, message);
    vfprintf(stderr, message, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static int failures = 0;

static void check(int ok, const char *what) {
    if (!ok) {
        fprintf(stderr, "FAILED: %s\n", what);
        failures++;
    }
}

typedef struct {
    void *lib;
    Instantiate instantiate;
    Setup setup;
    Simple enter, exit_init, terminate;
    RealIO get_real;
    RealSet set_real;
    DoStep do_step;
    FreeInstance free_instance;
    Text version, types;
} Fmu;

static void *sym(void *lib, const char *name) {
#ifdef _WIN32
    void *p = (void *)GetProcAddress((HMODULE)lib, name);
#else
    void *p = dlsym(lib, name);
#endif
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

static Fmu load(const char *dir, const char *id, const char *ext) {
    char path[4096];
    Fmu f;
    snprintf(path, sizeof path, "%s/%s.%s", dir, id, ext);
#ifdef _WIN32
    f.lib = (void *)LoadLibraryA(path);
#else
    f.lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
    if (!f.lib) {
        fprintf(stderr, "cannot load %s\n", path);
        exit(2);
    }
    /* Object to function pointer through memcpy: ISO C has no direct conversion. */
#define LOAD(field, name) do { void *p_ = sym(f.lib, name); memcpy(&f.field, &p_, sizeof p_); } while (0)
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(setup, "fmi2SetupExperiment");
    LOAD(enter, "fmi2EnterInitializationMode");
    LOAD(exit_init, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(get_real, "fmi2GetReal");
    LOAD(set_real, "fmi2SetReal");
    LOAD(do_step, "fmi2DoStep");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(version, "fmi2GetVersion");
    LOAD(types, "fmi2GetTypesPlatform");
#undef LOAD
    return f;
}

int main(int argc, char **argv) {
    static const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    /* DBTD.fmu: inputs omega0, v0, w0 (0..2); outputs x y z theta vx vy vz omega (1000..). */
    static const fmi2ValueReference dbtd_out[] = {1000, 1001, 1002, 1003, 1004, 1005, 1006, 1007};
    static const char *const dbtd_names[] = {"x", "y", "z", "theta", "vx", "vy", "vz", "omega"};
    /* BitRock.fmu: inputs x y z theta vx vy vz omega (0..7); outputs Fx Fy Fz TOB (1000..). */
    static const fmi2ValueReference br_kin[] = {2, 3};
    static const fmi2ValueReference br_speed[] = {6, 7};
    static const fmi2ValueReference br_out[] = {1000, 1001, 1002, 1003};
    static const char *const br_names[] = {"Fx", "Fy", "Fz", "TOB"};
    double v[8], zt[2], speed[2];
    const double h = 1e-3;
    fmi2Component c;
    Fmu d, b;
    int i;

    if (argc != 5) {
        fprintf(stderr, "usage: %s DIR EXT DBTD_GUID BITROCK_GUID\n", argv[0]);
        return 2;
    }
    d = load(argv[1], "DBTD", argv[2]);
    b = load(argv[1], "BitRock", argv[2]);
    check(strcmp(d.version(), "2.0") == 0, "fmi2GetVersion");
    check(strcmp(d.types(), "default") == 0, "fmi2GetTypesPlatform");

    c = d.instantiate("dbtd", fmi2CoSimulation, argv[3], "file:///tmp", &cb, 0, 0);
    check(c != NULL, "DBTD instantiate");
    if (!c) return 1;
    check(d.setup(c, 0, 0.0, 0.0, 0, 0.0) == fmi2OK, "DBTD setup");
    check(d.enter(c) == fmi2OK, "DBTD enter initialization");
    check(d.exit_init(c) == fmi2OK, "DBTD exit initialization");
    for (i = 0; i < 1000; i++) {
        if (d.do_step(c, i * h, h, 1) != fmi2OK) {
            check(0, "DBTD doStep");
            break;
        }
    }
    check(d.get_real(c, dbtd_out, 8, v) == fmi2OK, "DBTD getReal");
    for (i = 0; i < 8; i++) printf("DBTD.%s %.17g\n", dbtd_names[i], v[i]);
    check(d.terminate(c) == fmi2OK, "DBTD terminate");
    d.free_instance(c);

    c = b.instantiate("bitrock", fmi2CoSimulation, argv[4], "file:///tmp", &cb, 0, 0);
    check(c != NULL, "BitRock instantiate");
    if (!c) return 1;
    check(b.setup(c, 0, 0.0, 0.0, 0, 0.0) == fmi2OK, "BitRock setup");
    check(b.enter(c) == fmi2OK, "BitRock enter initialization");
    check(b.exit_init(c) == fmi2OK, "BitRock exit initialization");
    /* Steady drilling at the start values of the kinematics: advance (z, theta). */
    check(b.get_real(c, br_speed, 2, speed) == fmi2OK, "BitRock getReal speeds");
    for (i = 0; i < 10; i++) {
        zt[0] = (i + 1) * h * speed[0];
        zt[1] = (i + 1) * h * speed[1];
        check(b.set_real(c, br_kin, 2, zt) == fmi2OK, "BitRock setReal");
        check(b.do_step(c, i * h, h, 1) == fmi2OK, "BitRock doStep");
    }
    check(b.get_real(c, br_out, 4, v) == fmi2OK, "BitRock getReal");
    for (i = 0; i < 4; i++) printf("BitRock.%s %.17g\n", br_names[i], v[i]);
    check(b.terminate(c) == fmi2OK, "BitRock terminate");
    b.free_instance(c);
    if (failures) fprintf(stderr, "%d checks failed\n", failures);
    return failures ? 1 : 0;
}
