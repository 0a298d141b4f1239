/* fmu_closed_loop.c - plant and control law in one FMU: the sampled-data loop of
 * telecrane.simulation (law at t_k = t0 + k Ts from x(t_k), input held, Ts / h RK4 substeps). */
#include "tc_fmu_parts.h"

typedef struct {
    tc_plant_part pl;
    tc_ctrl_part cp;
} tc_loop;

size_t tc_model_size(void) { return sizeof(tc_loop); }

static long substeps(const tc_data *d, char *msg, size_t len)
{
    const double r = TC_FMU_TS / d->r[TC_VR_H];
    const long m = (long)floor(r + 0.5);
    if (m < 1 || fabs((double)m - r) > 1e-6) {
        snprintf(msg, len, "parameter h = %.17g s: expected Ts / h to be a whole number (Ts = "
                 "%.17g s); choose h = Ts / substeps.", d->r[TC_VR_H], TC_FMU_TS);
        return 0;
    }
    return m;
}

int tc_model_setup(void *m, tc_data *d, char *msg, size_t len)
{
    tc_loop *lp = (tc_loop *)m;
    if (plant_setup(&lp->pl, d, msg, len) || substeps(d, msg, len) == 0) {
        return 1;
    }
    return ctrl_setup(&lp->cp, msg, len);
}

int tc_model_outputs(void *m, tc_data *d, char *msg, size_t len)
{
    tc_loop *lp = (tc_loop *)m;
    int i;
    if (!lp->cp.have_next && ctrl_compute(&lp->cp, d, lp->pl.x, msg, len)) {
        return 1;
    }
    plant_write(&lp->pl, d);
    for (i = 0; i < 3; ++i) {
        d->r[TC_VR_U + i] = lp->cp.u[i];
    }
    return 0;
}

int tc_model_do_step(void *m, tc_data *d, double t, double H, char *msg, size_t len)
{
    tc_loop *lp = (tc_loop *)m;
    const long n = ctrl_samples(H, msg, len);
    const long sub = substeps(d, msg, len);
    long j;
    (void)t;
    if (n == 0 || sub == 0) {
        return 1;
    }
    for (j = 0; j < n; ++j) {
        const double tk = d->t0 + (double)lp->cp.k * TC_FMU_TS;
        if (!lp->cp.have_next && ctrl_compute(&lp->cp, d, lp->pl.x, msg, len)) {
            return 1;
        }
        if (plant_advance(&lp->pl, tk, TC_FMU_TS, sub, lp->cp.u, msg, len)) {
            return 1;
        }
        ctrl_commit(&lp->cp);
    }
    return 0;
}
