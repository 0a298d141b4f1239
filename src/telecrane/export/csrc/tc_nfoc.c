/* tc_nfoc.c - the NFOC law of tc_nfoc.h (the one C source of this law). */
#include "tc_nfoc.h"

int tc_law_nfoc_step(const tc_nfoc_params *P, const tc_nfoc_mem *m, long k, const tc_real x[10],
                     tc_real u[3], tc_real info[6])
{
    tc_fo_out o;
    tc_real g[5], y[3], y15[15], i15[15];
    tc_real Lh[3] = {TC_R(0.0), TC_R(0.0), TC_R(0.0)};
    int i, j;
    if (tc_fo_core(&P->fo, &m->fo, k, x, &o) != 0) {
        return 1;
    }
    if (P->use_estimator) {
        tc_rbf5(o.f, P->centres, P->inv2b2, g);
        tc_solve3(o.Meq, o.e, y);
        for (j = 0; j < 5; ++j) {
            for (i = 0; i < 3; ++i) {
                y15[3 * j + i] = g[j] * y[i];
            }
        }
        if (tc_stream_step(&P->integ, k, m->int_mem, y15, i15) != 0) {
            return 1;
        }
        for (j = 0; j < 5; ++j) {
            for (i = 0; i < 3; ++i) {
                m->W[3 * j + i] = P->W0[3 * j + i] - P->beta[j] * i15[3 * j + i];
            }
            Lh[0] += m->W[3 * j] * g[j];
            Lh[1] += m->W[3 * j + 1] * g[j];
            Lh[2] += m->W[3 * j + 2] * g[j];
        }
    }
    for (i = 0; i < 3; ++i) {
        const tc_real *Mi = o.Meq + 3 * i;
        tc_real Li = Lh[i];
        if (P->use_model) {
            Li += o.Lnom[i];
        }
        Li -= Mi[0] * o.w3[0] + Mi[1] * o.w3[1] + Mi[2] * o.w3[2];
        u[i] = Li / o.Jua[i];
        info[i] = o.e[i];
        info[3 + i] = Lh[i];
    }
    return 0;
}
