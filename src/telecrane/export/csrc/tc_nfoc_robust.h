/* tc_nfoc_robust.h - nfoc-robust: the fractional sliding law with an observer-driven estimator
 * (twin of telecrane.controllers.nfoc_robust.nfoc_robust_step_nb; docs/controllers.md). */
#ifndef TC_NFOC_ROBUST_H
#define TC_NFOC_ROBUST_H

#include "tc_law.h"

/* Largest number of basis functions (telecrane.controllers.nfoc_robust.MAX_NODES). */
#define TC_NFOC_ROBUST_MAX_NODES 64

typedef struct {
    tc_fo_params fo;          /* the shared fractional-order core (nominal model) */
    tc_real ts;               /* sample period Ts (s) */
    tc_real env_c[2];         /* envelope centre (psi, q) */
    tc_real env_h[2];         /* envelope half-width (psi, q) */
    int n_g;                  /* number of basis functions */
    const tc_real *centres;   /* (n_g x 2) normalised centres; rate nodes: (channel, 1/scale) */
    const tc_real *inv2b2;    /* (n_g) 1/(2 b^2); 0 = bias node, < 0 = rate node */
    const tc_real *gains;     /* (n_g) adaptation gain of each node relative to the bias */
    tc_real l1[3];            /* observer gains 2 omega */
    tc_real gamma[3];         /* adaptation gains omega^2 */
    const tc_real *theta0;    /* (n_g x 3) leakage target */
    tc_real theta_max[3];     /* projection bounds */
    tc_real leakage;          /* sigma of the sigma-modification (1/s) */
    int use_model;            /* add L_nom (spec item 18) */
    int use_estimator;        /* 0: Lhat = 0, no observer */
} tc_nfoc_robust_params;

typedef struct {
    tc_fo_mem fo;
    tc_real *theta;  /* (n_g x 3) weights */
    tc_real *dqa_prev; /* (3) last measured actuated rates */
    tc_real *eps;    /* (3) prediction error dqa - vhat of the rate observer */
    tc_real *wprev;  /* (3) last commanded w */
} tc_nfoc_robust_mem;

#ifdef __cplusplus
extern "C" {
#endif

/* One sample k: writes u (3) and info (6) = [e, Lhat]; returns 0 or 1 (k beyond n_max). */
int tc_law_nfoc_robust_step(const tc_nfoc_robust_params *P, const tc_nfoc_robust_mem *m,
                            long k, const tc_real x[10], tc_real u[3], tc_real info[6]);

#ifdef __cplusplus
}
#endif

#endif /* TC_NFOC_ROBUST_H */
