/* The matrix exponential of the tunable native FMU (tunable_model.c): no library, C99 and libm only. */
#ifndef LVTORSION_EXPM_H
#define LVTORSION_EXPM_H

#include <stddef.h>

/* Doubles of scratch expm needs for an n x n matrix (and n ints' worth for the pivots). */
size_t expm_workspace(int n);
/* out = exp(a), both n x n row-major (a is not changed; out may not alias it). 0 if the Pade denominator
 * was singular, else 1. */
int expm(int n, const double *a, double *out, double *work);

#endif
