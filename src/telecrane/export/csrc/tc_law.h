/* tc_law.h - small pieces shared by the control laws: switching functions (Remark 1), a 3x3
 * solve, the RBF layer (48), actuator limits, and the fractional-order core of (24)/(43)
 * shared by NFOC and the FOC oracle.  Twins of telecrane.controllers (switching.py,
 * _kernels.py, limits.py, nfoc.fo_core_nb).
 */
#ifndef TC_LAW_H
#define TC_LAW_H

#include "tc_real.h"
#include "tc_stream.h"

#define TC_SW_SIGN 0
#define TC_SW_SAT 1
#define TC_SW_TANH 2
#define TC_SW_SIGMOID 3

#ifdef __cplusplus
extern "C" {
#endif

/* Switching function `code` of s with boundary width phi (sign: sgn 0 = 0). */
tc_real tc_switch(int code, tc_real s, tc_real phi);

/* Solve A out = b (A 3x3 row-major) by Gaussian elimination with partial pivoting. */
void tc_solve3(const tc_real A[9], const tc_real b[3], tc_real out[3]);

/* Gaussian nodes of eq. (48): out_j = exp(-sum_i (z_i - c_j)^2 inv2b2_j), 5 inputs, 5 nodes. */
void tc_rbf5(const tc_real z[5], const tc_real c[5], const tc_real inv2b2[5], tc_real out[5]);

/* Actuator limits: rate limit around the previous output, then saturation. */
typedef struct {
    int active;     /* 0: no limits (u passes unchanged) */
    tc_real lo[3];  /* lower saturation bounds (-HUGE_VAL: none) */
    tc_real hi[3];  /* upper saturation bounds (HUGE_VAL: none) */
    tc_real du[3];  /* du_max Ts (HUGE_VAL: no rate limit) */
} tc_limits;

/* Limit u in place; updates u_prev and *has_prev (the state of the limiter). */
void tc_limits_apply(const tc_limits *lim, tc_real u_prev[3], int *has_prev, tc_real u[3]);

/* ---- the fractional-order core shared by NFOC (43) and the FOC oracle (24) ---- */
typedef struct {
    const tc_real *p;    /* packed crane parameters (TC_CRANE_NPACKED) of the law's model */
    tc_real qd[5];       /* target [phi, psi, q, s, theta] */
    tc_real lam[3];      /* lambda */
    tc_real rho[6];      /* rho (3x2, row-major) */
    tc_real eta[3];      /* switching gains */
    tc_real boundary[3]; /* boundary widths (unused by sign) */
    int sw_code;         /* TC_SW_* */
    int alpha_one;       /* 1: alpha = 1 (measured rates, identity outer operator) */
    int split;           /* 1: outer order nu > 1 as d/dt of an order nu - 1 stream */
    int rates;           /* 1: D^alpha f = I^{1-alpha} of the measured rates (`da` is I^{1-a}) */
    tc_real inv_ts;      /* 1 / Ts */
    tc_stream da;        /* D^alpha on [ea, eu] (5 channels) */
    tc_stream outer;     /* D^{2(1-alpha)} (or its order nu - 1 part) on v (3 channels) */
} tc_fo_params;

typedef struct {
    tc_real *da_mem;     /* state block of `da` */
    tc_real *outer_mem;  /* state block of `outer` */
    tc_real *outer_prev; /* (3) previous outer stream output (split only) */
} tc_fo_mem;

typedef struct {
    tc_real f[5];   /* errors q - qd */
    tc_real da[5];  /* D^alpha f */
    tc_real e[3];   /* sliding variable (25) */
    tc_real v[3];   /* bracket of (43) */
    tc_real w3[3];  /* D^{2(1-alpha)} v */
    tc_real Meq[9]; /* reduced mass matrix (3x3, row-major) */
    tc_real Lnom[3];
    tc_real Jua[3];
} tc_fo_out;

/* The shared core at sample k; returns 0 or the stream's error (k beyond n_max). */
int tc_fo_core(const tc_fo_params *P, const tc_fo_mem *m, long k, const tc_real x[10],
               tc_fo_out *o);

#ifdef __cplusplus
}
#endif

#endif /* TC_LAW_H */
