/* tc_crane.c - the crane model of tc_crane.h, transliterated from telecrane.crane.kernels.
 *
 * One source for the plant in C: the controllers use tc_crane_reduced / tc_crane_weq and the
 * FMU uses tc_crane_rhs / tc_crane_generalized_force.  Tested against the numba kernels to
 * 1e-12 relative (tests/export/test_c_crane.py).
 */
#include "tc_crane.h"

enum {
    I_MP = 0, I_LT, I_LB, I_MT, I_MB, I_JT, I_JB, I_KP, I_BP, I_KL, I_BL, I_KE, I_BE, I_RH,
    I_JH, I_A, I_D, I_N, I_K, I_GAMMA, I_LAM, I_G, I_B2C, I_LUFFGEO, I_WINDGEO,
    I_PHI0, I_PSI0, I_Q0, I_S0, I_LLS, I_LES, I_T0, I_LL0
};

typedef struct {
    tc_real m11, m22, m23, m24, m25, m33, m34, m35, m44, m55;
} tc_mass;

static tc_mass mass_entries(const tc_real p[], tc_real psi, tc_real qq, tc_real s, tc_real th)
{
    tc_mass m;
    const tc_real mp = p[I_MP];
    const tc_real L = TC_R(0.5) * (p[I_LT] + p[I_LB]) + qq;
    const tc_real Lt = TC_R(0.5) * p[I_LB] + qq;
    const tc_real k = p[I_K];
    const tc_real S = TC_SIN(th - psi);
    const tc_real C = TC_COS(th - psi);
    m.m11 = p[I_JH];
    m.m22 = p[I_JT] + p[I_JB] + TC_R(0.25) * p[I_MB] * p[I_LB] * p[I_LB]
            + mp * (L * L + k * k) + p[I_MT] * Lt * Lt;
    m.m23 = mp * k;
    m.m24 = mp * (k * S - L * C);
    m.m25 = mp * s * (k * C + L * S);
    m.m33 = mp + p[I_MT];
    m.m34 = mp * S;
    m.m35 = mp * s * C;
    m.m44 = mp;
    m.m55 = mp * s * s;
    return m;
}

/* ll(psi) and its moment arm dll/dpsi of the luffing cylinder. */
static tc_real cyl_length(const tc_real p[], tc_real psi, tc_real *arm)
{
    const tc_real n = p[I_N];
    const tc_real d = p[I_D];
    const tc_real beta = p[I_GAMMA] - p[I_LAM] + psi;
    const tc_real ll = TC_SQRT(n * n + d * d - TC_R(2.0) * n * d * TC_COS(beta));
    *arm = n * d * TC_SIN(beta) / ll;
    return ll;
}

/* The 15 scalars b1..b5, g1..g5, f1..f5 of the Appendix, for q = x[0..4], dq = x[5..9]. */
static void bgf(const tc_real p[], const tc_real x[10], tc_real b[5], tc_real G[5], tc_real F[5])
{
    const tc_real phi = x[0], psi = x[1], qq = x[2], s = x[3], th = x[4];
    const tc_real dphi = x[5], dpsi = x[6], dqq = x[7], ds = x[8], dth = x[9];
    const tc_real mp = p[I_MP], lt = p[I_LT], lb = p[I_LB], mt = p[I_MT];
    const tc_real kp = p[I_KP], bp = p[I_BP], Rh = p[I_RH], a = p[I_A], k = p[I_K];
    const tc_real g = p[I_G], T0 = p[I_T0];
    const tc_real L = TC_R(0.5) * (lt + lb) + qq;
    const tc_real Lt = TC_R(0.5) * lb + qq;
    const tc_real S = TC_SIN(th - psi);
    const tc_real C = TC_COS(th - psi);
    tc_real arm;
    const tc_real ll = cyl_length(p, psi, &arm);
    const tc_real xi = Rh * (phi - p[I_PHI0]) + a * (s - p[I_S0]) + (qq - p[I_Q0]);
    const tc_real c2q = p[I_B2C] != TC_R(0.0) ? TC_R(2.0) * (mp + mt) : (TC_R(2.0) * mt + mp);

    b[0] = bp * Rh * Rh;
    b[1] = (mp * lt + (mp + mt) * lb + c2q * qq) * dqq + p[I_BL] * arm * arm;
    b[2] = bp + p[I_BE];
    b[3] = bp * a * a;
    b[4] = TC_R(2.0) * mp * s * ds;

    G[0] = Rh * T0;
    G[1] = (mp * L + TC_R(0.5) * p[I_MB] * lb + mt * Lt) * g * TC_COS(psi);
    G[2] = (mp + mt) * g * TC_SIN(psi) + T0;
    G[3] = a * T0 - mp * g * TC_COS(th);
    G[4] = mp * g * s * TC_SIN(th);

    F[0] = bp * Rh * (a * ds + dqq) + kp * Rh * xi;
    F[1] = TC_R(2.0) * mp * ds * dth * (L * S + k * C) + mp * s * dth * dth * (L * C - k * S)
           + mp * k * g * TC_SIN(psi) + p[I_KL] * (p[I_LLS] + ll - p[I_LL0]) * arm;
    F[2] = p[I_KE] * (p[I_LES] + qq - p[I_Q0]) + kp * xi + bp * (Rh * dphi + a * ds)
           - (mp * L + mt * Lt) * dpsi * dpsi + mp * (TC_R(2.0) * ds * dth * C - s * dth * dth * S);
    F[3] = bp * a * (Rh * dphi + dqq) + kp * a * xi
           - mp * (k * dpsi * dpsi + TC_R(2.0) * dqq * dpsi) * C - mp * L * dpsi * dpsi * S
           - mp * s * dth * dth;
    F[4] = mp * s * dpsi * ((TC_R(2.0) * dqq + k * dpsi) * S - L * dpsi * C);
}

/* h = b .* qdot + G + F (5). */
static void h_terms(const tc_real p[], const tc_real x[10], tc_real h[5])
{
    tc_real b[5], G[5], F[5];
    int i;
    bgf(p, x, b, G, F);
    for (i = 0; i < 5; ++i) {
        h[i] = b[i] * x[5 + i] + G[i] + F[i];
    }
}

static void pack_x(const tc_real q[5], const tc_real dq[5], tc_real x[10])
{
    int i;
    for (i = 0; i < 5; ++i) {
        x[i] = q[i];
        x[5 + i] = dq[i];
    }
}

/* Generalised wind force (5) for the printed or the geometric map. */
static void wind_gen(const tc_real p[], const tc_real q[5], const tc_real w[3], tc_real out[5])
{
    const tc_real psi = q[1], qq = q[2], s = q[3], th = q[4];
    if (p[I_WINDGEO] != TC_R(0.0)) {
        const tc_real L = TC_R(0.5) * (p[I_LT] + p[I_LB]) + qq;
        const tc_real Lt = TC_R(0.5) * p[I_LB] + qq;
        const tc_real sp = TC_SIN(psi);
        const tc_real cp = TC_COS(psi);
        out[0] = TC_R(0.0);
        out[1] = -w[0] * TC_R(0.5) * p[I_LB] * sp - w[1] * Lt * sp + w[2] * (p[I_K] * cp - L * sp);
        out[2] = (w[1] + w[2]) * cp;
        out[3] = w[2] * TC_SIN(th);
        out[4] = w[2] * s * TC_COS(th);
    } else {
        out[0] = TC_R(0.0);
        out[1] = -w[0] * TC_SIN(psi);
        out[2] = w[1] * TC_COS(psi);
        out[3] = TC_R(0.0);
        out[4] = w[2] * s * TC_COS(th);
    }
}

static tc_real jua2(const tc_real p[], tc_real psi)
{
    if (p[I_LUFFGEO] != TC_R(0.0)) {
        tc_real arm;
        (void)cyl_length(p, psi, &arm);
        return arm;
    }
    return TC_COS(psi);
}

void tc_crane_mass_matrix(const tc_real p[], const tc_real q[5], tc_real M[25])
{
    const tc_mass m = mass_entries(p, q[1], q[2], q[3], q[4]);
    int i;
    for (i = 0; i < 25; ++i) {
        M[i] = TC_R(0.0);
    }
    M[0] = m.m11;
    M[6] = m.m22;
    M[7] = m.m23;
    M[11] = m.m23;
    M[8] = m.m24;
    M[16] = m.m24;
    M[9] = m.m25;
    M[21] = m.m25;
    M[12] = m.m33;
    M[13] = m.m34;
    M[17] = m.m34;
    M[14] = m.m35;
    M[22] = m.m35;
    M[18] = m.m44;
    M[24] = m.m55;
}

void tc_crane_terms(const tc_real p[], const tc_real q[5], const tc_real dq[5], tc_real b[5],
                    tc_real G[5], tc_real F[5])
{
    tc_real x[10];
    pack_x(q, dq, x);
    bgf(p, x, b, G, F);
}

void tc_crane_generalized_force(const tc_real p[], const tc_real q[5], const tc_real dq[5],
                                const tc_real u[3], const tc_real wind[3],
                                const tc_real fault[3], tc_real Q[5])
{
    tc_real w[5];
    (void)dq; /* Q does not depend on the rates; kept for the kernels' signature */
    wind_gen(p, q, wind, w);
    Q[0] = u[0] + w[0] + fault[0];
    Q[1] = u[1] * jua2(p, q[1]) + w[1] + fault[1];
    Q[2] = u[2] + w[2] + fault[2];
    Q[3] = w[3];
    Q[4] = w[4];
}

void tc_crane_rhs(const tc_real p[], const tc_real x[10], const tc_real Q[5], tc_real dx[10])
{
    const tc_mass m = mass_entries(p, x[1], x[2], x[3], x[4]);
    tc_real h[5], r[5];
    tc_real k24, k25, k34, k35, e22, e23, e33, ra2, ra3, det, a2, a3;
    int i;
    h_terms(p, x, h);
    for (i = 0; i < 5; ++i) {
        r[i] = Q[i] - h[i];
    }
    /* Schur complement on the unactuated block (Muu diagonal): eq. (10) */
    k24 = m.m24 / m.m44;
    k25 = m.m25 / m.m55;
    k34 = m.m34 / m.m44;
    k35 = m.m35 / m.m55;
    e22 = m.m22 - k24 * m.m24 - k25 * m.m25;
    e23 = m.m23 - k24 * m.m34 - k25 * m.m35;
    e33 = m.m33 - k34 * m.m34 - k35 * m.m35;
    ra2 = r[1] - k24 * r[3] - k25 * r[4];
    ra3 = r[2] - k34 * r[3] - k35 * r[4];
    det = e22 * e33 - e23 * e23;
    a2 = (e33 * ra2 - e23 * ra3) / det;
    a3 = (e22 * ra3 - e23 * ra2) / det;
    for (i = 0; i < 5; ++i) {
        dx[i] = x[5 + i];
    }
    dx[5] = r[0] / m.m11;
    dx[6] = a2;
    dx[7] = a3;
    dx[8] = (r[3] - m.m24 * a2 - m.m34 * a3) / m.m44;
    dx[9] = (r[4] - m.m25 * a2 - m.m35 * a3) / m.m55;
}

void tc_crane_reduced(const tc_real p[], const tc_real q[5], const tc_real dq[5],
                      tc_real Meq[9], tc_real Lnom[3], tc_real Jua[3])
{
    const tc_mass m = mass_entries(p, q[1], q[2], q[3], q[4]);
    tc_real x[10], h[5];
    tc_real k24, k25, k34, k35, e23;
    pack_x(q, dq, x);
    h_terms(p, x, h);
    k24 = m.m24 / m.m44;
    k25 = m.m25 / m.m55;
    k34 = m.m34 / m.m44;
    k35 = m.m35 / m.m55;
    e23 = m.m23 - k24 * m.m34 - k25 * m.m35;
    Meq[0] = m.m11;
    Meq[1] = TC_R(0.0);
    Meq[2] = TC_R(0.0);
    Meq[3] = TC_R(0.0);
    Meq[4] = m.m22 - k24 * m.m24 - k25 * m.m25;
    Meq[5] = e23;
    Meq[6] = TC_R(0.0);
    Meq[7] = e23;
    Meq[8] = m.m33 - k34 * m.m34 - k35 * m.m35;
    Lnom[0] = h[0];
    Lnom[1] = h[1] - k24 * h[3] - k25 * h[4];
    Lnom[2] = h[2] - k34 * h[3] - k35 * h[4];
    Jua[0] = TC_R(1.0);
    Jua[1] = jua2(p, q[1]);
    Jua[2] = TC_R(1.0);
}

void tc_crane_weq(const tc_real p[], const tc_real q[5], const tc_real wind[3], tc_real out[3])
{
    const tc_mass m = mass_entries(p, q[1], q[2], q[3], q[4]);
    tc_real w[5];
    wind_gen(p, q, wind, w);
    out[0] = w[0];
    out[1] = w[1] - (m.m24 / m.m44) * w[3] - (m.m25 / m.m55) * w[4];
    out[2] = w[2] - (m.m34 / m.m44) * w[3] - (m.m35 / m.m55) * w[4];
}
