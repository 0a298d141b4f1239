/* tc_smc.c - the SMC law of tc_smc.h (the one C source of this law). */
#include "tc_smc.h"
#include "tc_crane.h"

void tc_law_smc_step(const tc_smc_params *P, const tc_real x[10], tc_real u[3], tc_real info[6])
{
    tc_real Meq[9], Lnom[3], Jua[3], b[3];
    const tc_real *q = x;
    const tc_real *dq = x + 5;
    const tc_real eu0 = q[3] - P->qd[3];
    const tc_real eu1 = q[4] - P->qd[4];
    int i;
    tc_crane_reduced(P->p, q, dq, Meq, Lnom, Jua);
    for (i = 0; i < 3; ++i) {
        const tc_real *rho = P->rho + 2 * i;
        const tc_real lam = P->lam[i];
        const tc_real ea = q[i] - P->qd[i];
        const tc_real rho_eu = rho[0] * eu0 + rho[1] * eu1;
        info[i] = dq[i] + lam * ea + rho_eu;
        info[3 + i] = TC_R(0.0);
        b[i] = TC_R(2.0) * lam * dq[i] + lam * lam * ea + rho[0] * dq[3] + rho[1] * dq[4]
               + lam * rho_eu;
    }
    for (i = 0; i < 3; ++i) {
        const tc_real *Mi = Meq + 3 * i;
        const tc_real ueq = (Lnom[i] - (Mi[0] * b[0] + Mi[1] * b[1] + Mi[2] * b[2])) / Jua[i];
        const tc_real sw = tc_switch(P->sw_code, info[i], P->boundary[i]);
        u[i] = ueq - P->K[i] * sw;
    }
}
