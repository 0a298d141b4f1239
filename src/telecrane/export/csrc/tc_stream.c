/* tc_stream.c - the streaming fractional operators of tc_stream.h (twin of stream_step_nb). */
#include "tc_stream.h"

/* U decayed by exp(-sigma): d U in double (the order of stream_step_nb, bit for bit); in float
 * U + (d - 1) U, since d = 1 - 2e-5 (the slowest exponentials) keeps only 0.3 % of sigma in
 * float32 and the long memory would drift by as much. */
#ifdef TC_FLOAT
#define TC_DECAY_TABLE decay_m1
#define TC_DECAYED(dk, u) ((u) + (dk) * (u))
/* Samples and sums below 1e-30 are set to zero: float32 values decaying through the subnormal
 * range cost ~100 cycles per operation on CPUs without flush-to-zero (x86 by default); their
 * contribution is far below float32 resolution of any output. */
#define TC_FLUSH(v) (TC_FABS(v) < TC_R(1e-30) ? TC_R(0.0) : (v))
#else
#define TC_DECAY_TABLE decay
#define TC_DECAYED(dk, u) ((dk) * (u))
#define TC_FLUSH(v) (v)
#endif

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

int tc_stream_step(const tc_stream *op, long k, tc_real *mem, const tc_real *f, tc_real *out)
{
    const int cn = op->n_channels;
    const int diff = op->kind != TC_KIND_INTEGRAL;
    tc_real *f0 = mem;
    tc_real *fprev = mem + cn;
    tc_real *buf = mem + 2 * cn;
    const long cs = exp_stride(op);
    tc_real *U = buf + n_buf(op) * cn;
    tc_real *V = U + (long)op->n_exp * cs;
    tc_real e, s;
    int c, i;
    long m;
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
    if (op->history == TC_HIST_EXACT) {
        for (c = 0; c < cn; ++c) {
            if (k == 0) {
                buf[c] = TC_R(0.0);
            } else {
                buf[k * cn + c] = diff ? f[c] - fprev[c] : f[c];
            }
            out[c] = TC_R(0.0);
        }
        for (m = 0; m < k; ++m) { /* m = k (g_0 = 0) contributes nothing */
            const tc_real w = op->omega[m];
            const tc_real *row = buf + (k - m) * cn;
            for (c = 0; c < cn; ++c) {
                out[c] += w * row[c];
            }
        }
    } else {
        const int lag = op->lag;
        const long r = k % lag;
        const long mloc = k < lag - 1 ? k : lag - 1;
        tc_real *gl = buf + r * cn;
        /* The recent terms first, then the history: g_{k-L} (the ring slot about to be
         * overwritten, kept in gold) moves into the exponential sums and their weighted sum is
         * accumulated in the same sweep over the state. Every sum runs in the order of
         * stream_step_nb (recent terms, the U terms, the V terms), so the two agree to the last
         * bit; the accumulators are local arrays the compiler keeps apart from the state. */
        tc_real gold[TC_STREAM_MAX_CHANNELS], acc[TC_STREAM_MAX_CHANNELS];
        gold[cs - 1] = TC_R(0.0); /* the pad channel of an odd count stays zero */
        acc[cs - 1] = TC_R(0.0);
        for (c = 0; c < cn; ++c) {
            tc_real g;
            gold[c] = gl[c];
            if (k == 0) {
                g = TC_R(0.0);
            } else if (diff) {
                g = f[c] - fprev[c];
            } else {
                g = f[c];
            }
            gl[c] = TC_FLUSH(g);
            acc[c] = TC_R(0.0);
        }
        for (m = 0; m <= mloc; ++m) {
            const tc_real w = op->omega[m];
            const tc_real *row = buf + ((k - m) % lag) * cn;
            for (c = 0; c < cn; ++c) {
                acc[c] += w * row[c];
            }
        }
        if (op->moment) {
            const tc_real lagr = (tc_real)lag;
            for (i = 0; i < op->n_exp; ++i) {
                const tc_real dk = op->TC_DECAY_TABLE[i];
                const tc_real dl = op->decay_lag[i];
                const tc_real ldl = lagr * dl;
                const tc_real w0 = op->w0[i];
                tc_real *Ui = U + (long)i * cs;
                tc_real *Vi = V + (long)i * cs;
                for (c = 0; c < cs; c += 2) {
                    const tc_real ua = Ui[c], ub = Ui[c + 1];
                    const tc_real va = Vi[c] + ua, vb = Vi[c + 1] + ub;
                    const tc_real una = TC_FLUSH(TC_DECAYED(dk, ua) + dl * gold[c]);
                    const tc_real unb = TC_FLUSH(TC_DECAYED(dk, ub) + dl * gold[c + 1]);
                    Vi[c] = TC_FLUSH(TC_DECAYED(dk, va) + ldl * gold[c]);
                    Vi[c + 1] = TC_FLUSH(TC_DECAYED(dk, vb) + ldl * gold[c + 1]);
                    Ui[c] = una;
                    Ui[c + 1] = unb;
                    acc[c] += w0 * una;
                    acc[c + 1] += w0 * unb;
                }
            }
            for (i = 0; i < op->n_exp; ++i) {
                const tc_real w1 = op->w1[i];
                const tc_real *Vi = V + (long)i * cs;
                for (c = 0; c < cs; c += 2) {
                    acc[c] += w1 * Vi[c];
                    acc[c + 1] += w1 * Vi[c + 1];
                }
            }
        } else {
            for (i = 0; i < op->n_exp; ++i) {
                const tc_real dk = op->TC_DECAY_TABLE[i];
                const tc_real dl = op->decay_lag[i];
                const tc_real w0 = op->w0[i];
                tc_real *Ui = U + (long)i * cs;
                for (c = 0; c < cs; c += 2) {
                    const tc_real una = TC_FLUSH(TC_DECAYED(dk, Ui[c]) + dl * gold[c]);
                    const tc_real unb = TC_FLUSH(TC_DECAYED(dk, Ui[c + 1]) + dl * gold[c + 1]);
                    Ui[c] = una;
                    Ui[c + 1] = unb;
                    acc[c] += w0 * una;
                    acc[c + 1] += w0 * unb;
                }
            }
        }
        for (c = 0; c < cn; ++c) {
            out[c] = acc[c];
        }
    }
    e = start_weight(op, k);
    s = op->scale;
    for (c = 0; c < cn; ++c) {
        out[c] = s * (out[c] + e * f0[c]);
        fprev[c] = f[c];
    }
    return 0;
}
