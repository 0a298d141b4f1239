/* tc_stream.c - the streaming fractional operators of tc_stream.h (twin of stream_step_nb). */
#include "tc_stream.h"

/* gcc -O3 would vectorize the sweeps below over the exponentials i (an in-order reduction,
 * lane by lane) instead of over the channel pairs: measured 15 % slower than -O2.  Keep -O3 on
 * the channel pairs. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-tree-loop-vectorize")
#endif

/* U decayed by exp(-sigma): d U in double (the order of stream_step_nb, bit for bit); in float
 * U + (d - 1) U, since d = 1 - 2e-5 (the slowest exponentials) keeps only 0.3 % of sigma in
 * float32 and the long memory would drift by as much.
 *
 * Subnormal numbers: x86 CPUs take ~100 cycles per operation on them (no flush-to-zero by
 * default).  A sample g below the threshold of TC_FLUSH_IN enters the sums as zero, and
 * every TC_FLUSH_EVERY samples (after that sample's terms) a sum below 1e-200 is set to zero
 * (flush_sums): as in stream_step_nb, bit for bit; such a sample or sum changes no output by
 * more than ~1e-190.  In the NFOC's I^{2-alpha} the inputs (RBF activations far from the
 * errors times Meq^-1 e) were subnormal at 1,041 samples of the paper run, and with them the
 * sums: 0.4 us per sample; and a sum fed no more decays by d_i per sample through the whole
 * subnormal range (d_i = 1 - 2e-5 for the slowest exponentials: a third of a million
 * samples), which made the explorer's 45 s NFOC run 2-3 times slower at payload +35 % to
 * +50 %.  Flushing the sums at every sample instead doubled the cost of the NFOC step (1.9 ->
 * 3.9 us, measured); every 64 samples it is a sixty-fourth of a sweep.  Float32 flushes both
 * at every sample below 1e-30 (far below float32 resolution of any output). */
#define TC_FLUSH_EVERY 64
#ifdef TC_FLOAT
#define TC_DECAY_TABLE decay_m1
#define TC_DECAYED(dk, u) ((u) + (dk) * (u))
#define TC_FLUSH(v) ((v) * (tc_real)(TC_FABS(v) >= TC_R(1e-30))) /* branch-free: SIMD */
#define TC_FLUSH_IN(v) TC_FLUSH(v)
#else
#define TC_DECAY_TABLE decay
#define TC_DECAYED(dk, u) ((dk) * (u))
#define TC_FLUSH(v) (v)
#define TC_FLUSH_IN(v) (fabs(v) < 1e-200 ? 0.0 : (v))
#endif

/* ---- the exponential sums of the fast history, one block of channels at a time ----
 *
 * Per exponential i and channel c (g = g_{k-L}, the sample leaving the exact window):
 *     U_i <- d_i U_i + dl_i g,      V_i <- d_i (V_i + U_i) + L dl_i g,
 *     acc_c += w0_i U_i (every i), then acc_c += w1_i V_i (every i).
 * Each channel's sum runs over i in the order of stream_step_nb, so C and numba agree to the
 * last bit; channels are independent, so the sweep goes block by block (4 or 2 channels) with
 * the block's accumulators in registers over all i.  Each statement is written once per
 * channel of the block (TC_EACH4, TC_EACH2), all loads before the stores through restrict
 * pointers, so that compilers pack the block into SIMD registers (SSE2 at -O2, AVX with
 * -march=native).  For the first moment L = 2 (product trapezoidal, checked by the generator):
 * L dl g is (dl g) + (dl g), exactly (lag * dl) * g of stream_step_nb. */
#define TC_EACH4(M) M(0) M(1) M(2) M(3)
#define TC_EACH2(M) M(0) M(1)
/* plain: the new U of channel j, then its store and its term of the sum */
#define TC_U_NEW(j) const tc_real un##j = TC_FLUSH(TC_DECAYED(dk, Ui[j]) + dl * g##j);
#define TC_U_PUT(j)                                                                           \
    Ui[j] = un##j;                                                                            \
    a##j += w0 * un##j;
/* moment: the old U and V + U of channel j and dl g, then the new U and V, stores and sum */
#define TC_UV_OLD(j)                                                                          \
    const tc_real uo##j = Ui[j];                                                              \
    const tc_real vo##j = Vi[j] + uo##j;                                                      \
    const tc_real t##j = dl * g##j;
#define TC_UV_NEW(j)                                                                          \
    const tc_real un##j = TC_FLUSH(TC_DECAYED(dk, uo##j) + t##j);                             \
    const tc_real vn##j = TC_FLUSH(TC_DECAYED(dk, vo##j) + (t##j + t##j));
#define TC_UV_PUT(j)                                                                          \
    Vi[j] = vn##j;                                                                            \
    Ui[j] = un##j;                                                                            \
    a##j += w0 * un##j;
/* the first-moment terms of the sum, after every U term */
#define TC_V_SUM(j) a##j += w1 * Vi[j];
/* the loop over the exponentials of one block: `body` sees dk, dl, w0, Ui (and Vi: moment) */
#define TC_SWEEP_U(body)                                                                      \
    for (i = 0; i < op->n_exp; ++i) {                                                         \
        const tc_real dk = op->TC_DECAY_TABLE[i], dl = op->decay_lag[i], w0 = op->w0[i];      \
        tc_real *restrict Ui = U + (long)i * cs;                                              \
        body                                                                                  \
    }
#define TC_SWEEP_UV(body)                                                                     \
    for (i = 0; i < op->n_exp; ++i) {                                                         \
        const tc_real dk = op->TC_DECAY_TABLE[i], dl = op->decay_lag[i], w0 = op->w0[i];      \
        tc_real *restrict Ui = U + (long)i * cs;                                              \
        tc_real *restrict Vi = V + (long)i * cs;                                              \
        body                                                                                  \
    }
#define TC_VSWEEP(body)                                                                       \
    for (i = 0; i < op->n_exp; ++i) {                                                         \
        const tc_real w1 = op->w1[i];                                                         \
        const tc_real *restrict Vi = V + (long)i * cs;                                        \
        body                                                                                  \
    }

/* Channels c .. c+3 of U (and V: moment) with g = gold, accumulated onto acc (4 each). */
static void sums4(const tc_stream *op, long cs, tc_real *restrict U, tc_real *restrict V,
                  const tc_real *restrict gold, tc_real *restrict acc)
{
    const tc_real g0 = gold[0], g1 = gold[1], g2 = gold[2], g3 = gold[3];
    tc_real a0 = acc[0], a1 = acc[1], a2 = acc[2], a3 = acc[3];
    int i;
    if (op->moment) {
        TC_SWEEP_UV(TC_EACH4(TC_UV_OLD) TC_EACH4(TC_UV_NEW) TC_EACH4(TC_UV_PUT))
        TC_VSWEEP(TC_EACH4(TC_V_SUM))
    } else {
        TC_SWEEP_U(TC_EACH4(TC_U_NEW) TC_EACH4(TC_U_PUT))
    }
    acc[0] = a0;
    acc[1] = a1;
    acc[2] = a2;
    acc[3] = a3;
}

/* The same for a block of 2 channels. */
static void sums2(const tc_stream *op, long cs, tc_real *restrict U, tc_real *restrict V,
                  const tc_real *restrict gold, tc_real *restrict acc)
{
    const tc_real g0 = gold[0], g1 = gold[1];
    tc_real a0 = acc[0], a1 = acc[1];
    int i;
    if (op->moment) {
        TC_SWEEP_UV(TC_EACH2(TC_UV_OLD) TC_EACH2(TC_UV_NEW) TC_EACH2(TC_UV_PUT))
        TC_VSWEEP(TC_EACH2(TC_V_SUM))
    } else {
        TC_SWEEP_U(TC_EACH2(TC_U_NEW) TC_EACH2(TC_U_PUT))
    }
    acc[0] = a0;
    acc[1] = a1;
}

static long n_buf(const tc_stream *op)
{
    return op->history == TC_HIST_EXACT ? op->n_max : (long)op->lag;
}

/* Row stride of the exponential sums: the channels rounded up to an even number, so the fast
 * history runs over channel pairs the compiler can pack into one SIMD register (-O2 too). */
static long exp_stride(const tc_stream *op)
{
    return ((long)op->n_channels + 1) / 2 * 2;
}

long tc_stream_mem_size(const tc_stream *op)
{
    const long c = op->n_channels;
    return c * (2 + n_buf(op)) + exp_stride(op) * (long)op->n_exp * (1 + op->moment);
}

/* Start weight e_k of f_0 (see tc_stream.h). */
static tc_real start_weight(const tc_stream *op, long k)
{
    const tc_real kk = (tc_real)k;
    if (op->start == TC_START_RL) {
        return k == 0 ? TC_R(1.0) : (TC_R(1.0) - op->order) * TC_POW(kk, -op->order);
    }
    if (op->start == TC_START_PT) {
        const tc_real p = op->order;
        tc_real x, s;
        int j;
        if (k == 0) {
            return TC_R(0.0);
        }
        if (k < TC_PT_SERIES_FROM) {
            return TC_POW(kk - TC_R(1.0), p) - (kk - p) * TC_POW(kk, p - TC_R(1.0));
        }
        /* k^p sum_{j >= 2} C(p, j) (-1/k)^j by Horner's rule (no cancellation) */
        x = -TC_R(1.0) / kk;
        s = TC_R(0.0);
        for (j = TC_PT_SERIES_TERMS - 1; j > 1; --j) {
            s = s * x + op->binom[j];
        }
        return TC_POW(kk, p) * (s * x * x);
    }
    return TC_R(0.0);
}

/* Exact history: out = sum_{m<k} omega_m g_{k-m}, every g kept in buf (row k: this sample). */
static void exact_sum(const tc_stream *op, long k, tc_real *buf, const tc_real *g, tc_real *out)
{
    const int cn = op->n_channels;
    int c;
    long m;
    for (c = 0; c < cn; ++c) {
        buf[k * cn + c] = g[c];
        out[c] = TC_R(0.0);
    }
    for (m = 0; m < k; ++m) { /* m = k (g_0 = 0) contributes nothing */
        const tc_real w = op->omega[m];
        const tc_real *row = buf + (k - m) * cn;
        for (c = 0; c < cn; ++c) {
            out[c] += w * row[c];
        }
    }
}

/* Every sum of U (and V) below 1e-200 set to zero (in double; float32 flushes at every
 * sample).  The pad channel of an odd count is zero and stays zero. */
static void flush_sums(const tc_stream *op, long cs, tc_real *U, tc_real *V)
{
#ifndef TC_FLOAT
    const long n = (long)op->n_exp * cs * (V ? 2 : 1); /* V follows U in the state */
    long j;
    for (j = 0; j < n; ++j) {
        if (fabs(U[j]) < 1e-200) {
            U[j] = 0.0;
        }
    }
#else
    (void)op;
    (void)cs;
    (void)U;
    (void)V;
#endif
}

/* Fast history: the last L terms exactly (a ring of L rows in buf), the older ones in the
 * exponential sums U, V.  g_{k-L} (the ring slot about to be overwritten, kept in gold) moves
 * into the sums and their weighted sum is accumulated in the same sweep over the state.  Every
 * sum runs in the order of stream_step_nb (recent terms, the U terms, the V terms). */
static void fast_sum(const tc_stream *op, long k, tc_real *buf, tc_real *U, const tc_real *g,
                     tc_real *out)
{
    const int cn = op->n_channels;
    const int lag = op->lag;
    const long cs = exp_stride(op);
    const long mloc = k < lag - 1 ? k : lag - 1;
    tc_real *V = op->moment ? U + (long)op->n_exp * cs : (tc_real *)0;
    tc_real *gl = buf + (k % lag) * cn;
    tc_real gold[TC_STREAM_MAX_CHANNELS], acc[TC_STREAM_MAX_CHANNELS];
    int c;
    long m;
    gold[cs - 1] = TC_R(0.0); /* the pad channel of an odd count stays zero */
    acc[cs - 1] = TC_R(0.0);
    for (c = 0; c < cn; ++c) {
        gold[c] = gl[c];
        gl[c] = TC_FLUSH_IN(g[c]);
        acc[c] = TC_R(0.0);
    }
    for (m = 0; m <= mloc; ++m) {
        const tc_real w = op->omega[m];
        const tc_real *row = buf + ((k - m) % lag) * cn;
        for (c = 0; c < cn; ++c) {
            acc[c] += w * row[c];
        }
    }
    for (c = 0; c + 4 <= cs; c += 4) {
        sums4(op, cs, U + c, V ? V + c : V, gold + c, acc + c);
    }
    if (c < cs) {
        sums2(op, cs, U + c, V ? V + c : V, gold + c, acc + c);
    }
    for (c = 0; c < cn; ++c) {
        out[c] = acc[c];
    }
    if (k % TC_FLUSH_EVERY == TC_FLUSH_EVERY - 1) {
        flush_sums(op, cs, U, V);
    }
}

int tc_stream_step(const tc_stream *op, long k, tc_real *mem, const tc_real *f, tc_real *out)
{
    const int cn = op->n_channels;
    const int diff = op->kind != TC_KIND_INTEGRAL;
    tc_real *f0 = mem;
    tc_real *fprev = mem + cn;
    tc_real *buf = mem + 2 * cn;
    tc_real g[TC_STREAM_MAX_CHANNELS];
    tc_real e, s;
    int c;
    if (k < 0 || k >= op->n_max || cn > TC_STREAM_MAX_CHANNELS) {
        return 1;
    }
    if (k == 0) {
        for (c = 0; c < cn; ++c) {
            f0[c] = f[c];
        }
    }
    if (op->kind == TC_KIND_IDENTITY) {
        for (c = 0; c < cn; ++c) {
            out[c] = f[c];
            fprev[c] = f[c];
        }
        return 0;
    }
    /* first: the start weight's chain of dependent operations (the Horner sum of the
     * product-trapezoidal rule) overlaps the sweep over the sums in an out-of-order CPU */
    e = start_weight(op, k);
    for (c = 0; c < cn; ++c) { /* the convolution input g_k (g_0 = 0) */
        if (k == 0) {
            g[c] = TC_R(0.0);
        } else {
            g[c] = diff ? f[c] - fprev[c] : f[c];
        }
    }
    if (op->history == TC_HIST_EXACT) {
        exact_sum(op, k, buf, g, out);
    } else {
        fast_sum(op, k, buf, buf + n_buf(op) * cn, g, out);
    }
    s = op->scale;
    for (c = 0; c < cn; ++c) {
        out[c] = s * (out[c] + e * f0[c]);
        fprev[c] = f[c];
    }
    return 0;
}
