/* One GRU layer (PyTorch's equations and gate order r, z, n), forward and backward,
 * fused per sequence: each sequence's hidden state, its 3H gate pre-activations and
 * W_hh (3H x H floats, 12 KB at H = 32) stay in L1 for all T steps, instead of the
 * ~10 separate tensor ops per step (each a full pass over N x 3H floats) that nn.GRU
 * and its autograd graph run. Built by gru_kernel.py with the system C compiler.
 *
 *   r = sigma(gi_r + W_hr h + b_hr)     z = sigma(gi_z + W_hz h + b_hz)
 *   n = tanh(gi_n + r * (W_hn h + b_hn))    h' = (1 - z) * n + z * h
 *
 * The input projection x W_ih^T + b_ih runs per step inside the kernel, and so can a
 * one-channel "valid" Conv1d + ReLU in front of it (SnapNet's per-joint CNN): its
 * outputs are recomputed from the raw samples in backward instead of being stored.
 * Backward accumulates every weight gradient itself, one sequence at a time, from
 * that sequence's gate gradients while they are still in L1 (register-tiled outer
 * products over its T steps), so no [N, T, 3H] gradient array goes through memory.
 * Every array is float32, row-major; H is a multiple of BLK. Sequences are
 * independent and run in order, so results do not depend on scheduling.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gru_kernel.h"

/* Floats per vector register and the accumulators the register tiles below may hold:
 * 16 and 24 of the 32 registers with AVX-512; 8 and 12 of the 16 with AVX2 (AMD Zen 3
 * here: the AVX-512 tiling, 48 ymm accumulators, spilled on every FMA and ran 4x slower
 * than nn.GRU). The accumulators live in registers. */
#if defined(__AVX512F__)
#define BLK 16
#define NREG 24
#else
#define BLK 8
#define NREG 12
#endif

/* exp(x) for float32, Cephes' expf (range reduction by ln 2, degree-6 polynomial,
 * relative error ~1e-7, i.e. float rounding). Inline so the gate loops vectorise;
 * glibc's vector expf is a call per 8 floats and was most of the step's time. */
static inline float exp_(float x) {
    x = fminf(fmaxf(x, -87.0f), 88.0f);
    const float n = floorf(x * 1.44269504088896341f + 0.5f);
    float r = x - n * 0.693359375f;
    r = r + n * 2.12194440e-4f;
    const float r2 = r * r;
    float p = 1.9875691500e-4f;
    p = p * r + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    p = p * r2 + r + 1.0f;
    union { int i; float f; } s;
    s.i = ((int)n + 127) << 23;
    return p * s.f;
}
static inline float sigm(float x) { return 1.0f / (1.0f + exp_(-x)); }
static inline float tanh_(float x) { return 2.0f / (1.0f + exp_(-2.0f * x)) - 1.0f; }

/* GCC/Clang vector extension: BLK floats (one register), unaligned loads. */
typedef float vf __attribute__((vector_size(4 * BLK), aligned(4)));
#define LD(p) (*(const vf *)(p))
#define MAXB 12 /* the widest register-tiled output, in blocks (G = 3H = 12 BLK) */

/* out[0:G] = b + sum_k wT[k, :] v[k] for one column tile (G <= MAXB blocks) of a
 * matrix whose rows are ld floats apart. The G/BLK accumulators stay in registers
 * across k when K and G are constants (the callers below are instantiated for the
 * common H). */
static inline __attribute__((always_inline)) void matvec_tile(
    int K, int G, int ld, const float *restrict wT, const float *restrict b,
    const float *restrict v, float *restrict out) {
    /* U partial sums over k: at least 8 independent FMA chains (2 FMA units x ~4
     * cycles latency), or a narrow output (backward: 2 blocks over K = 96) would wait
     * on its own accumulators */
    enum { U = 4 };
    vf acc[U][MAXB];
    const int nb = G / BLK;
    const int u = nb >= 8 ? 1 : (nb >= 4 ? 2 : U);
    for (int p = 0; p < u; p++)
        for (int q = 0; q < nb; q++) acc[p][q] = p ? (vf){0} : LD(b + q * BLK);
    int k = 0;
    for (; k + u <= K; k += u)
        for (int p = 0; p < u; p++) {
            const float vk = v[k + p];
            const float *w = wT + (size_t)(k + p) * ld;
            for (int q = 0; q < nb; q++) acc[p][q] += LD(w + q * BLK) * vk;
        }
    for (; k < K; k++)
        for (int q = 0; q < nb; q++) acc[0][q] += LD(wT + (size_t)k * ld + q * BLK) * v[k];
    for (int q = 0; q < nb; q++) {
        vf a = acc[0][q];
        for (int p = 1; p < u; p++) a += acc[p][q];
        *(vf *)(out + q * BLK) = a;
    }
}

/* out[0:G] = b + sum_k wT[k, :] v[k], where wT [K, G] (row k holds column k of W): in
 * column tiles of MAXB blocks (one tile up to G = 12 BLK; wider layers, e.g. H = 64
 * with AVX2's 8-float blocks, in several: each tile keeps its own accumulators). */
static inline __attribute__((always_inline)) void matvec_T(
    int K, int G, const float *restrict wT, const float *restrict b,
    const float *restrict v, float *restrict out) {
    for (int j0 = 0; j0 < G; j0 += MAXB * BLK) {
        const int gt = G - j0 < MAXB * BLK ? G - j0 : MAXB * BLK;
        matvec_tile(K, gt, G, wT + j0, b + j0, v, out + j0);
    }
}

/* The same for S sequences at once: out[s*os + 0:G] = b[s*bs + 0:G] + sum_k wT[k, :]
 * v[s*vs + k]. Each weight row is loaded once for all S (S x G/BLK accumulators, up to
 * NREG accumulators): the step becomes FMA-bound instead of load-bound,
 * and S independent recurrences hide each other's latency. */
static inline __attribute__((always_inline)) void matvec_S(
    int S, int K, int G, const float *restrict wT, const float *restrict b, long bs,
    const float *restrict v, long vs, float *restrict out, long os) {
    const int nb = G / BLK;
    enum { U = 4, SM = 4 };
    if (nb > MAXB || S > SM || S * nb > NREG) {
        for (int s = 0; s < S; s++) matvec_T(K, G, wT, b + s * bs, v + s * vs, out + s * os);
        return;
    }
    vf acc[U][SM][MAXB];
    int u = NREG / (S * nb);
    u = u > U ? U : u;
    for (int p = 0; p < u; p++)
        for (int s = 0; s < S; s++)
            for (int q = 0; q < nb; q++) acc[p][s][q] = p ? (vf){0} : LD(b + s * bs + q * BLK);
    int k = 0;
    for (; k + u <= K; k += u)
        for (int p = 0; p < u; p++) {
            const float *w = wT + (size_t)(k + p) * G;
            for (int s = 0; s < S; s++) {
                const float vk = v[s * vs + k + p];
                for (int q = 0; q < nb; q++) acc[p][s][q] += LD(w + q * BLK) * vk;
            }
        }
    for (; k < K; k++)
        for (int s = 0; s < S; s++)
            for (int q = 0; q < nb; q++)
                acc[0][s][q] += LD(wT + (size_t)k * G + q * BLK) * v[s * vs + k];
    for (int s = 0; s < S; s++)
        for (int q = 0; q < nb; q++) {
            vf t = acc[0][s][q];
            for (int p = 1; p < u; p++) t += acc[p][s][q];
            *(vf *)(out + s * os + q * BLK) = t;
        }
}

/* out[p, 0:G] += sum_t A[t, p] B[t, 0:G] for p < P, one column tile (G <= MAXB
 * blocks) of B and out, whose rows are ld floats apart; A [T, P] row-major. A tile of
 * PT rows of out (PT x G/BLK accumulators, at most NREG) stays in registers over all
 * T steps, each B row loaded once per tile. */
static inline __attribute__((always_inline)) void outer_tile(
    int T, int P, int G, int ld, const float *restrict A, const float *restrict B,
    float *restrict out) {
    const int nb = G / BLK;
    enum { PT = 4 };
    const int pt = NREG / nb > PT ? PT : (NREG / nb < 1 ? 1 : NREG / nb);
    int p = 0;
    for (; p + pt <= P; p += pt) {
        vf acc[PT][MAXB];
        for (int i = 0; i < pt; i++)
            for (int q = 0; q < nb; q++) acc[i][q] = LD(out + (size_t)(p + i) * ld + q * BLK);
        for (int t = 0; t < T; t++) {
            const float *b = B + (size_t)t * ld;
            const float *a = A + (size_t)t * P + p;
            for (int i = 0; i < pt; i++) {
                const float ai = a[i];
                for (int q = 0; q < nb; q++) acc[i][q] += LD(b + q * BLK) * ai;
            }
        }
        for (int i = 0; i < pt; i++)
            for (int q = 0; q < nb; q++) *(vf *)(out + (size_t)(p + i) * ld + q * BLK) = acc[i][q];
    }
    for (; p < P; p++)
        for (int t = 0; t < T; t++)
            for (int j = 0; j < G; j++) out[(size_t)p * ld + j] += A[(size_t)t * P + p] * B[(size_t)t * ld + j];
}

/* out[p, :] += sum_t A[t, p] B[t, :] for p < P: A [T, P] and B [T, G] row-major. The
 * weight gradients of one sequence (P = F or H inputs, G = 3H gates), in column tiles
 * of MAXB blocks (one up to G = 12 BLK). */
static inline __attribute__((always_inline)) void outer_acc(
    int T, int P, int G, const float *restrict A, const float *restrict B,
    float *restrict out) {
    /* in blocks of TB rows of A and B: TB x 3H floats (6 KB at H = 32, TB = 16) stay in
     * L1 while every row tile of out reads them; the whole of B (a group's 4 x 48 rows of
     * gate gradients, 72 KB) read from L2 once per row of out was the bound on Zen 3's
     * 32 KB L1. The same additions in the same order either way. */
    enum { TB = 16 };
    for (int t0 = 0; t0 < T; t0 += TB) {
        const int tn = T - t0 < TB ? T - t0 : TB;
        for (int j0 = 0; j0 < G; j0 += MAXB * BLK) {
            const int gt = G - j0 < MAXB * BLK ? G - j0 : MAXB * BLK;
            outer_tile(tn, P, gt, G, A + (size_t)t0 * P, B + (size_t)t0 * G + j0, out + j0);
        }
    }
}

/* The GRU's input at step t of sequence s into xt[0:F]. Without a conv (cwT NULL): x's
 * element (s, t, f) at x[s*sxn + t*sxt + f*sxf], so conv outputs [N, F, T] are read as
 * they are. With one (cwT [K, F] = the Conv1d weight transposed, cb [F]): x holds raw
 * one-channel samples, sample u of sequence s at x[s*sxn + u*sxt], and xt is
 * ReLU(cb + sum_k cwT[k, :] x[t + k]), PyTorch's cross-correlation. */
static inline __attribute__((always_inline)) void step_input(
    int F, int K, const float *restrict x, long sxn, long sxt, long sxf,
    const float *restrict cwT, const float *restrict cb, int s, int t, float *restrict xt) {
    const float *xs = x + s * sxn + t * sxt;
    if (!cwT) {
        for (int f = 0; f < F; f++) xt[f] = xs[f * sxf];
        return;
    }
    for (int f = 0; f < F; f++) xt[f] = cb[f];
    for (int k = 0; k < K; k++) {
        const float v = xs[k * sxt];
#pragma omp simd
        for (int f = 0; f < F; f++) xt[f] += cwT[k * F + f] * v;
    }
#pragma omp simd
    for (int f = 0; f < F; f++) xt[f] = fmaxf(xt[f], 0.0f);
}

/* Sequences per group: as many as the accumulators of the widest mat-vec allow. */
#define GROUP(H) ((H) <= 32 ? 4 : 2)

/* Hidden unit i's gates r, z, n and new state hn (declared here) from its input
 * pre-activations gs[i], gs[H + i], gs[2H + i] (x W_ih^T + b_ih) and recurrent ones
 * ghs[...] (W_hh h + b_hh), h its state. A macro, not an inline function: with
 * pointers to r, z, n, the `omp simd` loop of a runtime width (H = 48) stored wrong
 * values for them here (gcc 12.2; not analysed further). */
#define GRU_CELL(gs, ghs, H, i, h, r, z, n, hn)                    \
    const float r = sigm((gs)[i] + (ghs)[i]);                       \
    const float z = sigm((gs)[(H) + (i)] + (ghs)[(H) + (i)]);       \
    const float n = tanh_((gs)[2 * (H) + (i)] + r * (ghs)[2 * (H) + (i)]); \
    const float hn = (1.0f - z) * n + z * (h)

/* wihT [F, 3H] = W_ih^T and whT [H, 3H] = W_hh^T; T is the number of GRU steps.
 * hs [N, T, H] receives every hidden state, or (hs NULL) hlast [N, H] the final one.
 * When rz is not NULL the step's r, z [N, T, 2H], n [N, T, H] and W_hn h + b_hn
 * [N, T, H] are kept for backward (training); scoring passes NULL. Sequences s0 ..
 * s0+S-1 advance together, step by step; h [S, H], xt [S, F], g and gh [S, 3H] are
 * scratch. */
static inline __attribute__((always_inline)) void forward_group(
    int S, int s0, int T, int H, int F, int K, const float *restrict x, long sxn, long sxt,
    long sxf, const float *restrict cwT, const float *restrict cb,
    const float *restrict wihT, const float *restrict bih, const float *restrict whT,
    const float *restrict bhh, float *restrict hs, float *restrict hlast, float *restrict rz,
    float *restrict nn, float *restrict ghn, float *restrict h, float *restrict xt,
    float *restrict g, float *restrict gh) {
    const int G = 3 * H;
    memset(h, 0, sizeof(float) * (size_t)S * H);
    for (int t = 0; t < T; t++) {
        for (int s = 0; s < S; s++)
            step_input(F, K, x, sxn, sxt, sxf, cwT, cb, s0 + s, t, xt + s * F);
        matvec_S(S, F, G, wihT, bih, 0, xt, F, g, G);
        matvec_S(S, H, G, whT, bhh, 0, h, H, gh, G);
        for (int s = 0; s < S; s++) {
            const float *gs = g + s * G, *ghs = gh + s * G;
            float *hh = h + s * H;
            const size_t o = ((size_t)(s0 + s) * T + t) * H;
#pragma omp simd
            for (int i = 0; i < H; i++) {
                GRU_CELL(gs, ghs, H, i, hh[i], r, z, n, hn);
                if (rz) {
                    rz[2 * o + i] = r;
                    rz[2 * o + H + i] = z;
                    nn[o + i] = n;
                    ghn[o + i] = ghs[2 * H + i];
                }
                if (hs) hs[o + i] = hn;
                hh[i] = hn;  /* element i of h is read only here: in place is safe */
            }
        }
    }
    if (hlast) memcpy(hlast + (size_t)s0 * H, h, sizeof(float) * (size_t)S * H);
}

/* The sequences left over after the last full group: one copy with runtime sizes, not
 * one per specialised width (which would double the compile time for a few rows). */
static __attribute__((noinline)) void forward_rest(
    int s0, int N, int T, int H, int F, int K, const float *x, long sxn, long sxt, long sxf,
    const float *cwT, const float *cb, const float *wihT, const float *bih,
    const float *whT, const float *bhh, float *hs, float *hlast, float *rz, float *nn,
    float *ghn, float *h, float *xt, float *g, float *gh) {
    for (; s0 < N; s0++)
        forward_group(1, s0, T, H, F, K, x, sxn, sxt, sxf, cwT, cb, wihT, bih, whT, bhh, hs,
                      hlast, rz, nn, ghn, h, xt, g, gh);
}

static inline __attribute__((always_inline)) int forward_impl(
    int N, int T, int H, int F, int K, const float *restrict x, long sxn, long sxt, long sxf,
    const float *restrict cwT, const float *restrict cb,
    const float *restrict wihT, const float *restrict bih, const float *restrict whT,
    const float *restrict bhh, float *restrict hs, float *restrict hlast, float *restrict rz,
    float *restrict nn, float *restrict ghn) {
    const int G = 3 * H, SG = GROUP(H);
    if (H % BLK) return 2;
    float *h = malloc(sizeof(float) * (size_t)SG * H);
    float *xt = malloc(sizeof(float) * (size_t)SG * F);
    float *g = malloc(sizeof(float) * (size_t)SG * G);
    float *gh = malloc(sizeof(float) * (size_t)SG * G);
    int rc = 0;
    if (!h || !xt || !g || !gh) { rc = 1; goto done; }
    int s0 = 0;
    for (; s0 + SG <= N; s0 += SG)
        forward_group(SG, s0, T, H, F, K, x, sxn, sxt, sxf, cwT, cb, wihT, bih, whT, bhh, hs,
                      hlast, rz, nn, ghn, h, xt, g, gh);
    forward_rest(s0, N, T, H, F, K, x, sxn, sxt, sxf, cwT, cb, wihT, bih, whT, bhh, hs, hlast,
                 rz, nn, ghn, h, xt, g, gh);
done:
    free(h); free(xt); free(g); free(gh);
    return rc;
}

/* Scoring from precomputed input pre-activations: gi + s*sgn + t*sgt holds x_t W_ih^T +
 * b_ih [3H] of sequence s at step t. Stride-1 windows of one recording share them (a
 * window starting one sample later reads the same rows one step earlier), so a stream
 * computes each sample's conv and input projection once instead of once per window
 * containing it. Sequences s0 .. s0+S-1 advance together; their final states go to
 * hlast [N, H]; h [S, H] and gh [S, 3H] are scratch. */
static inline __attribute__((always_inline)) void forward_gi_group(
    int S, int s0, int T, int H, const float *restrict gi, long sgn, long sgt,
    const float *restrict whT, const float *restrict bhh, float *restrict hlast,
    float *restrict h, float *restrict gh) {
    const int G = 3 * H;
    memset(h, 0, sizeof(float) * (size_t)S * H);
    for (int t = 0; t < T; t++) {
        matvec_S(S, H, G, whT, bhh, 0, h, H, gh, G);
        for (int s = 0; s < S; s++) {
            const float *gs = gi + (s0 + s) * sgn + t * sgt, *ghs = gh + s * G;
            float *hh = h + s * H;
#pragma omp simd
            for (int i = 0; i < H; i++) {
                GRU_CELL(gs, ghs, H, i, hh[i], r, z, n, hn);
                hh[i] = hn;
            }
        }
    }
    memcpy(hlast + (size_t)s0 * H, h, sizeof(float) * (size_t)S * H);
}

static __attribute__((noinline)) void forward_gi_rest(
    int s0, int N, int T, int H, const float *gi, long sgn, long sgt, const float *whT,
    const float *bhh, float *hlast, float *h, float *gh) {
    for (; s0 < N; s0++) forward_gi_group(1, s0, T, H, gi, sgn, sgt, whT, bhh, hlast, h, gh);
}

static inline __attribute__((always_inline)) int forward_gi_impl(
    int N, int T, int H, const float *restrict gi, long sgn, long sgt,
    const float *restrict whT, const float *restrict bhh, float *restrict hlast) {
    const int SG = GROUP(H);
    if (H % BLK) return 2;
    float *h = malloc(sizeof(float) * (size_t)SG * H);
    float *gh = malloc(sizeof(float) * (size_t)SG * 3 * H);
    int rc = 0;
    if (!h || !gh) { rc = 1; goto done; }
    int s0 = 0;
    for (; s0 + SG <= N; s0 += SG)
        forward_gi_group(SG, s0, T, H, gi, sgn, sgt, whT, bhh, hlast, h, gh);
    forward_gi_rest(s0, N, T, H, gi, sgn, sgt, whT, bhh, hlast, h, gh);
done:
    free(h); free(gh);
    return rc;
}

/* dL/d(GRU input) of one step from its gate gradients dg [3H]: dxt = W_ih^T dg. */
static inline __attribute__((always_inline)) void input_grad(
    int S, int G, int F, const float *restrict wih, const float *restrict zero,
    const float *restrict dg, long dgs, float *restrict dxt) {
    if (F % BLK == 0) {
        matvec_S(S, G, F, wih, zero, 0, dg, dgs, dxt, F);
        return;
    }
    for (int s = 0; s < S; s++)  /* widths off the register blocks (a raw 1-channel input) */
        for (int f = 0; f < F; f++) {
            float a = 0.0f;
            for (int j = 0; j < G; j++) a += wih[(size_t)j * F + f] * dg[s * dgs + j];
            dxt[s * F + f] = a;
        }
}

/* Backward of sequences s0 .. s0+S-1 together (see backward_impl); dh, dz [S, H],
 * dxt [S, F], xs [S, T, F], dgs and dqs [S, T, 3H] are scratch: this group's inputs,
 * dL/d(x W_ih^T + b_ih) and dL/d(W_hh h + b_hh) at every step. */
static inline __attribute__((always_inline)) void backward_group(
    int S, int s0, int T, int H, int F, int K, const float *restrict dhs,
    const float *restrict dhlast, const float *restrict whh, const float *restrict wih,
    const float *restrict hs, const float *restrict rz, const float *restrict nn,
    const float *restrict ghn, const float *restrict x, long sxn, long sxt, long sxf,
    const float *restrict cwT, const float *restrict cb, float *restrict dwihT,
    float *restrict dwhhT, float *restrict dbih, float *restrict dbhh,
    float *restrict dcwT, float *restrict dcb, float *restrict dx, long sdn, long sdt,
    long sdf, float *restrict dh, float *restrict dz, const float *restrict zero,
    float *restrict dxt, float *restrict xs, float *restrict dgs, float *restrict dqs) {
    const int G = 3 * H;
    const long sg = (long)T * G;  /* one sequence's rows in dgs, dqs */
    for (int s = 0; s < S; s++)
        for (int t = 0; t < T; t++)
            step_input(F, K, x, sxn, sxt, sxf, cwT, cb, s0 + s, t, xs + ((size_t)s * T + t) * F);
    if (dhlast) memcpy(dh, dhlast + (size_t)s0 * H, sizeof(float) * (size_t)S * H);
    else memset(dh, 0, sizeof(float) * (size_t)S * H);
    for (int t = T - 1; t >= 0; t--) {
        for (int s = 0; s < S; s++) {
            const size_t o = ((size_t)(s0 + s) * T + t) * H;
            const float *hp = t > 0 ? hs + o - H : zero;
            const float *r = rz + 2 * o, *z = rz + 2 * o + H, *n = nn + o, *gn = ghn + o;
            const float *dd = dhs ? dhs + o : zero;
            const float *dhh = dh + s * H;
            float *dzz = dz + s * H;
            float *dg = dgs + s * sg + (size_t)t * G;
            float *dq = dqs + s * sg + (size_t)t * G;
#pragma omp simd
            for (int i = 0; i < H; i++) {
                const float d = dhh[i] + dd[i];
                const float dan = d * (1.0f - z[i]) * (1.0f - n[i] * n[i]);
                const float dar = dan * gn[i] * r[i] * (1.0f - r[i]);
                const float daz = d * (hp[i] - n[i]) * z[i] * (1.0f - z[i]);
                dg[i] = dar;
                dg[H + i] = daz;
                dg[2 * H + i] = dan;
                dq[i] = dar;
                dq[H + i] = daz;
                dq[2 * H + i] = dan * r[i];
                dzz[i] = d * z[i];
            }
#pragma omp simd
            for (int j = 0; j < G; j++) {
                dbih[j] += dg[j];
                dbhh[j] += dq[j];
            }
        }
        /* dh_prev = d * z + W_hh^T dgh: W_hh's rows are already W^T's columns */
        matvec_S(S, G, H, whh, dz, H, dqs + (size_t)t * G, sg, dh, H);
        if (!dx && !cwT) continue;
        input_grad(S, G, F, wih, zero, dgs + (size_t)t * G, sg, dxt);
        for (int s = 0; s < S; s++) {
            float *dxs = dxt + s * F;
            if (dx) {
                float *out = dx + (s0 + s) * sdn + t * sdt;
                for (int f = 0; f < F; f++) out[f * sdf] = dxs[f];
                continue;
            }
            /* through the ReLU (zero where it clipped) into the conv */
            const float *c = xs + ((size_t)s * T + t) * F;
            const float *xr = x + (s0 + s) * sxn + t * sxt;
#pragma omp simd
            for (int f = 0; f < F; f++) {
                dxs[f] = c[f] > 0.0f ? dxs[f] : 0.0f;
                dcb[f] += dxs[f];
            }
            for (int k = 0; k < K; k++) {
                const float v = xr[k * sxt];
#pragma omp simd
                for (int f = 0; f < F; f++) dcwT[k * F + f] += dxs[f] * v;
            }
        }
    }
    /* dW_ih^T += inputs^T dgi and dW_hh^T += h_prev^T dgh over the group's steps
     * (h_prev at step 0 is zero: that step adds nothing to dW_hh) */
    outer_acc(S * T, F, G, xs, dgs, dwihT);
    for (int s = 0; s < S; s++)
        outer_acc(T - 1, H, G, hs + (size_t)(s0 + s) * T * H, dqs + s * sg + G, dwhhT);
}

/* Backward of the sequences after the last full group (see forward_rest). */
static __attribute__((noinline)) void backward_rest(
    int s0, int N, int T, int H, int F, int K, const float *dhs, const float *dhlast,
    const float *whh, const float *wih, const float *hs, const float *rz, const float *nn,
    const float *ghn, const float *x, long sxn, long sxt, long sxf, const float *cwT,
    const float *cb, float *dwihT, float *dwhhT, float *dbih, float *dbhh, float *dcwT,
    float *dcb, float *dx, long sdn, long sdt, long sdf, float *dh, float *dz,
    const float *zero, float *dxt, float *xs, float *dgs, float *dqs) {
    for (; s0 < N; s0++)
        backward_group(1, s0, T, H, F, K, dhs, dhlast, whh, wih, hs, rz, nn, ghn, x, sxn, sxt,
                       sxf, cwT, cb, dwihT, dwhhT, dbih, dbhh, dcwT, dcb, dx, sdn, sdt, sdf,
                       dh, dz, zero, dxt, xs, dgs, dqs);
}

/* dhs [N, T, H]: the loss gradient w.r.t. every hidden state, or (dhs NULL) dhlast
 * [N, H] w.r.t. the final one; x, its strides, cwT and cb as forward had them. ADDS
 * (the caller zeroes them) dwihT [F, 3H] = dW_ih^T, dwhhT [H, 3H] = dW_hh^T, the bias
 * gradients dbih, dbhh [3H] and, with a conv, dcwT [K, F] and dcb [F]. Without a conv
 * and when dx is not NULL writes dx = dgi W_ih at its strides sdn, sdt, sdf (a conv's
 * [N, F, T] output gets its gradient in its own layout; any F). whh [3H, H] and wih
 * [3H, F] are W_hh and W_ih themselves. */
static inline __attribute__((always_inline)) int backward_impl(
    int N, int T, int H, int F, int K, const float *restrict dhs,
    const float *restrict dhlast, const float *restrict whh, const float *restrict wih,
    const float *restrict hs, const float *restrict rz, const float *restrict nn,
    const float *restrict ghn, const float *restrict x, long sxn, long sxt, long sxf,
    const float *restrict cwT, const float *restrict cb, float *restrict dwihT,
    float *restrict dwhhT, float *restrict dbih, float *restrict dbhh,
    float *restrict dcwT, float *restrict dcb, float *restrict dx, long sdn, long sdt,
    long sdf) {
    const int G = 3 * H, SG = GROUP(H);
    if (H % BLK || (cwT && F % BLK)) return 2;
    if (cwT) dx = NULL;  /* the raw samples need no gradient */
    float *dh = malloc(sizeof(float) * (size_t)SG * H);
    float *dz = malloc(sizeof(float) * (size_t)SG * H);
    float *zero = calloc((size_t)(H > F ? H : F), sizeof(float));
    float *dxt = malloc(sizeof(float) * (size_t)SG * F);
    float *xs = malloc(sizeof(float) * (size_t)SG * T * F);
    float *dgs = malloc(sizeof(float) * (size_t)SG * T * G);
    float *dqs = malloc(sizeof(float) * (size_t)SG * T * G);
    int rc = 0;
    if (!dh || !dz || !zero || !dxt || !xs || !dgs || !dqs) { rc = 1; goto done; }
    int s0 = 0;
    for (; s0 + SG <= N; s0 += SG)
        backward_group(SG, s0, T, H, F, K, dhs, dhlast, whh, wih, hs, rz, nn, ghn, x, sxn, sxt,
                       sxf, cwT, cb, dwihT, dwhhT, dbih, dbhh, dcwT, dcb, dx, sdn, sdt, sdf,
                       dh, dz, zero, dxt, xs, dgs, dqs);
    backward_rest(s0, N, T, H, F, K, dhs, dhlast, whh, wih, hs, rz, nn, ghn, x, sxn, sxt, sxf,
                  cwT, cb, dwihT, dwhhT, dbih, dbhh, dcwT, dcb, dx, sdn, sdt, sdf, dh, dz, zero,
                  dxt, xs, dgs, dqs);
done:
    free(dh); free(dz); free(zero); free(dxt); free(xs); free(dgs); free(dqs);
    return rc;
}

/* The exported entry points: one copy of each body per width the zoo uses (H = 32:
 * SnapNet and its ablations, H = 64: R-RNN), so that the compiler sees H (and F where
 * F == H) as constants: full unrolling, accumulators in registers. Other widths run
 * the same code with runtime sizes. Each copy costs seconds of compile time. */
#define WIDTH(impl, W, ...) \
    return F == (W) ? impl(N, T, W, W, __VA_ARGS__) : impl(N, T, W, F, __VA_ARGS__)
#define DISPATCH(impl, ...)                                 \
    switch (H) {                                            \
    case 32: WIDTH(impl, 32, __VA_ARGS__);                  \
    case 64: WIDTH(impl, 64, __VA_ARGS__);                  \
    default: return impl(N, T, H, F, __VA_ARGS__);          \
    }

int gru_forward(int N, int T, int H, int F, int K, const float *x, long sxn, long sxt,
                long sxf, const float *cwT, const float *cb, const float *wihT,
                const float *bih, const float *whT, const float *bhh, float *hs,
                float *hlast, float *rz, float *nn, float *ghn) {
    DISPATCH(forward_impl, K, x, sxn, sxt, sxf, cwT, cb, wihT, bih, whT, bhh, hs, hlast, rz,
             nn, ghn)
}

int gru_backward(int N, int T, int H, int F, int K, const float *dhs, const float *dhlast,
                 const float *whh, const float *wih, const float *hs, const float *rz,
                 const float *nn, const float *ghn, const float *x, long sxn, long sxt,
                 long sxf, const float *cwT, const float *cb, float *dwihT, float *dwhhT,
                 float *dbih, float *dbhh, float *dcwT, float *dcb, float *dx, long sdn,
                 long sdt, long sdf) {
    DISPATCH(backward_impl, K, dhs, dhlast, whh, wih, hs, rz, nn, ghn, x, sxn, sxt, sxf, cwT,
             cb, dwihT, dwhhT, dbih, dbhh, dcwT, dcb, dx, sdn, sdt, sdf)
}

/* Final states from precomputed input pre-activations (forward_gi_impl); scoring only. */
int gru_forward_gi(int N, int T, int H, const float *gi, long sgn, long sgt, const float *whT,
                   const float *bhh, float *hlast) {
    switch (H) {
    case 32: return forward_gi_impl(N, T, 32, gi, sgn, sgt, whT, bhh, hlast);
    case 64: return forward_gi_impl(N, T, 64, gi, sgn, sgt, whT, bhh, hlast);
    default: return forward_gi_impl(N, T, H, gi, sgn, sgt, whT, bhh, hlast);
    }
}
