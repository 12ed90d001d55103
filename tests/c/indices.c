/* Indices over series the rig recorded itself, on signals whose answers are known. */
#include <math.h>

#include "check.h"

#define TWO_PI 6.28318530717958647692

int main(void) {
    enum { N = 20000 };
    static double s[N], x[N], y[N];
    const double dt = 0.001, f = 0.5, w0 = 4.0;
    /* A speed swinging between 0 and 2 omega0 once per cycle: SSI = 1, SSFI = 0. */
    for (int i = 0; i < N; i++) s[i] = w0 * (1.0 - cos(TWO_PI * f * i * dt));
    double found = 0.0;
    CHECK_OK(dbtd_dominant_frequency(s, N, dt, &found));
    CHECK(fabs(found - f) < 0.005);
    dbtd_stick_slip ss = {.struct_size = sizeof ss};
    CHECK_OK(dbtd_stick_slip_indices(s, N, dt, f, w0, &ss));
    CHECK(ss.cycles == 10);
    CHECK(fabs(ss.ssi - 1.0) < 1e-3);
    CHECK(ss.ssfi < 1e-6 && ss.ssfi_printed < 1e-5);
    /* Alternating cycle maxima 1 and 3: coefficient of variation 0.5. */
    for (int i = 0; i < N; i++) s[i] = ((i / 2000) % 2 ? 3.0 : 1.0) * sin(TWO_PI * f * i * dt / 2.0) * sin(TWO_PI * f * i * dt / 2.0);
    CHECK_OK(dbtd_stick_slip_indices(s, N, dt, f, w0, &ss));
    CHECK(ss.cycles == 10 && fabs(ss.ssfi - 0.5) < 1e-3);
    CHECK(fabs(ss.ssfi_printed - 0.5 * sqrt(10.0)) < 1e-2);
    /* A constant signal has no dominant frequency. */
    for (int i = 0; i < N; i++) s[i] = 2.5;
    CHECK_OK(dbtd_dominant_frequency(s, N, dt, &found));
    CHECK(found == 0.0);
    /* 30 contact events in 10 s at 0.3 Hz: 10 per cycle. */
    double lvii = 0.0;
    CHECK_OK(dbtd_lvii(30, 10.0, 0.3, &lvii));
    CHECK(fabs(lvii - 10.0) < 1e-12);
    /* A centre winding clockwise under a counter-clockwise bit whirls backward. */
    for (int i = 0; i < 1000; i++) {
        x[i] = cos(0.02 * i);
        y[i] = -sin(0.02 * i);
    }
    uint32_t dir = 99;
    double turns = 0.0;
    CHECK_OK(dbtd_whirl(x, y, 1000, 1.0, &dir, &turns));
    CHECK(dir == DBTD_WHIRL_DIRECTION_BACKWARD);
    CHECK(fabs(turns + 20.0 / TWO_PI) < 0.01);
    CHECK_OK(dbtd_whirl(x, y, 1000, -1.0, &dir, &turns));
    CHECK(dir == DBTD_WHIRL_DIRECTION_FORWARD);
    CHECK_OK(dbtd_whirl(x, y, 100, 1.0, &dir, &turns));
    CHECK(dir == DBTD_WHIRL_DIRECTION_NONE);
    printf("indices: %lu checks passed\n", checks_passed);
    return 0;
}
