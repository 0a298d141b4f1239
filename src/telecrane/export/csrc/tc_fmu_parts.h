/* tc_fmu_parts.h - the plant and controller halves shared by the telecrane FMU kinds.
 *
 * Static functions on the variables of the generated tc_fmu_vars.h: the plant half (packed
 * parameters from the FMU's parameters, initial state, RK4 steps with the input held) is used
 * by fmu_plant.c and fmu_closed_loop.c, the controller half (the generated control law of
 * telecrane.export.c_controller, stepped once per sample) by fmu_controller.c and
 * fmu_closed_loop.c.  A header of static functions, so that each FMU compiles only its half.
 */
#ifndef TC_FMU_PARTS_H
#define TC_FMU_PARTS_H

#include <math.h>
#include <stdio.h>

#include "tc_fmu_model.h"

#ifdef TC_VR_CRANE
#include "tc_fmu_params.h"
#include "tc_plant.h"

typedef struct {
    double p[TC_CRANE_NPACKED];
    double pw[TC_FMU_NPW];
    double pf[TC_FMU_NPF];
    double x[10];
} tc_plant_part;

/* 0 if x is in the model's domain (finite, rope length s > 0), else 1 with the reason */
static int plant_domain(const double x[10], double t, char *msg, size_t len)
{
    static const char *const names[10] = {"phi", "psi", "q", "s", "theta", "phi_dot",
                                          "psi_dot", "q_dot", "s_dot", "theta_dot"};
    int i;
    for (i = 0; i < 10; ++i) {
        if (!isfinite(x[i])) {
            snprintf(msg, len, "t = %.9g s: the state %s became %g (the run diverged); "
                     "reduce the step h or check the inputs.", t, names[i], x[i]);
            return 1;
        }
    }
    if (!(x[3] > 0.0)) {
        snprintf(msg, len, "t = %.9g s: the rope length s = %.9g m is not > 0 (the model is "
                 "singular at s = 0); keep the payload below the boom tip.", t, x[3]);
        return 1;
    }
    return 0;
}

static int plant_setup(tc_plant_part *pl, tc_data *d, char *msg, size_t len)
{
    const double *crane = &d->r[TC_VR_CRANE];
    int opts[TC_FMU_NOPTS];
    int i;
    for (i = 0; i < TC_FMU_NOPTS; ++i) {
        opts[i] = d->b[TC_VB_OPTS + i];
    }
    if (tc_fmu_check_crane(crane, msg, len)
        || tc_fmu_check_disturbances(&d->r[TC_VR_WIND], &d->r[TC_VR_FAULT], msg, len)) {
        return 1;
    }
    if (!(d->r[TC_VR_H] > 0.0 && isfinite(d->r[TC_VR_H]))) {
        snprintf(msg, len, "parameter h: expected an internal RK4 step > 0 s (e.g. 1e-3), got "
                 "%.17g.", d->r[TC_VR_H]);
        return 1;
    }
    tc_fmu_pack_crane(crane, opts, pl->p);
    tc_fmu_pack_wind(&d->r[TC_VR_WIND], d->b[TC_VB_WIND_ON], pl->pw);
    tc_fmu_pack_faults(&d->r[TC_VR_FAULT], d->b[TC_VB_EFF80], d->b[TC_VB_FAULTS_ON], crane, opts,
                       pl->pf);
    if (d->b[TC_VB_EQUILIBRIUM]) {
        tc_fmu_initial_state(crane, pl->x);
    } else {
        for (i = 0; i < 10; ++i) {
            pl->x[i] = d->r[TC_VR_X0 + i];
        }
    }
    if (plant_domain(pl->x, d->t0, msg, len)) {
        return 1;
    }
    tc_fmu_holding_inputs(pl->p, pl->x, &d->r[TC_VR_HOLD]);
    tc_fmu_static_deformations(crane, &d->r[TC_VR_QBAR], &d->r[TC_VR_SBAR]);
    return 0;
}

static void plant_write(const tc_plant_part *pl, tc_data *d)
{
    int i;
    for (i = 0; i < 10; ++i) {
        d->r[TC_VR_X + i] = pl->x[i];
    }
}

/* n RK4 steps of size H / n from t with u held (the substeps of telecrane.simulation) */
static int plant_advance(tc_plant_part *pl, double t, double H, long n, const double u[3],
                         char *msg, size_t len)
{
    const double hs = H / (double)n;
    long j;
    for (j = 0; j < n; ++j) {
        tc_plant_rk4_step(pl->p, pl->pw, pl->pf, t + (double)j * hs, pl->x, u, hs);
    }
    return plant_domain(pl->x, t + H, msg, len);
}
#endif /* TC_VR_CRANE */

#ifdef TC_FMU_CTRL_HEADER
#include TC_FMU_CTRL_HEADER

typedef struct {
    TC_CTRL_STATE st;   /* the law's state at the current sample, before its step */
    TC_CTRL_STATE next; /* after the step at the current sample */
    double u[3];
    int have_next;
    long k; /* the current sample: t_k = t0 + k Ts */
} tc_ctrl_part;

static int ctrl_setup(tc_ctrl_part *cp, char *msg, size_t len)
{
    if (fabs(TC_CTRL_TS - TC_FMU_TS) > 1e-12 * TC_FMU_TS) {
        snprintf(msg, len, "the control law was generated for Ts = %.17g s, the FMU for %.17g s; "
                 "rebuild the FMU.", (double)TC_CTRL_TS, TC_FMU_TS);
        return 1;
    }
    TC_CTRL_INIT(&cp->st);
    cp->have_next = 0;
    cp->k = 0;
    return 0;
}

/* the meaning of a tc_<law>_step error code (telecrane.export.c_controller.ERROR_CODES) */
static const char *ctrl_reason(int rc)
{
    switch (rc) {
    case TC_ERR_STATE: return "the law's state is not initialised";
    case TC_ERR_TIME: return "t is not the next sample k Ts";
    case TC_ERR_RANGE: return "past the samples the law's tables were built for";
    case TC_ERR_INPUT: return "a non-finite state was measured";
    case TC_ERR_ROPE: return "the measured rope length s is not > 0";
    default: return "unknown code";
    }
}

/* the law's step at the current sample from the state x (from the saved state: idempotent).
 * The law's clock starts at the experiment's start: it is given t = k Ts. */
static int ctrl_compute(tc_ctrl_part *cp, const tc_data *d, const double x[10], char *msg,
                        size_t len)
{
    const double t = (double)cp->k * TC_FMU_TS;
    int rc;
    if ((long)TC_CTRL_N_MAX > 0 && cp->k >= (long)TC_CTRL_N_MAX) { /* 0: unlimited */
        snprintf(msg, len, "t = %.9g s: the control law's tables end after %ld samples (the "
                 "scenario's t_end); export the FMU for a longer t_end.", d->t0 + t,
                 (long)TC_CTRL_N_MAX);
        return 1;
    }
    cp->next = cp->st;
    rc = TC_CTRL_STEP(&cp->next, t, x, cp->u);
    if (rc != TC_OK) {
        snprintf(msg, len, "t = %.9g s: the control law refused the sample (code %d: %s).",
                 d->t0 + t, rc, ctrl_reason(rc));
        return 1;
    }
    if (!isfinite(cp->u[0]) || !isfinite(cp->u[1]) || !isfinite(cp->u[2])) {
        snprintf(msg, len, "t = %.9g s: the control law returned u = [%g, %g, %g]; expected "
                 "finite inputs (the closed loop diverged?).", d->t0 + t, cp->u[0], cp->u[1],
                 cp->u[2]);
        return 1;
    }
    cp->have_next = 1;
    return 0;
}

static void ctrl_commit(tc_ctrl_part *cp)
{
    cp->st = cp->next;
    cp->have_next = 0;
    cp->k += 1;
}

/* the number of samples in a communication step H (a whole number of Ts), or 0 */
static long ctrl_samples(double H, char *msg, size_t len)
{
    const double r = H / TC_FMU_TS;
    const long n = (long)floor(r + 0.5);
    if (n < 1 || fabs((double)n - r) > 1e-6) {
        snprintf(msg, len, "communication step %.17g s: expected a whole multiple of the "
                 "controller period Ts = %.17g s (the law is sampled at Ts); use a step of Ts.",
                 H, TC_FMU_TS);
        return 0;
    }
    return n;
}
#endif /* TC_FMU_CTRL_HEADER */

#endif /* TC_FMU_PARTS_H */
