/* exp(A) by scaling and squaring with the [13/13] Pade approximant (Higham, SIAM J. Matrix Anal. Appl. 26,
 * 2005): scale A by 2^-s, r = (V - U)^-1 (V + U) by LU with partial pivoting, square s times. Two things cut
 * the squarings, each exact: A is first balanced by powers of 2 (Parlett and Reinsch; exp(D^-1 A D) =
 * D^-1 exp(A) D), and s is chosen from alpha_3 = max(||A^3||^(1/3), ||A^4||^(1/4)) <= theta13 instead of
 * ||A|| (Al-Mohy and Higham, SIAM J. Matrix Anal. Appl. 31, 2009, Theorem 4.2 with p = 3: the Pade error
 * bound holds for alpha_p). A reduced model's A is far from normal (||A|| 150 times its spectral radius
 * here): 5 squarings instead of 10 at 25 degC. The products skip zero entries of the left factor: the
 * discretization's augmented matrix has zero rows.
 */
#include <math.h>
#include <string.h>

#include "expm.h"

static const double PADE[14] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                                1187353796428800.0,  129060195264000.0,   10559470521600.0,
                                670442572800.0,      33522128640.0,       1323241920.0,
                                40840800.0,          960960.0,            16380.0,
                                182.0,               1.0};
static const double THETA13 = 5.371920351148152;

size_t expm_workspace(int n) { return (size_t)8 * n * n + 2 * (size_t)n; }

/* c = a b, all n x n; c may not alias a or b. Four rows of c at a time: each row of b loaded once for
 * four of them (the product is most of the cost: 13 of them for a 243 x 243 step). */
static void multiply(int n, const double *a, const double *b, double *c) {
    int i = 0, k, j;
    memset(c, 0, sizeof(double) * n * n);
    for (; i + 3 < n; i += 4) {
        double *restrict r0 = c + (size_t)i * n, *restrict r1 = r0 + n, *restrict r2 = r1 + n,
                         *restrict r3 = r2 + n;
        for (k = 0; k < n; k++) {
            const double *restrict brow = b + (size_t)k * n;
            double a0 = a[(size_t)i * n + k], a1 = a[(size_t)(i + 1) * n + k], a2 = a[(size_t)(i + 2) * n + k],
                   a3 = a[(size_t)(i + 3) * n + k];
            if (a0 == 0.0 && a1 == 0.0 && a2 == 0.0 && a3 == 0.0) continue;
            for (j = 0; j < n; j++) {
                double bj = brow[j];
                r0[j] += a0 * bj;
                r1[j] += a1 * bj;
                r2[j] += a2 * bj;
                r3[j] += a3 * bj;
            }
        }
    }
    for (; i < n; i++) {
        double *row = c + (size_t)i * n;
        for (k = 0; k < n; k++) {
            double aik = a[(size_t)i * n + k];
            const double *brow = b + (size_t)k * n;
            if (aik == 0.0) continue;
            for (j = 0; j < n; j++) row[j] += aik * brow[j];
        }
    }
}

/* out = c6 a6 + c4 a4 + c2 a2 + c0 I */
static void combine(int n, double c6, const double *a6, double c4, const double *a4, double c2, const double *a2,
                    double c0, double *out) {
    size_t i, nn = (size_t)n * n;
    for (i = 0; i < nn; i++) out[i] = c6 * a6[i] + c4 * a4[i] + c2 * a2[i];
    for (i = 0; i < (size_t)n; i++) out[i * n + i] += c0;
}

/* Solve p x = q in place (x over q), p n x n overwritten by its LU factors; 0 if p is singular. */
static int solve(int n, double *p, double *q, int *pivot) {
    int i, j, k;
    for (k = 0; k < n; k++) {
        int best = k;
        for (i = k + 1; i < n; i++)
            if (fabs(p[(size_t)i * n + k]) > fabs(p[(size_t)best * n + k])) best = i;
        if (p[(size_t)best * n + k] == 0.0) return 0;
        pivot[k] = best;
        if (best != k) {
            for (j = 0; j < n; j++) {
                double t = p[(size_t)k * n + j];
                p[(size_t)k * n + j] = p[(size_t)best * n + j];
                p[(size_t)best * n + j] = t;
                t = q[(size_t)k * n + j];
                q[(size_t)k * n + j] = q[(size_t)best * n + j];
                q[(size_t)best * n + j] = t;
            }
        }
        for (i = k + 1; i < n; i++) {
            double f = p[(size_t)i * n + k] / p[(size_t)k * n + k];
            if (f == 0.0) continue;
            p[(size_t)i * n + k] = f;
            for (j = k + 1; j < n; j++) p[(size_t)i * n + j] -= f * p[(size_t)k * n + j];
            for (j = 0; j < n; j++) q[(size_t)i * n + j] -= f * q[(size_t)k * n + j];
        }
    }
    for (k = n - 1; k >= 0; k--) { /* back substitution, every column of q at once */
        double d = p[(size_t)k * n + k];
        for (i = k + 1; i < n; i++) {
            double f = p[(size_t)k * n + i];
            if (f == 0.0) continue;
            for (j = 0; j < n; j++) q[(size_t)k * n + j] -= f * q[(size_t)i * n + j];
        }
        for (j = 0; j < n; j++) q[(size_t)k * n + j] /= d;
    }
    return 1;
}

static double norm1(int n, const double *a) { /* the largest column sum */
    double norm = 0.0;
    int j, k;
    for (j = 0; j < n; j++) {
        double column = 0.0;
        for (k = 0; k < n; k++) column += fabs(a[(size_t)k * n + j]);
        if (column > norm) norm = column;
    }
    return norm;
}

/* Balance x in place by powers of 2 (x <- D^-1 x D, D in d; EISPACK's balanc without permutations): until
 * no row and column pair's norm sum falls by 5 %. */
static void balance(int n, double *x, double *d) {
    int i, j, converged = 0;
    for (i = 0; i < n; i++) d[i] = 1.0;
    while (!converged) {
        converged = 1;
        for (i = 0; i < n; i++) {
            double c = 0.0, r = 0.0, f = 1.0, sum;
            for (j = 0; j < n; j++) {
                if (j == i) continue;
                c += fabs(x[(size_t)j * n + i]);
                r += fabs(x[(size_t)i * n + j]);
            }
            if (c == 0.0 || r == 0.0) continue;
            sum = c + r;
            while (c < r / 2.0) { /* c f^2 against r, f a power of 2 */
                f *= 2.0;
                c *= 4.0;
            }
            while (c >= r * 2.0) {
                f /= 2.0;
                c /= 4.0;
            }
            if ((c + r) / f < 0.95 * sum) { /* c f + r / f: the pair's new norm sum */
                converged = 0;
                d[i] *= f;
                for (j = 0; j < n; j++) x[(size_t)i * n + j] /= f;
                for (j = 0; j < n; j++) x[(size_t)j * n + i] *= f;
            }
        }
    }
}

int expm(int n, const double *a, double *out, double *work) {
    size_t i, nn = (size_t)n * n;
    double *x = work, *a2 = x + nn, *a4 = a2 + nn, *a6 = a4 + nn, *u = a6 + nn, *v = u + nn, *t = v + nn,
           *w = t + nn, *d = w + nn;
    int *pivot = (int *)(d + n);
    double alpha, scale;
    int s = 0, j, k;
    const double *b = PADE;
    memcpy(x, a, sizeof(double) * nn);
    balance(n, x, d);
    multiply(n, x, x, a2);
    multiply(n, a2, a2, a4);
    multiply(n, x, a2, u); /* A^3, for alpha_3 only */
    alpha = fmax(pow(norm1(n, u), 1.0 / 3.0), pow(norm1(n, a4), 0.25));
    if (alpha > THETA13) s = (int)ceil(log2(alpha / THETA13));
    scale = ldexp(1.0, -s); /* exact: the powers scale by 2^-ks */
    for (i = 0; i < nn; i++) {
        x[i] *= scale;
        a2[i] *= scale * scale;
        a4[i] *= (scale * scale) * (scale * scale);
    }
    multiply(n, a4, a2, a6);
    combine(n, b[13], a6, b[11], a4, b[9], a2, 0.0, t); /* U = x (a6 (b13 a6 + b11 a4 + b9 a2) + ...) */
    multiply(n, a6, t, w);
    combine(n, b[7], a6, b[5], a4, b[3], a2, b[1], t);
    for (i = 0; i < nn; i++) t[i] += w[i];
    multiply(n, x, t, u);
    combine(n, b[12], a6, b[10], a4, b[8], a2, 0.0, t); /* V = a6 (b12 a6 + b10 a4 + b8 a2) + ... */
    multiply(n, a6, t, v);
    combine(n, b[6], a6, b[4], a4, b[2], a2, b[0], t);
    for (i = 0; i < nn; i++) {
        v[i] += t[i];
        t[i] = v[i] - u[i]; /* the denominator */
        out[i] = v[i] + u[i];
    }
    if (!solve(n, t, out, pivot)) return 0;
    for (j = 0; j < s; j++) {
        multiply(n, out, out, w);
        memcpy(out, w, sizeof(double) * nn);
    }
    for (j = 0; j < n; j++) /* undo the balance: exp(A) = D exp(D^-1 A D) D^-1 */
        for (k = 0; k < n; k++) out[(size_t)j * n + k] *= d[j] / d[k];
    return 1;
}
