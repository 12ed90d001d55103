/*
 * A drill string of N lumped elements written in C, coupled to BitRock.fmu through the
 * fmi2 functions of its binary (dlopen): the C counterpart of
 * examples/python/string_bitrock.py, with the same string, steady start, stick contract
 * (docs/fmu.md) and arithmetic, so both give the same numbers.
 *
 *   string_bitrock FMU_DIR [ELEMENTS [DURATION [STEP [CSV [RPM]]]]]
 *
 * FMU_DIR is BitRock.fmu unzipped (modelDescription.xml, binaries/linux64/BitRock.so).
 * Defaults: 5 elements, 30 s, 1 ms steps, no CSV ("-" for none), top drive at 25 r/min (the
 * paper's other parameters). CSV gets t, z, theta, omega, held_rotation, held_axial, Fz,
 * TOB, top_torque. The FMI 2.0 types come from include/dbtd_fmi2.h; the value references
 * are those of BitRock's modelDescription.xml. The string uses the
 * paper's equivalent values; BitRock's parameters are read back from it.
 */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../include/dbtd_fmi2.h"

/* BitRock.fmu value references. */
enum {
    VR_X = 0, VR_Y, VR_Z, VR_THETA, VR_VX, VR_VY, VR_VZ, VR_OMEGA, VR_F_DRIVE, VR_T_DRIVE,
    VR_R = 108, VR_EPS = 110, VR_SIGMA = 111, VR_ZETA = 112, VR_MU = 113, VR_GAMMA = 114,
    VR_KAPPA = 115, VR_L_AM = 116, VR_D_AC = 118, VR_K_P = 120, VR_N_BLADES = 122,
    VR_OMEGA0 = 131, VR_V0 = 132,
    VR_FX = 1000, VR_FY, VR_FZ, VR_TOB,
    VR_HELD_ROTATION = 1036, VR_HELD_AXIAL = 1037
};

/* The paper's equivalent string (Appendix B) and initial lateral offset, SI units. */
static const double PI = 3.14159265358979323846, TAU = 6.28318530717958647692;
static const double M = 4.2e4, J = 184.0, K_A = 6.2e5, K_B = 2.6e5, K_T = 690.0;
static const double C_A = 4.9e3, C_B = 3.2e3, C_T = 8.74, X0 = 1.0e-4, Y0 = 0.0, W0 = 50e3;
/* The start perturbation of the bit's speed, rad/s (DBTD.fmu's default omega_kick). */
static const double OMEGA_KICK = 0.05;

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

typedef struct {
    void *lib;
    fmi2Component (*instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*enter_init)(fmi2Component);
    fmi2Status (*exit_init)(fmi2Component);
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
    fmi2Status (*get_boolean)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Boolean *);
    fmi2Status (*get_integer)(fmi2Component, const fmi2ValueReference *, size_t, int *);
    fmi2Status (*do_step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*terminate)(fmi2Component);
    void (*free_instance)(fmi2Component);
} Api;

/* Looks a function up; ISO C converts object to function pointers only through memcpy. */
static int bind(void *lib, const char *name, void *slot, size_t size) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "BitRock binary lacks %s\n", name);
        return 0;
    }
    memcpy(slot, &p, size);
    return 1;
}
#define BIND(api, field, name) bind((api)->lib, name, &(api)->field, sizeof (api)->field)

/* The guid="..." attribute of modelDescription.xml, into out. */
static int read_guid(const char *dir, char *out, size_t size) {
    char path[4096], text[8192];
    const char *g, *end;
    size_t n;
    FILE *f;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    f = fopen(path, "rb");
    if (!f) return 0;
    n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    g = strstr(text, "guid=\"");
    if (!g) return 0;
    g += 6;
    end = strchr(g, '"');
    if (!end || (size_t)(end - g) >= size) return 0;
    memcpy(out, g, (size_t)(end - g));
    out[end - g] = '\0';
    return 1;
}

/* Depth of cut per blade (m), axial force (N) and torque (N m) of steady drilling at the
 * nominal speeds, from the interaction's parameters p = {r, eps, sigma, zeta, mu, gamma,
 * kappa, l_am, d_ac, k_p, omega0, v0}: every blade cutting 2 pi v0 / (N omega0). */
static void steady_drilling(const double *p, int n, double *fz, double *tb) {
    double r = p[0], eps = p[1], sigma = p[2], zeta = p[3], mu = p[4], gamma = p[5];
    double kappa = p[6], l_am = p[7], d_ac = p[8], k_p = p[9], omega0 = p[10], v0 = p[11];
    double d = TAU * v0 / (n * omega0);
    double cut = fmin(d, d_ac), la = fmin(kappa * d, l_am);
    *fz = n * (zeta * eps * r * cut + r * la * sigma + k_p * fmax(d - d_ac, 0.0));
    *tb = n * (0.5 * eps * r * r * cut + 0.5 * gamma * mu * sigma * la * r * r);
}

/* The bit's velocity update: zero while held, and zero where the speed would change sign
 * within the step (the bit stops; BitRock then decides whether it sticks). */
static double advance(double v, double a, int held, double h) {
    double v1;
    if (held) return 0.0;
    v1 = v + h * a;
    return (v != 0.0 && v1 * v <= 0.0) ? 0.0 : v1;
}

#define CHECK(call)                                                   \
    do {                                                              \
        if ((call) != fmi2OK) {                                       \
            fprintf(stderr, "%s failed\n", #call);                    \
            goto done;                                                \
        }                                                             \
    } while (0)

int main(int argc, char **argv) {
    static const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    static const fmi2ValueReference kin_vr[8] = {VR_X, VR_Y, VR_Z, VR_THETA, VR_VX, VR_VY, VR_VZ, VR_OMEGA};
    static const fmi2ValueReference drive_vr[2] = {VR_F_DRIVE, VR_T_DRIVE};
    static const fmi2ValueReference load_vr[4] = {VR_FX, VR_FY, VR_FZ, VR_TOB};
    static const fmi2ValueReference held_vr[2] = {VR_HELD_ROTATION, VR_HELD_AXIAL};
    static const fmi2ValueReference interaction_vr[12] = {VR_R, VR_EPS, VR_SIGMA, VR_ZETA, VR_MU, VR_GAMMA,
                                                          VR_KAPPA, VR_L_AM, VR_D_AC, VR_K_P, VR_OMEGA0, VR_V0};
    static const fmi2ValueReference omega0_vr[1] = {VR_OMEGA0}, blades_vr[1] = {VR_N_BLADES};
    char path[4096], guid[128];
    int N = argc > 2 ? atoi(argv[2]) : 5;
    double duration = argc > 3 ? atof(argv[3]) : 30.0;
    double h = argc > 4 ? atof(argv[4]) : 1e-3;
    FILE *csv = NULL;
    Api api;
    fmi2Component c = NULL;
    double *z = NULL, *th = NULL, *vz = NULL, *om = NULL, *fa = NULL, *ta = NULL;
    double rpm0 = argc > 6 ? atof(argv[6]) : 25.0;
    double ip[12], steady[2], kin[8], drive[2], loads[4];
    int n_blades;
    fmi2Boolean held[2];
    double om0, v0, w0 = W0, m_e, j_e, ka, ca, kt, ct, w_e, x = X0, y = Y0, vx = 0.0, vy = 0.0;
    double phi = 0.0, zh = 0.0, z_up = 0.0, th_up = 0.0, t = 0.0, t_window;
    double held_time = 0.0, samples = 0.0, min_rpm = HUGE_VAL, max_rpm = -HUGE_VAL;
    double z_window = 0.0, th_window = 0.0;
    long n, step;
    int i, bit, status = 1;

    if (argc < 2 || N < 1 || N > 1000 || !(duration > 0.0) || !(h > 0.0) || duration / h > 1e8 ||
        !(rpm0 > 0.0 && rpm0 < 900.0)) {
        fprintf(stderr, "usage: %s FMU_DIR [ELEMENTS 1..1000 [DURATION [STEP [CSV|- [RPM]]]]]\n", argv[0]);
        return 2;
    }
    if (!read_guid(argv[1], guid, sizeof guid)) {
        fprintf(stderr, "%s/modelDescription.xml: no guid\n", argv[1]);
        return 1;
    }
    snprintf(path, sizeof path, "%s/binaries/linux64/BitRock.so", argv[1]);
    api.lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!api.lib) {
        fprintf(stderr, "%s\n", dlerror());
        return 1;
    }
    if (!(BIND(&api, instantiate, "fmi2Instantiate") && BIND(&api, setup, "fmi2SetupExperiment") &&
          BIND(&api, enter_init, "fmi2EnterInitializationMode") &&
          BIND(&api, exit_init, "fmi2ExitInitializationMode") && BIND(&api, set_real, "fmi2SetReal") &&
          BIND(&api, get_real, "fmi2GetReal") && BIND(&api, get_boolean, "fmi2GetBoolean") &&
          BIND(&api, get_integer, "fmi2GetInteger") &&
          BIND(&api, do_step, "fmi2DoStep") && BIND(&api, terminate, "fmi2Terminate") &&
          BIND(&api, free_instance, "fmi2FreeInstance"))) {
        dlclose(api.lib);
        return 1;
    }
    z = calloc((size_t)N, sizeof *z);
    th = calloc((size_t)N, sizeof *th);
    vz = calloc((size_t)N, sizeof *vz);
    om = calloc((size_t)N, sizeof *om);
    fa = calloc((size_t)N, sizeof *fa);
    ta = calloc((size_t)N, sizeof *ta);
    if (!z || !th || !vz || !om || !fa || !ta) goto done;
    if (argc > 5 && strcmp(argv[5], "-") != 0 && !(csv = fopen(argv[5], "w"))) {
        perror(argv[5]);
        goto done;
    }

    c = api.instantiate("bit", fmi2CoSimulation, guid, "", &cb, 0, 0);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate refused the FMU\n");
        goto done;
    }
    CHECK(api.setup(c, 0, 0.0, 0.0, 0, 0.0));
    CHECK(api.enter_init(c));
    /* The top-drive speed, then the interaction's parameters as BitRock will use them. */
    om0 = rpm0 * (PI / 30.0);
    CHECK(api.set_real(c, omega0_vr, 1, &om0));
    CHECK(api.get_real(c, interaction_vr, 12, ip));
    CHECK(api.get_integer(c, blades_vr, 1, &n_blades));
    steady_drilling(ip, n_blades, &steady[0], &steady[1]);
    v0 = ip[11];

    /* Elements: N in series give the lumped stiffness and damping. */
    m_e = M / N;
    j_e = J / N;
    ka = N * K_A;
    ca = N * C_A;
    kt = N * K_T;
    ct = N * C_T;
    w_e = w0 / N;
    /* Steady start: every element at the nominal speeds, each spring carrying the load
     * below it (the rock's steady Fz minus the weight of the elements below; TOB). */
    for (i = 0; i < N; i++) {
        z[i] = z_up + (w0 * (N - i) / N - steady[0]) / ka;
        th[i] = th_up - steady[1] / kt;
        z_up = z[i];
        th_up = th[i];
        vz[i] = v0;
        om[i] = om0;
    }
    bit = N - 1;
    om[bit] = om0 + OMEGA_KICK;

    kin[0] = x; kin[1] = y; kin[2] = z[bit]; kin[3] = th[bit];
    kin[4] = vx; kin[5] = vy; kin[6] = vz[bit]; kin[7] = om[bit];
    CHECK(api.set_real(c, kin_vr, 8, kin));
    CHECK(api.exit_init(c));

    if (csv) fprintf(csv, "t,z,theta,omega,held_rotation,held_axial,Fz,TOB,top_torque\n");
    n = (long)floor(duration / h + 0.5);
    t_window = fmin(0.25 * duration, 10.0);
    for (step = 0; step <= n; step++) {
        double ts = step * h;
        /* Spring and damper loads on each element from above, and the reaction of the one
         * below; the bit's is the drive BitRock sees. */
        for (i = 0; i < N; i++) {
            double vz_up = i == 0 ? v0 : vz[i - 1], zu = i == 0 ? zh : z[i - 1];
            double om_up = i == 0 ? om0 : om[i - 1], tu = i == 0 ? phi : th[i - 1];
            fa[i] = w_e - ca * (vz[i] - vz_up) - ka * (z[i] - zu);
            ta[i] = -ct * (om[i] - om_up) - kt * (th[i] - tu);
        }
        for (i = 0; i < N - 1; i++) {
            fa[i] += ca * (vz[i + 1] - vz[i]) + ka * (z[i + 1] - z[i]);
            ta[i] += ct * (om[i + 1] - om[i]) + kt * (th[i + 1] - th[i]);
        }
        drive[0] = fa[bit];
        drive[1] = ta[bit];
        CHECK(api.set_real(c, drive_vr, 2, drive));
        CHECK(api.get_real(c, load_vr, 4, loads));
        CHECK(api.get_boolean(c, held_vr, 2, held));
        if (csv)
            fprintf(csv, "%.10g,%.10g,%.10g,%.10g,%d,%d,%.10g,%.10g,%.10g\n", ts, z[bit], th[bit], om[bit],
                    om[bit] == 0.0, vz[bit] == 0.0, loads[2], loads[3],
                    ct * (om0 - om[0]) + kt * (phi - th[0]));
        if (ts >= t_window - 1e-9) {
            double rpm = om[bit] * 30.0 / PI;
            if (samples == 0.0) {
                z_window = z[bit];
                th_window = th[bit];
            }
            samples += 1.0;
            held_time += om[bit] == 0.0;
            min_rpm = fmin(min_rpm, rpm);
            max_rpm = fmax(max_rpm, rpm);
        }
        if (step == n) break;
        /* Explicit step of the string with the loads at t_n; a held speed stays 0. */
        for (i = 0; i < N - 1; i++) {
            vz[i] += h * fa[i] / m_e;
            om[i] += h * ta[i] / j_e;
        }
        vz[bit] = advance(vz[bit], (drive[0] - loads[2]) / m_e, held[1], h);
        om[bit] = advance(om[bit], (drive[1] - loads[3]) / j_e, held[0], h);
        vx = vx + h * (-C_B * vx - K_B * x - loads[0]) / M;
        vy = vy + h * (-C_B * vy - K_B * y - loads[1]) / M;
        x = x + h * vx;
        y = y + h * vy;
        for (i = 0; i < N; i++) {
            z[i] += h * vz[i];
            th[i] += h * om[i];
        }
        phi = phi + 0.5 * h * (om0 + om0);
        zh = zh + 0.5 * h * (v0 + v0);
        /* The motion over the step, then the step: BitRock commits it to its history. */
        kin[0] = x; kin[1] = y; kin[2] = z[bit]; kin[3] = th[bit];
        kin[4] = vx; kin[5] = vy; kin[6] = vz[bit]; kin[7] = om[bit];
        CHECK(api.set_real(c, kin_vr, 8, kin));
        CHECK(api.do_step(c, t, h, 1));
        t += h;
    }
    {
        double span = n * h - t_window;
        printf("%d-element string with BitRock.fmu, %g s at %g ms steps\n", N, duration, h * 1e3);
        printf("  mean ROP %.3f m/h, mean bit speed %.3f r/min\n", (z[bit] - z_window) / span * 3600.0,
               (th[bit] - th_window) / span * 30.0 / PI);
        printf("  bit speed %.3f .. %.3f r/min, rotation held %.4f of the time\n", min_rpm, max_rpm,
               held_time / samples);
        printf("  final z %.17g theta %.17g omega %.17g\n", z[bit], th[bit], om[bit]);
    }
    status = 0;
done:
    if (c) {
        if (api.terminate(c) != fmi2OK) status = 1;
        api.free_instance(c);
    }
    if (csv && fclose(csv) != 0) status = 1;
    free(z); free(th); free(vz); free(om); free(fa); free(ta);
    dlclose(api.lib);
    return status;
}
