/* tc_stream.h - streaming fractional operators in C99 (twin of telecrane.fractional.stream).
 *
 * One sample in, one value out, n_channels at once.  Every operator is the discrete convolution
 *
 *     out_k = C * ( sum_{m=0}^{k} omega_m g_{k-m} + e_k f_0 ),        g_0 = 0
 *
 * (L1 for the Caputo and Riemann-Liouville derivatives, g_j = f_j - f_{j-1}; product trapezoidal
 * for the fractional integral I^mu, g_j = f_j).  history TC_HIST_EXACT keeps every g (O(k) per
 * step); TC_HIST_FAST keeps the last `lag` exactly and the older ones in sum-of-exponentials
 * recurrences (per exponential i and channel c):
 *
 *     U_i(k) = exp(-sigma_i) U_i(k-1) + exp(-sigma_i L) g_{k-L}
 *     V_i(k) = exp(-sigma_i) (V_i(k-1) + U_i(k-1)) + L exp(-sigma_i L) g_{k-L}   (moment only)
 *
 * The start weights e_k are computed, not tabulated: Riemann-Liouville e_0 = 1,
 * e_k = (1 - nu) k^-nu; product trapezoidal e_k = (k-1)^p - (k-p) k^(p-1) (p = mu + 1; for
 * k >= 4 by the binomial series of telecrane.fractional.weights.pt_endpoint); Caputo e_k = 0.
 *
 * The operator (tc_stream) is constant data; its state is a caller-owned block of
 * tc_stream_mem_size() reals laid out as f0[c], fprev[c], buf[n_buf][c], U[n_exp][cs],
 * V[n_exp or 0][cs] (cs = c rounded up to even: the sums are swept in blocks of 4 and 2
 * channels, which compilers pack into SIMD registers even at -O2); the sample index k is the
 * caller's.  -march=native lets the compiler use wider SIMD (AVX) with the same numbers:
 * -std=c99 keeps gcc from contracting a * b + c into fused multiply-adds (docs/export.md).
 */
#ifndef TC_STREAM_H
#define TC_STREAM_H

#include "tc_real.h"

#define TC_KIND_CAPUTO 0
#define TC_KIND_RL 1
#define TC_KIND_INTEGRAL 2
#define TC_KIND_IDENTITY 3
#define TC_HIST_EXACT 0
#define TC_HIST_FAST 1
#define TC_START_NONE 0
#define TC_START_RL 1
#define TC_START_PT 2
#define TC_PT_SERIES_FROM 4
#define TC_PT_SERIES_TERMS 64
#define TC_STREAM_MAX_CHANNELS 16 /* most channels of one stream (the NFOC integral has 15) */

typedef struct {
    int kind;              /* TC_KIND_* */
    int history;           /* TC_HIST_* */
    int n_channels;        /* c */
    long n_max;            /* samples the stream may take (k = 0 .. n_max - 1) */
    int lag;               /* L: recent terms summed exactly (fast history) */
    tc_real scale;         /* C */
    const tc_real *omega;  /* omega_0 .. omega_{L-1} (fast) or omega_0 .. omega_{n_max-1} (exact) */
    int start;             /* TC_START_*: rule of the start weights e_k */
    tc_real order;         /* nu (RL) or p = mu + 1 (PT) */
    const tc_real *binom;  /* TC_PT_SERIES_TERMS binomial coefficients C(p, j) (PT only) */
    int n_exp;             /* exponentials of the fast history */
    const tc_real *decay;      /* exp(-sigma_i) */
    const tc_real *decay_m1;   /* exp(-sigma_i) - 1 (the float build decays by U + dm1 U: a
                                  decay near 1 keeps sigma's digits that float32 would lose) */
    const tc_real *decay_lag;  /* exp(-sigma_i L) */
    const tc_real *w0;         /* weights on U */
    const tc_real *w1;         /* weights on V */
    int moment;            /* 1: the first-moment recurrence V is used */
} tc_stream;

#ifdef __cplusplus
extern "C" {
#endif

/* Number of reals of the state block of `op`. */
long tc_stream_mem_size(const tc_stream *op);

/* Take sample f (c) at index k (0 at the first sample) and write the operator's value to out.
 * mem must have been zeroed before k = 0.  Returns 0, or 1 if k is outside [0, n_max) (or the
 * stream has more than TC_STREAM_MAX_CHANNELS channels). */
int tc_stream_step(const tc_stream *op, long k, tc_real *mem, const tc_real *f, tc_real *out);

#ifdef __cplusplus
}
#endif

#endif /* TC_STREAM_H */
