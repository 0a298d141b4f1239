/* tc_law.c - shared pieces of the control laws (see tc_law.h). */
#include "tc_law.h"
#include "tc_crane.h"

tc_real tc_switch(int code, tc_real s, tc_real phi)
{
    if (code == TC_SW_SIGN) {
        if (s > TC_R(0.0)) {
            return TC_R(1.0);
        }
        if (s < TC_R(0.0)) {
            return TC_R(-1.0);
        }
        return TC_R(0.0) * s; /* keeps NaN a NaN, like numpy.sign */
    }
    if (code == TC_SW_SAT) {
        const tc_real r = s / phi;
        if (r > TC_R(1.0)) {
            return TC_R(1.0);
        }
        if (r < TC_R(-1.0)) {
            return TC_R(-1.0);
        }
        return r;
    }
    if (code == TC_SW_TANH) {
        return TC_TANH(s / phi);
    }
    return s / (TC_FABS(s) + phi);
}

void tc_solve3(const tc_real A[9], const tc_real b[3], tc_real out[3])
{
    tc_real a00 = A[0], a01 = A[1], a02 = A[2];
    tc_real a10 = A[3], a11 = A[4], a12 = A[5];
    tc_real a20 = A[6], a21 = A[7], a22 = A[8];
    tc_real b0 = b[0], b1 = b[1], b2 = b[2];
    tc_real t, m, x0, x1, x2;
#define TC_SWAP(a, b) (t = (a), (a) = (b), (b) = t)
    /* pivot column 0 */
    if (TC_FABS(a10) > TC_FABS(a00) && TC_FABS(a10) >= TC_FABS(a20)) {
        TC_SWAP(a00, a10);
        TC_SWAP(a01, a11);
        TC_SWAP(a02, a12);
        TC_SWAP(b0, b1);
    } else if (TC_FABS(a20) > TC_FABS(a00)) {
        TC_SWAP(a00, a20);
        TC_SWAP(a01, a21);
        TC_SWAP(a02, a22);
        TC_SWAP(b0, b2);
    }
    if (a10 != TC_R(0.0)) {
        m = a10 / a00;
        a11 -= m * a01;
        a12 -= m * a02;
        b1 -= m * b0;
    }
    if (a20 != TC_R(0.0)) {
        m = a20 / a00;
        a21 -= m * a01;
        a22 -= m * a02;
        b2 -= m * b0;
    }
    /* pivot column 1 */
    if (TC_FABS(a21) > TC_FABS(a11)) {
        TC_SWAP(a11, a21);
        TC_SWAP(a12, a22);
        TC_SWAP(b1, b2);
    }
    if (a21 != TC_R(0.0)) {
        m = a21 / a11;
        a22 -= m * a12;
        b2 -= m * b1;
    }
#undef TC_SWAP
    x2 = b2 / a22;
    x1 = (b1 - a12 * x2) / a11;
    x0 = (b0 - a01 * x1 - a02 * x2) / a00;
    out[0] = x0;
    out[1] = x1;
    out[2] = x2;
}

void tc_rbf5(const tc_real z[5], const tc_real c[5], const tc_real inv2b2[5], tc_real out[5])
{
    int i, j;
    for (j = 0; j < 5; ++j) {
        tc_real acc = TC_R(0.0);
        for (i = 0; i < 5; ++i) {
            const tc_real d = z[i] - c[j];
            acc += d * d;
        }
        out[j] = TC_EXP(-acc * inv2b2[j]);
    }
}

void tc_limits_apply(const tc_limits *lim, tc_real u_prev[3], int *has_prev, tc_real u[3])
{
    int i;
    if (!lim->active) {
        return;
    }
    for (i = 0; i < 3; ++i) {
        tc_real v = u[i];
        if (*has_prev) {
            const tc_real up = u_prev[i] + lim->du[i];
            const tc_real dn = u_prev[i] - lim->du[i];
            if (v > up) {
                v = up;
            } else if (v < dn) {
                v = dn;
            }
        }
        if (v > lim->hi[i]) {
            v = lim->hi[i];
        } else if (v < lim->lo[i]) {
            v = lim->lo[i];
        }
        u[i] = v;
        u_prev[i] = v;
    }
    *has_prev = 1;
}

/* e (25) and the bracket v of (43) from f = [ea, eu] and da = D^alpha f. */
static void sliding(const tc_fo_params *P, const tc_real f[5], const tc_real da[5], tc_real e[3],
                    tc_real v[3])
{
    int i;
    for (i = 0; i < 3; ++i) {
        const tc_real *rho = P->rho + 2 * i;
        const tc_real lam = P->lam[i];
        const tc_real rho_eu = rho[0] * f[3] + rho[1] * f[4];
        const tc_real rho_deu = rho[0] * da[3] + rho[1] * da[4];
        const tc_real ei = da[i] + lam * f[i] + rho_eu;
        const tc_real sw = tc_switch(P->sw_code, ei, P->boundary[i]);
        e[i] = ei;
        v[i] = TC_R(2.0) * lam * da[i] + lam * lam * f[i] + rho_deu + lam * rho_eu
               + P->eta[i] * sw;
    }
}

int tc_fo_core(const tc_fo_params *P, const tc_fo_mem *m, long k, const tc_real x[10],
               tc_fo_out *o)
{
    const tc_real *q = x;
    const tc_real *dq = x + 5;
    int i;
    tc_crane_reduced(P->p, q, dq, o->Meq, o->Lnom, o->Jua);
    for (i = 0; i < 5; ++i) {
        o->f[i] = q[i] - P->qd[i];
    }
    if (P->alpha_one) {
        for (i = 0; i < 5; ++i) {
            o->da[i] = dq[i];
        }
    } else if (tc_stream_step(&P->da, k, m->da_mem, P->rates ? dq : o->f, o->da) != 0) {
        return 1;
    }
    sliding(P, o->f, o->da, o->e, o->v);
    if (P->alpha_one) {
        for (i = 0; i < 3; ++i) {
            o->w3[i] = o->v[i];
        }
        return 0;
    }
    if (tc_stream_step(&P->outer, k, m->outer_mem, o->v, o->w3) != 0) {
        return 1;
    }
    if (P->split) {
        for (i = 0; i < 3; ++i) {
            const tc_real y = o->w3[i];
            o->w3[i] = (y - m->outer_prev[i]) * P->inv_ts;
            m->outer_prev[i] = y;
        }
    }
    return 0;
}
