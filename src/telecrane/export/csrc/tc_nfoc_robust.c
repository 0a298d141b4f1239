/* tc_nfoc_robust.c - the nfoc-robust law of tc_nfoc_robust.h (the one C source of this law). */
#include "tc_nfoc_robust.h"

static void basis(const tc_nfoc_robust_params *P, const tc_real q[5], const tc_real dq[5],
                  tc_real g[])
{
    const tc_real z0 = (q[1] - P->env_c[0]) / P->env_h[0];
    const tc_real z1 = (q[2] - P->env_c[1]) / P->env_h[1];
    int j;
    for (j = 0; j < P->n_g; ++j) {
        if (P->inv2b2[j] < TC_R(0.0)) { /* a rate node */
            g[j] = dq[(int)P->centres[2 * j]] * P->centres[2 * j + 1];
        } else {
            const tc_real d0 = z0 - P->centres[2 * j];
            const tc_real d1 = z1 - P->centres[2 * j + 1];
            g[j] = TC_EXP(-(d0 * d0 + d1 * d1) * P->inv2b2[j]);
        }
    }
}

static void estimate(const tc_nfoc_robust_params *P, const tc_nfoc_robust_mem *m, long k,
                     const tc_real dqa[3], const tc_real g[], tc_real dhat[3])
{
    const tc_real lk = P->leakage * P->ts;
    int i, j;
    if (k == 0) {
        for (i = 0; i < 3; ++i) {
            m->eps[i] = TC_R(0.0);
            m->dqa_prev[i] = dqa[i];
        }
    } else {
        for (i = 0; i < 3; ++i) {
            const tc_real step = P->ts * (-m->wprev[i] + P->l1[i] * m->eps[i]);
            m->eps[i] += (dqa[i] - m->dqa_prev[i]) - step;
            m->dqa_prev[i] = dqa[i];
        }
    }
    for (j = 0; j < P->n_g; ++j) {
        const tc_real rate = P->ts * P->gains[j] * g[j];
        for (i = 0; i < 3; ++i) {
            tc_real *th = m->theta + 3 * j + i;
            const tc_real tm = P->theta_max[i];
            tc_real v = *th - rate * P->gamma[i] * m->eps[i];
            if (lk > TC_R(0.0)) {
                v -= lk * (*th - P->theta0[3 * j + i]);
            }
            *th = v > tm ? tm : (v < -tm ? -tm : v);
        }
    }
    for (i = 0; i < 3; ++i) {
        tc_real acc = TC_R(0.0);
        for (j = 0; j < P->n_g; ++j) {
            acc += m->theta[3 * j + i] * g[j];
        }
        dhat[i] = acc;
    }
}

int tc_law_nfoc_robust_step(const tc_nfoc_robust_params *P, const tc_nfoc_robust_mem *m,
                            long k, const tc_real x[10], tc_real u[3], tc_real info[6])
{
    tc_fo_out o;
    tc_real g[TC_NFOC_ROBUST_MAX_NODES];
    tc_real dhat[3] = {TC_R(0.0), TC_R(0.0), TC_R(0.0)};
    int i;
    if (tc_fo_core(&P->fo, &m->fo, k, x, &o) != 0) {
        return 1;
    }
    if (P->use_estimator) {
        basis(P, x, x + 5, g);
        estimate(P, m, k, x + 5, g, dhat);
    }
    for (i = 0; i < 3; ++i) {
        const tc_real *Mi = o.Meq + 3 * i;
        const tc_real Lh = Mi[0] * dhat[0] + Mi[1] * dhat[1] + Mi[2] * dhat[2];
        tc_real Li = P->use_model ? Lh + o.Lnom[i] : Lh;
        Li -= Mi[0] * o.w3[0] + Mi[1] * o.w3[1] + Mi[2] * o.w3[2];
        u[i] = Li / o.Jua[i];
        info[i] = o.e[i];
        info[3 + i] = Lh;
        m->wprev[i] = o.w3[i];
    }
    return 0;
}
