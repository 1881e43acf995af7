/* What the two fuzz hosts (fmi_fuzz.c for FMI 2.0, fmi3_fuzz.c for FMI 3.0) share: a seeded random
 * generator, random arguments, counted allocations and the PROMISE check (which needs `sequence` and `call`
 * in scope). Included once by each host. */
#ifndef LVTORSION_FUZZ_COMMON_H
#define LVTORSION_FUZZ_COMMON_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static uint64_t rng_state;
static uint64_t next(void) { /* xorshift64* */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ULL;
}
static unsigned pick(unsigned n) { return (unsigned)(next() % n); }
static double uniform(double lo, double hi) { return lo + (hi - lo) * ((double)(next() >> 11) / 9007199254740992.0); }

static long outstanding; /* allocations not yet freed */
static void *allocate(size_t n, size_t size) {
    void *p = calloc(n, size);
    if (p) outstanding++;
    return p;
}
static void release(void *p) {
    if (p) outstanding--;
    free(p);
}

static int findings;
#define PROMISE(cond, ...)                                                    \
    do {                                                                      \
        if (!(cond)) {                                                        \
            findings++;                                                       \
            fprintf(stderr, "sequence %ld, call %d: ", sequence, call);       \
            fprintf(stderr, __VA_ARGS__);                                     \
            fprintf(stderr, "\n");                                            \
        }                                                                     \
    } while (0)

static unsigned n_inputs, n_outputs, n_states;
static int wild; /* an accepted input or step was huge: outputs may overflow, legitimately */

static double any_value(void) {
    switch (pick(10)) {
    case 0: return 0.0;
    case 1: return NAN;
    case 2: return INFINITY;
    case 3: return -INFINITY;
    case 4: return 1e300;
    case 5: return -0.0;
    case 6: return 1e-300;
    default: return uniform(-1e6, 1e6);
    }
}
static double any_step(void) {
    switch (pick(8)) {
    case 0: return 0.0;
    case 1: return -1e-3;
    case 2: return NAN;
    case 3: return INFINITY;
    case 4: return 1e9;
    default: return uniform(1e-6, 1e-2);
    }
}
static unsigned any_vr(void) { /* inputs, outputs, states, derivatives, and beyond */
    switch (pick(8)) {
    case 0: return pick(n_inputs);
    case 1: return n_inputs + n_outputs + 2 * n_states;
    case 2: return 0xFFFFFFFFu;
    case 3: return n_inputs + n_outputs + pick(2 * n_states);
    default: return pick(n_inputs + n_outputs);
    }
}

#endif
