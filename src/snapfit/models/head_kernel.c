/* SnapNet's training step after the per-joint encoder, in one pass: attention over the
 * joints (or their mean), the head Linear(E, M) -> ReLU -> dropout -> Linear(M, 1), the
 * binary focal loss averaged over the batch, and the gradients of that mean with
 * respect to the joint embeddings and every weight of the pool and the head.
 *
 * Why: in PyTorch these are ~60 small tensor ops a batch (forward and autograd's
 * backward), ~1.2 ms on one thread at batch 64, 7 joints, E = 32: dispatch overhead,
 * not arithmetic (~4 MFLOP). Here they are one call. The equations are those of
 * models/snapnet.py (SnapNetModule.pool, .head) and models/focal.py, written out with
 * their derivatives; tests/models/test_snapnet_head.py compares the loss and every
 * gradient with autograd's.
 *
 * Layouts (row-major, float32): e [B, J, E]; wa [A, E], ba [A], u [A] (attention; NULL
 * for the mean); w1 [M, E], b1 [M], w2 [M]; keep [B, M] the dropout multiplier (0 or
 * 1/(1-p)), or NULL; y [B]. Outputs: loss [1]; de [B, J, E]; the weight gradients,
 * overwritten. Returns 0, or 1 when out of memory.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gru_kernel.h"

static inline float dot(const float *a, const float *b, int n) {
    float s = 0.0f;
#pragma omp simd reduction(+ : s)
    for (int i = 0; i < n; i++) s += a[i] * b[i];
    return s;
}

static inline void axpy(float *y, float a, const float *x, int n) {
#pragma omp simd
    for (int i = 0; i < n; i++) y[i] += a * x[i];
}

/* d(mean focal loss)/dz for one logit z, its loss added to *sum (double) */
static float focal_grad(float z, float y, float alpha, float gamma, double *sum) {
    float p = 1.0f / (1.0f + expf(-z));
    /* binary_cross_entropy_with_logits, the stable form PyTorch uses */
    float ce = fmaxf(z, 0.0f) - z * y + log1pf(expf(-fabsf(z)));
    float q = p * y + (1.0f - p) * (1.0f - y); /* p_t */
    float at = alpha * y + (1.0f - alpha) * (1.0f - y);
    float omq = 1.0f - q;
    float w = powf(omq, gamma);
    *sum += (double)(at * w * ce);
    float dq = p * (1.0f - p) * (2.0f * y - 1.0f);
    float t1 = omq > 0.0f ? gamma * powf(omq, gamma - 1.0f) * dq * ce : 0.0f;
    return at * (w * (p - y) - t1);
}

/* The windows b < B of a batch whose loss is the mean over NB windows: ADDS their
 * focal losses to *sum and their gradients (of sum / NB) to the weight gradients;
 * writes de. Called once per batch (head_loss) or once per chunk of it (snapnet_step),
 * in window order either way, so both accumulate the same floats in the same order. */
static int head_acc(int B, int NB, int J, int E, int A, int M, const float *e,
                    const float *wa, const float *ba, const float *u, const float *w1,
                    const float *b1, const float *w2, float b2, const float *keep,
                    const float *y, float alpha, float gamma, double *sum, float *de,
                    float *dwa, float *dba, float *du, float *dw1, float *db1, float *dw2,
                    float *db2) {
    int att = wa != NULL;
    size_t n = (size_t)J * A + J + (size_t)E * 2 + M + J;
    float *buf = malloc(n * sizeof(float));
    if (!buf) return 1;
    float *act = buf, *wt = act + (size_t)J * A, *pool = wt + J, *dp = pool + E;
    float *hd = dp + E, *dwj = hd + M;
    for (int b = 0; b < B; b++) {
        const float *eb = e + (size_t)b * J * E;
        float *deb = de + (size_t)b * J * E;
        /* pool: softmax over the joints of u . tanh(Wa e_j + ba), or the mean */
        memset(pool, 0, sizeof(float) * E);
        if (att) {
            float smax = -3.4e38f; /* not -INFINITY: built with -ffinite-math-only */
            for (int j = 0; j < J; j++) {
                float s = 0.0f;
                for (int a = 0; a < A; a++) {
                    float t = tanhf(ba[a] + dot(wa + (size_t)a * E, eb + (size_t)j * E, E));
                    act[j * A + a] = t;
                    s += u[a] * t;
                }
                wt[j] = s;
                smax = fmaxf(smax, s);
            }
            float z = 0.0f;
            for (int j = 0; j < J; j++) z += (wt[j] = expf(wt[j] - smax));
            for (int j = 0; j < J; j++) axpy(pool, (wt[j] /= z), eb + (size_t)j * E, E);
        } else {
            for (int j = 0; j < J; j++) axpy(pool, 1.0f / J, eb + (size_t)j * E, E);
        }
        /* head */
        float zb = b2;
        for (int m = 0; m < M; m++) {
            float h = b1[m] + dot(w1 + (size_t)m * E, pool, E);
            h = h > 0.0f ? h : 0.0f;
            hd[m] = keep ? h * keep[(size_t)b * M + m] : h;
            zb += w2[m] * hd[m];
        }
        float g = focal_grad(zb, y[b], alpha, gamma, sum) / (float)NB;
        /* backward through the head */
        *db2 += g;
        memset(dp, 0, sizeof(float) * E);
        for (int m = 0; m < M; m++) {
            dw2[m] += g * hd[m];
            /* hd > 0 exactly where the ReLU passed and dropout kept */
            float d = hd[m] > 0.0f ? g * w2[m] * (keep ? keep[(size_t)b * M + m] : 1.0f) : 0.0f;
            db1[m] += d;
            axpy(dw1 + (size_t)m * E, d, pool, E);
            axpy(dp, d, w1 + (size_t)m * E, E);
        }
        /* backward through the pool */
        if (!att) {
            for (int j = 0; j < J; j++)
                for (int i = 0; i < E; i++) deb[(size_t)j * E + i] = dp[i] / J;
            continue;
        }
        float s = 0.0f;
        for (int j = 0; j < J; j++) s += wt[j] * (dwj[j] = dot(dp, eb + (size_t)j * E, E));
        for (int j = 0; j < J; j++) {
            const float *ej = eb + (size_t)j * E;
            float *dej = deb + (size_t)j * E;
            float ds = wt[j] * (dwj[j] - s);
            for (int i = 0; i < E; i++) dej[i] = wt[j] * dp[i];
            for (int a = 0; a < A; a++) {
                float t = act[j * A + a];
                du[a] += ds * t;
                float dpre = ds * u[a] * (1.0f - t * t);
                dba[a] += dpre;
                axpy(dwa + (size_t)a * E, dpre, ej, E);
                axpy(dej, dpre, wa + (size_t)a * E, E);
            }
        }
    }
    free(buf);
    return 0;
}

int head_loss(int B, int J, int E, int A, int M, const float *e, const float *wa,
              const float *ba, const float *u, const float *w1, const float *b1,
              const float *w2, float b2, const float *keep, const float *y, float alpha,
              float gamma, float *loss, float *de, float *dwa, float *dba, float *du,
              float *dw1, float *db1, float *dw2, float *db2) {
    if (wa) {
        memset(dwa, 0, sizeof(float) * A * E);
        memset(dba, 0, sizeof(float) * A);
        memset(du, 0, sizeof(float) * A);
    }
    memset(dw1, 0, sizeof(float) * M * E);
    memset(db1, 0, sizeof(float) * M);
    memset(dw2, 0, sizeof(float) * M);
    *db2 = 0.0f;
    double sum = 0.0;
    int rc = head_acc(B, B, J, E, A, M, e, wa, ba, u, w1, b1, w2, b2, keep, y, alpha, gamma,
                      &sum, de, dwa, dba, du, dw1, db1, dw2, db2);
    *loss = (float)(sum / B);
    return rc;
}

/* SnapNet's whole training step on one batch: per-joint conv + ReLU + GRU encoder, pool,
 * head, mean focal loss and every gradient, run CW windows at a time (forward, head,
 * backward of a chunk before the next). Why: what the encoder's backward needs (every
 * state and gate of every step, 5H floats per sequence-step) is ~14 MB for a 64-window
 * batch, beyond the core's L2; a chunk's stays in it (CW = 4: 0.9 MB at T = 48, H = 32).
 * The result is the same floats as encoder, head_loss and encoder backward over the whole
 * batch: sequences are grouped by GROUP (4) in gru_kernel.c, a chunk of CW windows holds
 * CW J sequences, and with CW a multiple of 4 every group and every accumulation is the
 * one the whole batch would have.
 *
 * x: raw samples, sequence n = b J + j (window b, joint j) at x[n sxn + t sxt]; cwT [K, F],
 * wihT [F, 3H], whT [H, 3H] transposed for forward, whh [3H, H] and wih [3H, F] as they
 * are for backward; T the GRU's steps. The pool and head as head_loss. ADDS to every
 * gradient (the caller zeroes them); writes the mean loss. 0, 1 (memory) or 2 (sizes). */
int snapnet_step(int B, int J, int T, int H, int F, int K, int CW, const float *x, long sxn,
                 long sxt, const float *cwT, const float *cb, const float *wihT,
                 const float *bih, const float *whT, const float *bhh, const float *whh,
                 const float *wih, int A, int M, const float *wa, const float *ba,
                 const float *u, const float *w1, const float *b1, const float *w2, float b2,
                 const float *keep, const float *y, float alpha, float gamma, float *loss,
                 float *dcwT, float *dcb, float *dwihT, float *dbih, float *dwhhT,
                 float *dbhh, float *dwa, float *dba, float *du, float *dw1, float *db1,
                 float *dw2, float *db2) {
    if (CW < 1) return 2;
    const size_t seqs = (size_t)CW * J, st = seqs * T;
    float *hs = malloc(sizeof(float) * st * H), *rz = malloc(sizeof(float) * st * 2 * H);
    float *nn = malloc(sizeof(float) * st * H), *ghn = malloc(sizeof(float) * st * H);
    float *e = malloc(sizeof(float) * seqs * H), *de = malloc(sizeof(float) * seqs * H);
    int rc = 0;
    double sum = 0.0;
    if (!hs || !rz || !nn || !ghn || !e || !de) { rc = 1; goto done; }
    for (int b0 = 0; b0 < B && rc == 0; b0 += CW) {
        const int nb = B - b0 < CW ? B - b0 : CW, N = nb * J;
        const float *xc = x + (size_t)b0 * J * sxn;
        rc = gru_forward(N, T, H, F, K, xc, sxn, sxt, 0, cwT, cb, wihT, bih, whT, bhh, hs,
                         NULL, rz, nn, ghn);
        if (rc) break;
        for (int n = 0; n < N; n++)  /* the final states: the joint embeddings [nb, J, H] */
            memcpy(e + (size_t)n * H, hs + ((size_t)n * T + T - 1) * H, sizeof(float) * H);
        rc = head_acc(nb, B, J, H, A, M, e, wa, ba, u, w1, b1, w2, b2,
                      keep ? keep + (size_t)b0 * M : NULL, y + b0, alpha, gamma, &sum, de,
                      dwa, dba, du, dw1, db1, dw2, db2);
        if (rc) break;
        rc = gru_backward(N, T, H, F, K, NULL, de, whh, wih, hs, rz, nn, ghn, xc, sxn, sxt, 0,
                          cwT, cb, dwihT, dwhhT, dbih, dbhh, dcwT, dcb, NULL, 0, 0, 0);
    }
    *loss = (float)(sum / B);
done:
    free(hs); free(rz); free(nn); free(ghn); free(e); free(de);
    return rc;
}
