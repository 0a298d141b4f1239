/* tc_fmu_params.c - parameter checks and packing of tc_fmu_params.h (twins of the Python). */
#include "tc_fmu_params.h"

#include <math.h>
#include <stdio.h>

/* indices into crane[] (the CraneParams field order) */
enum {
    C_MP = 0, C_LT, C_LB, C_MT, C_MB, C_JT, C_JB, C_KP, C_BP, C_KL, C_BL, C_KE, C_BE, C_RH,
    C_JH, C_A, C_D, C_N, C_K, C_GAMMA, C_LAM, C_ETA, C_G, C_H0, C_R, C_M, C_PHI0, C_PSI0,
    C_Q0, C_S0
};

/* indices into the packed vector (telecrane.crane.kernels) past the first 21 entries, which
 * are crane[0..20] in the same order */
enum {
    P_G = 21, P_B2C, P_LUFFGEO, P_WINDGEO, P_PHI0, P_PSI0, P_Q0, P_S0, P_LLS, P_LES, P_T0, P_LL0
};

/* indices into wind[] and fault[] */
enum { W_QW = 0, W_A = 1, W_K = 4, W_C = 7, W_N = 10, W_CHI = 13, W_TON = 16, W_TOFF, W_SCALE };
enum { F_DELTA = 0, F_RATE = 3, F_TON = 6, F_TOFF = 9, F_LOSS = 12, F_PHI1 = 13, F_PHI3 = 16 };

static const char *const crane_names[TC_FMU_NCRANE] = {
    "mp", "lt", "lb", "mt", "mb", "Jt", "Jb", "kp", "bp", "kl", "bl", "ke", "be", "Rh", "Jh",
    "a", "d", "n", "k", "gamma", "lam", "eta", "g", "h0", "r", "m", "phi0", "psi0", "q0", "s0"};

/* 1: must be > 0, 2: must be >= 0 (dampers), 0: other constraint below */
static const int crane_sign[TC_FMU_NCRANE] = {1, 1, 1, 1, 1, 1, 1, 1, 2, 1, 2, 1, 2, 1, 1,
                                              1, 1, 1, 1, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 1};

static const double PI = 3.14159265358979323846;

int tc_fmu_check_crane(const double crane[], char *msg, size_t len)
{
    int i;
    for (i = 0; i < TC_FMU_NCRANE; ++i) {
        const double v = crane[i];
        const char *need = 0;
        if (!isfinite(v)) {
            need = "a finite number";
        } else if (crane_sign[i] == 1 && !(v > 0.0)) {
            need = "a value > 0";
        } else if (crane_sign[i] == 2 && !(v >= 0.0)) {
            need = "a damping coefficient >= 0";
        }
        if (need) {
            snprintf(msg, len, "parameter %s: expected %s, got %.17g; set it in SI units.",
                     crane_names[i], need, v);
            return 1;
        }
    }
    if (!(crane[C_ETA] > 0.0 && crane[C_ETA] <= 1.0)) {
        snprintf(msg, len, "parameter eta: expected an efficiency in (0, 1], got %.17g.",
                 crane[C_ETA]);
        return 1;
    }
    if (!(crane[C_GAMMA] > 0.0 && crane[C_GAMMA] < PI)) {
        snprintf(msg, len, "parameter gamma: expected 0 < gamma < pi [rad], got %.17g.",
                 crane[C_GAMMA]);
        return 1;
    }
    if (!(crane[C_LAM] >= 0.0 && crane[C_LAM] < crane[C_GAMMA])) {
        snprintf(msg, len, "parameter lam: expected 0 <= lam < gamma [rad], got %.17g.",
                 crane[C_LAM]);
        return 1;
    }
    if (!(crane[C_PSI0] > -0.5 * PI && crane[C_PSI0] < 0.5 * PI)) {
        snprintf(msg, len, "parameter psi0: expected -pi/2 < psi0 < pi/2 [rad] (radians, not "
                 "degrees), got %.17g.", crane[C_PSI0]);
        return 1;
    }
    if (!(crane[C_Q0] > -0.5 * crane[C_LB])) {
        snprintf(msg, len, "parameter q0: expected q0 > -lb/2 [m], got %.17g.", crane[C_Q0]);
        return 1;
    }
    return 0;
}

int tc_fmu_check_disturbances(const double wind[], const double fault[], char *msg, size_t len)
{
    int i;
    for (i = 0; i < TC_FMU_NWIND; ++i) {
        if (!isfinite(wind[i]) || (i < W_TON && wind[i] < 0.0)) {
            snprintf(msg, len, "wind data %d: expected a finite value (>= 0 for qw, A, k, c, n, "
                     "chi), got %.17g.", i, wind[i]);
            return 1;
        }
    }
    if (!(wind[W_TOFF] >= wind[W_TON])) {
        snprintf(msg, len, "wind window: expected wind_t_on <= wind_t_off, got %.17g, %.17g.",
                 wind[W_TON], wind[W_TOFF]);
        return 1;
    }
    for (i = 0; i < 3; ++i) {
        if (!isfinite(fault[F_DELTA + i]) || !isfinite(fault[F_PHI1 + i])
            || !isfinite(fault[F_PHI3 + i]) || !(fault[F_RATE + i] > 0.0)
            || !isfinite(fault[F_RATE + i]) || !isfinite(fault[F_TON + i])
            || !(fault[F_TOFF + i] >= fault[F_TON + i])) {
            snprintf(msg, len, "fault %d: expected finite gains and coefficients, a rate > 0 and "
                     "a finite t_on <= t_off.", i + 1);
            return 1;
        }
    }
    if (!(fault[F_LOSS] >= 0.0 && fault[F_LOSS] <= 1.0)) {
        snprintf(msg, len, "fault_luff_loss: expected a fraction in [0, 1], got %.17g.",
                 fault[F_LOSS]);
        return 1;
    }
    return 0;
}

void tc_fmu_static_deformations(const double crane[], double *q_bar, double *s_bar)
{
    const double mp = crane[C_MP], g = crane[C_G], psi0 = crane[C_PSI0];
    *s_bar = mp * g / (crane[C_A] * crane[C_KP]);
    *q_bar = ((mp + crane[C_MT]) * sin(psi0) + mp / (crane[C_A] * crane[C_ETA])) * g
             / crane[C_KE];
}

void tc_fmu_initial_state(const double crane[], double x0[10])
{
    double q_bar, s_bar;
    int i;
    tc_fmu_static_deformations(crane, &q_bar, &s_bar);
    for (i = 0; i < 10; ++i) {
        x0[i] = 0.0;
    }
    x0[0] = crane[C_PHI0];
    x0[1] = crane[C_PSI0];
    x0[2] = crane[C_Q0] - q_bar;
    x0[3] = crane[C_S0] + s_bar;
}

void tc_fmu_pack_crane(const double crane[], const int opts[], double p[])
{
    double q_bar, s_bar, beta;
    int i;
    for (i = 0; i < P_G; ++i) {
        p[i] = crane[i];
    }
    p[P_G] = crane[C_G];
    p[P_B2C] = opts[0] ? 1.0 : 0.0;
    p[P_LUFFGEO] = opts[2] ? 1.0 : 0.0;
    p[P_WINDGEO] = opts[3] ? 1.0 : 0.0;
    tc_fmu_static_deformations(crane, &q_bar, &s_bar);
    p[P_PHI0] = crane[C_PHI0];
    p[P_PSI0] = crane[C_PSI0];
    p[P_LLS] = 0.0;
    if (opts[1]) { /* 'nominal': the printed references, the cylinder pre-compressed */
        p[P_Q0] = crane[C_Q0];
        p[P_S0] = crane[C_S0];
        p[P_LES] = q_bar;
    } else { /* 'initial': the springs rest at x(0) */
        p[P_Q0] = crane[C_Q0] - q_bar;
        p[P_S0] = crane[C_S0] + s_bar;
        p[P_LES] = 0.0;
    }
    p[P_T0] = crane[C_MP] * crane[C_G] / crane[C_A];
    beta = crane[C_GAMMA] - crane[C_LAM] + p[P_PSI0];
    p[P_LL0] = sqrt(crane[C_N] * crane[C_N] + crane[C_D] * crane[C_D]
                    - 2.0 * crane[C_N] * crane[C_D] * cos(beta));
}

void tc_fmu_pack_wind(const double wind[], int on, double pw[])
{
    int i;
    const double sq = wind[W_SCALE] * wind[W_QW];
    for (i = 0; i < 3; ++i) {
        const double prod = wind[W_A + i] * wind[W_K + i] * wind[W_C + i] * wind[W_N + i]
                            * wind[W_CHI + i];
        pw[i] = on ? sq * prod : 0.0;
    }
    pw[3] = wind[W_TON];
    pw[4] = wind[W_TOFF];
}

void tc_fmu_pack_faults(const double fault[], int efficiency80, int on, const double crane[],
                        const int opts[], double pf[])
{
    int i;
    for (i = 0; i < 3; ++i) {
        pf[0 + i] = on ? fault[F_DELTA + i] : 0.0;
        pf[3 + i] = fault[F_RATE + i];
        pf[6 + i] = fault[F_TON + i];
        pf[9 + i] = fault[F_TOFF + i];
        pf[18 + i] = fault[F_PHI1 + i];
        pf[21 + i] = fault[F_PHI3 + i];
    }
    pf[12] = on ? fault[F_LOSS] : 0.0;
    pf[13] = efficiency80 ? 1.0 : 0.0;
    pf[14] = opts[2] ? 1.0 : 0.0;
    pf[15] = crane[C_N];
    pf[16] = crane[C_D];
    pf[17] = crane[C_GAMMA] - crane[C_LAM];
}

void tc_fmu_holding_inputs(const double p[], const double x0[10], double u[3])
{
    const double dq[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    double Meq[9], Lnom[3], Jua[3];
    int i;
    tc_crane_reduced(p, x0, dq, Meq, Lnom, Jua);
    for (i = 0; i < 3; ++i) {
        u[i] = Lnom[i] / Jua[i];
    }
}
