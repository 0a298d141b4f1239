/* tc_smc.h - the extended sliding-mode controller (60)-(61) (twin of smc_step_nb). */
#ifndef TC_SMC_H
#define TC_SMC_H

#include "tc_law.h"

typedef struct {
    const tc_real *p;    /* packed nominal crane parameters */
    tc_real qd[5];
    tc_real lam[3];
    tc_real rho[6];      /* 3x2, row-major */
    tc_real K[3];        /* switching gains with the sign folded in: u = Ueq - K sw(s) */
    tc_real boundary[3];
    int sw_code;
} tc_smc_params;

#ifdef __cplusplus
extern "C" {
#endif

/* One SMC sample: u (3), info (6) = [s, 0, 0, 0]. The SMC is static (no state). */
void tc_law_smc_step(const tc_smc_params *P, const tc_real x[10], tc_real u[3], tc_real info[6]);

#ifdef __cplusplus
}
#endif

#endif /* TC_SMC_H */
