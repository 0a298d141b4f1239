/* tc_plant.c - wind, faults and the RK4 step of tc_plant.h
 * (twins of telecrane.simulation.plant). */
#include "tc_plant.h"

enum {
    F_DELTA = 0, F_RATE = 3, F_TON = 6, F_TOFF = 9, F_LOSS = 12, F_MODE = 13, F_LUFFGEO = 14,
    F_N = 15, F_D = 16, F_BETA0 = 17, F_PHI1 = 18, F_PHI3 = 21
};

void tc_wind_force(const tc_real pw[], tc_real t, tc_real out[3])
{
    const int on = pw[3] <= t && t < pw[4];
    int i;
    for (i = 0; i < 3; ++i) {
        out[i] = on ? pw[i] : TC_R(0.0);
    }
}

static tc_real onset(const tc_real pf[], int i, tc_real t)
{
    if (pf[F_TON + i] <= t && t <= pf[F_TOFF + i]) {
        return TC_R(1.0) - TC_EXP(-pf[F_RATE + i] * (t - pf[F_TON + i]));
    }
    return TC_R(0.0);
}

void tc_fault_force(const tc_real pf[], tc_real t, const tc_real q[5], const tc_real dq[5],
                    const tc_real u[3], tc_real out[3])
{
    const tc_real b1 = onset(pf, 0, t), b2 = onset(pf, 1, t), b3 = onset(pf, 2, t);
    const tc_real s = q[3], ds = dq[3];
    const tc_real Phi1 = pf[F_PHI1] * TC_SIN(q[0]) * s + pf[F_PHI1 + 1] * TC_COS(dq[0]) * s
                         + pf[F_PHI1 + 2] * TC_COS(dq[0]) * ds;
    const tc_real Phi3 = pf[F_PHI3] * TC_COS(q[2]) * s + pf[F_PHI3 + 1] * TC_SIN(dq[2]) * s
                         + pf[F_PHI3 + 2] * TC_COS(dq[2]) * ds;
    if (pf[F_MODE] != TC_R(0.0)) {
        tc_real arm;
        if (pf[F_LUFFGEO] != TC_R(0.0)) {
            const tc_real n = pf[F_N], d = pf[F_D], bl = pf[F_BETA0] + q[1];
            arm = n * d * TC_SIN(bl) / TC_SQRT(n * n + d * d - TC_R(2.0) * n * d * TC_COS(bl));
        } else {
            arm = TC_COS(q[1]);
        }
        out[1] = -pf[F_LOSS] * b2 * u[1] * arm;
    } else {
        out[1] = pf[F_DELTA + 1] * b2 * (-pf[F_LOSS] * u[1]);
    }
    out[0] = pf[F_DELTA] * b1 * Phi1;
    out[2] = pf[F_DELTA + 2] * b3 * Phi3;
}

void tc_plant_f(const tc_real p[], const tc_real pw[], const tc_real pf[], tc_real t,
                const tc_real x[10], const tc_real u[3], tc_real dx[10])
{
    tc_real wind[3], fault[3], Q[5];
    tc_wind_force(pw, t, wind);
    tc_fault_force(pf, t, x, x + 5, u, fault);
    tc_crane_generalized_force(p, x, x + 5, u, wind, fault, Q);
    tc_crane_rhs(p, x, Q, dx);
}

void tc_plant_rk4_step(const tc_real p[], const tc_real pw[], const tc_real pf[], tc_real t,
                       tc_real x[10], const tc_real u[3], tc_real h)
{
    tc_real k1[10], k2[10], k3[10], k4[10], xs[10];
    const tc_real hh = TC_R(0.5) * h;
    const tc_real h6 = h / TC_R(6.0);
    int i;
    tc_plant_f(p, pw, pf, t, x, u, k1);
    for (i = 0; i < 10; ++i) {
        xs[i] = x[i] + hh * k1[i];
    }
    tc_plant_f(p, pw, pf, t + hh, xs, u, k2);
    for (i = 0; i < 10; ++i) {
        xs[i] = x[i] + hh * k2[i];
    }
    tc_plant_f(p, pw, pf, t + hh, xs, u, k3);
    for (i = 0; i < 10; ++i) {
        xs[i] = x[i] + h * k3[i];
    }
    tc_plant_f(p, pw, pf, t + h, xs, u, k4);
    for (i = 0; i < 10; ++i) {
        x[i] = x[i] + h6 * (k1[i] + TC_R(2.0) * k2[i] + TC_R(2.0) * k3[i] + k4[i]);
    }
}
