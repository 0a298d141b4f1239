/* fmu_plant.c - the plant FMU: inputs [Mh, Fl, Fe] held over each communication step, RK4
 * steps of (at most) h inside, outputs the ten states. */
#include "tc_fmu_parts.h"

size_t tc_model_size(void) { return sizeof(tc_plant_part); }

int tc_model_setup(void *m, tc_data *d, char *msg, size_t len)
{
    tc_plant_part *pl = (tc_plant_part *)m;
    if (plant_setup(pl, d, msg, len)) {
        return 1;
    }
    plant_write(pl, d);
    return 0;
}

int tc_model_outputs(void *m, tc_data *d, char *msg, size_t len)
{
    (void)msg;
    (void)len;
    plant_write((const tc_plant_part *)m, d);
    return 0;
}

int tc_model_do_step(void *m, tc_data *d, double t, double H, char *msg, size_t len)
{
    tc_plant_part *pl = (tc_plant_part *)m;
    long n = (long)ceil(H / d->r[TC_VR_H] - 1e-9);
    if (n < 1) {
        n = 1;
    }
    return plant_advance(pl, t, H, n, &d->r[TC_VR_U], msg, len);
}
