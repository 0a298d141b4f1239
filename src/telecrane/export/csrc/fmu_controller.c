/* fmu_controller.c - the controller FMU: inputs the ten states, outputs [Mh, Fl, Fe] of the
 * generated control law at each sample (direct feedthrough; one law step per sample Ts). */
#include "tc_fmu_parts.h"

size_t tc_model_size(void) { return sizeof(tc_ctrl_part); }

int tc_model_setup(void *m, tc_data *d, char *msg, size_t len)
{
    (void)d;
    return ctrl_setup((tc_ctrl_part *)m, msg, len);
}

int tc_model_outputs(void *m, tc_data *d, char *msg, size_t len)
{
    tc_ctrl_part *cp = (tc_ctrl_part *)m;
    int i;
    if (ctrl_compute(cp, d, &d->r[TC_VR_X], msg, len)) {
        return 1;
    }
    for (i = 0; i < 3; ++i) {
        d->r[TC_VR_U + i] = cp->u[i];
    }
    return 0;
}

int tc_model_do_step(void *m, tc_data *d, double t, double H, char *msg, size_t len)
{
    tc_ctrl_part *cp = (tc_ctrl_part *)m;
    (void)t;
    if (ctrl_samples(H, msg, len) != 1) {
        if (msg[0] == '\0') {
            snprintf(msg, len, "communication step %.17g s: the controller FMU steps one sample "
                     "at a time; use a step of Ts = %.17g s.", H, TC_FMU_TS);
        }
        return 1;
    }
    if (!cp->have_next && tc_model_outputs(m, d, msg, len)) {
        return 1;
    }
    ctrl_commit(cp);
    return 0;
}
