/* tc_foc.c - the FOC oracle of tc_foc.h (the one C source of this law).
 *
 * The fault force is affine in u: (diag(Jua) + A) u = L - Weq - f0 - Meq w is solved exactly,
 * f0 = f_fault(u = 0) and the columns of A from unit inputs. */
#include "tc_foc.h"
#include "tc_plant.h"

int tc_law_foc_step(const tc_foc_params *P, const tc_fo_mem *m, long k, tc_real t,
                    const tc_real x[10], tc_real u[3], tc_real info[6])
{
    tc_fo_out o;
    tc_real wind[3], Weq[3], f0[3], fj[3], uj[3], rhs[3], A[9];
    const tc_real *q = x;
    const tc_real *dq = x + 5;
    int i, j;
    if (tc_fo_core(&P->fo, m, k, x, &o) != 0) {
        return 1;
    }
    tc_wind_force(P->pw, t, wind);
    tc_crane_weq(P->fo.p, q, wind, Weq);
    for (i = 0; i < 3; ++i) {
        uj[i] = TC_R(0.0);
    }
    tc_fault_force(P->pf, t, q, dq, uj, f0);
    for (j = 0; j < 3; ++j) {
        for (i = 0; i < 3; ++i) {
            uj[i] = TC_R(0.0);
        }
        uj[j] = TC_R(1.0);
        tc_fault_force(P->pf, t, q, dq, uj, fj);
        for (i = 0; i < 3; ++i) {
            A[3 * i + j] = fj[i] - f0[i];
        }
    }
    for (i = 0; i < 3; ++i) {
        const tc_real *Mi = o.Meq + 3 * i;
        A[4 * i] += o.Jua[i];
        rhs[i] = o.Lnom[i] - Weq[i] - f0[i] - (Mi[0] * o.w3[0] + Mi[1] * o.w3[1] + Mi[2] * o.w3[2]);
    }
    tc_solve3(A, rhs, u);
    for (i = 0; i < 3; ++i) {
        A[4 * i] -= o.Jua[i];
    }
    for (i = 0; i < 3; ++i) {
        const tc_real *Ai = A + 3 * i;
        info[i] = o.e[i];
        info[3 + i] = -(Weq[i] + f0[i] + Ai[0] * u[0] + Ai[1] * u[1] + Ai[2] * u[2]);
    }
    return 0;
}
