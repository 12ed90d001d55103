/* A program compiled against the 1.5 layout of dbtd_outputs (it ends with n_blades, before
 * stuck_lateral of 1.6) keeps working with this library: its struct is written only as far
 * as its struct_size, and every field it has reads as a 1.6 program's. A 1.6 program reads
 * stuck_lateral: with the rigid lateral wall at 40 r/min the bit centre is held now and
 * then, and released. Under ASan any access past the 1.5 struct fails this rig. */
#include <stddef.h>

#include "check.h"

/* The 1.5 dbtd_outputs, field for field. */
typedef struct {
    size_t struct_size;
    double time, x, y, z, theta, vx, vy, vz, omega, rpm, fx, fy, wob, tob, top_torque,
        string_force;
    uint64_t contact_events;
    uint32_t blades_in_contact, stuck, stuck_axial, n_blades;
} outputs_1_5;

/* The 1.5 struct followed by bytes the library must not touch. */
typedef struct {
    outputs_1_5 o;
    unsigned char guard[16];
} guarded_1_5;

int main(void) {
    CHECK(sizeof(outputs_1_5) == offsetof(dbtd_outputs, stuck_lateral));
    CHECK(offsetof(outputs_1_5, n_blades) == offsetof(dbtd_outputs, n_blades));
    CHECK(DBTD_VERSION >= 1006000);

    dbtd_params p = {.struct_size = sizeof p};
    CHECK_OK(dbtd_params_default(&p));
    p.lateral_stick = 1;
    dbtd_model *m = NULL;
    CHECK_OK(dbtd_model_create(&p, &m));

    unsigned long held = 0, free_steps = 0, releases = 0;
    uint32_t was = 0;
    for (int i = 0; i < 40000 && releases < 2; i++) {
        CHECK_OK(dbtd_model_advance(m, 1e-3));
        dbtd_outputs now = {.struct_size = sizeof now};
        CHECK_OK(dbtd_model_outputs(m, &now));
        CHECK(now.struct_size == sizeof now && now.stuck_lateral <= 1 && now.reserved == 0);
        held += now.stuck_lateral;
        free_steps += !now.stuck_lateral;
        releases += was && !now.stuck_lateral;
        was = now.stuck_lateral;

        guarded_1_5 old;
        memset(&old, 0xA5, sizeof old);
        old.o.struct_size = sizeof old.o;
        CHECK_OK(dbtd_model_outputs(m, (dbtd_outputs *)(void *)&old.o));
        CHECK(old.o.struct_size == sizeof old.o);
        CHECK(memcmp((char *)&old.o + sizeof(size_t), (char *)&now + sizeof(size_t),
                     sizeof old.o - sizeof(size_t)) == 0);
        for (size_t g = 0; g < sizeof old.guard; g++) CHECK(old.guard[g] == 0xA5);
    }
    CHECK(held > 0 && free_steps > 0 && releases >= 2);

    /* A size below the 1.5 layout is refused, and nothing is written. */
    outputs_1_5 small;
    memset(&small, 0x5A, sizeof small);
    small.struct_size = sizeof small - 4;
    CHECK_ERROR(dbtd_model_outputs(m, (dbtd_outputs *)(void *)&small),
                DBTD_STATUS_WRONG_STRUCT_SIZE, "dbtd_outputs.struct_size");
    CHECK(small.n_blades == 0x5A5A5A5Au);

    dbtd_model_free(m);
    printf("%lu checks passed: %lu ms held, %lu free, %lu releases\n", checks_passed, held,
           free_steps, releases);
    return 0;
}
