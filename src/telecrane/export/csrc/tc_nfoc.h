/* tc_nfoc.h - the neural fractional-order controller (43), (46)-(48) (twin of nfoc_step_nb). */
#ifndef TC_NFOC_H
#define TC_NFOC_H

#include "tc_law.h"

typedef struct {
    tc_fo_params fo;     /* the shared fractional-order core (nominal model) */
    tc_real beta[5];     /* adaptation gains, eq. (47) */
    tc_real centres[5];  /* RBF centres c_j */
    tc_real inv2b2[5];   /* 1 / (2 b_j^2) */
    tc_real W0[15];      /* W_hat(0) (5x3, row-major) */
    int use_model;       /* add L_nom (spec item 18) */
    int use_estimator;   /* use and adapt the RBF estimate */
    tc_stream integ;     /* I^{2-alpha} on g (Meq^-1 e)^T (15 channels) */
} tc_nfoc_params;

typedef struct {
    tc_fo_mem fo;
    tc_real *W;        /* (15) W_hat of the last sample */
    tc_real *int_mem;  /* state block of `integ` */
} tc_nfoc_mem;

#ifdef __cplusplus
extern "C" {
#endif

/* One NFOC sample k: writes u (3) and info (6) = [e, Lhat]; returns 0 or 1 (k beyond n_max). */
int tc_law_nfoc_step(const tc_nfoc_params *P, const tc_nfoc_mem *m, long k, const tc_real x[10],
                     tc_real u[3], tc_real info[6]);

#ifdef __cplusplus
}
#endif

#endif /* TC_NFOC_H */
