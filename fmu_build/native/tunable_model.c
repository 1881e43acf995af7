/* The equations of the tunable lvtorsion native FMU: a linear state-space model whose A and C depend on its
 * parameters, A = A0 + sum_k f_k(p_k) A_k and C = C0 + sum_k f_k(p_k) C_k, with B and D fixed
 * (modal_model.statespace.parametric).
 *
 * The data is in the generated header lvtorsion_model.h. f_k is the value itself (PARAMETER_KIND 0) or, for
 * a temperature, the inverse WLF shift 1 / a_T = 10^(C1 (T - Tref) / (C2 + T - Tref)) (kind 1; constants
 * C1, C2, Tref). A and C are formed whenever a parameter is set (before initialization ends: they are fixed). The
 * states are the reduced model's coordinates, dense, so a co-simulation step needs the discretization of
 * the step it is given: with u(t) = u + du t over the step, x <- Phi x + G0 u + G1 du, where Phi, G0 and G1
 * are the top blocks of exp([A B 0; 0 0 I; 0 0 0] h) (expm.c), cached for the last step size.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "expm.h"
#include "lvtorsion_model.h"
#include "model.h"

#define STEP_TOLERANCE 1e-12 /* relative: steps closer than this reuse the cached factors */
/* relative: a value this close to the range is inside (-40 degC is 233.14999999999998 K); RANGE_SLACK of
 * modal_model.statespace.parametric */
#define RANGE_SLACK 1e-12
#define N_AUGMENTED (N_STATES + 2 * N_INPUTS)
#define KIND_LINEAR 0
#define KIND_INVERSE_WLF_SHIFT 1

struct ModelState {
    double time;
    double u[N_INPUTS];
    double du[N_INPUTS];
    double x[N_STATES];
    double parameter[N_PARAMETERS];
    double a[N_STATES * N_STATES]; /* A at the parameters */
    double c[N_OUTPUTS * N_STATES]; /* C at the parameters */
    double cached_h;               /* 0: no factors for this A yet */
    double phi[N_STATES * N_STATES], g0[N_STATES * N_INPUTS], g1[N_STATES * N_INPUTS];
};

const char *const MODEL_GUID_TEXT = MODEL_GUID;
const unsigned MODEL_N_INPUTS = N_INPUTS;
const unsigned MODEL_N_OUTPUTS = N_OUTPUTS;
const unsigned MODEL_N_STATES = N_STATES;
const unsigned MODEL_N_PARAMETERS = N_PARAMETERS;

const char *model_input_name(unsigned j) { return INPUT_NAMES[j]; }
const char *model_parameter_name(unsigned k) { return PARAMETER_NAMES[k]; }
size_t model_state_size(void) { return sizeof(ModelState); }
size_t model_workspace_size(void) {
    return sizeof(double) * (2 * (size_t)N_AUGMENTED * N_AUGMENTED + expm_workspace(N_AUGMENTED));
}
#include "model_signals.h"
double model_parameter(const ModelState *s, unsigned k) { return s->parameter[k]; }

static double coefficient(unsigned k, double value) {
    if (PARAMETER_KIND[k] == KIND_INVERSE_WLF_SHIFT) {
        double dt = value - PARAMETER_CONSTANTS[k][2];
        return pow(10.0, PARAMETER_CONSTANTS[k][0] * dt / (PARAMETER_CONSTANTS[k][1] + dt));
    }
    return value;
}

static void form_matrices(ModelState *s) {
    unsigned i, k;
    memcpy(s->a, A_CONSTANT, sizeof s->a);
    memcpy(s->c, C_CONSTANT, sizeof s->c);
    for (k = 0; k < N_PARAMETERS; k++) {
        double f = coefficient(k, s->parameter[k]);
        const double *a_term = &A_TERMS[k * N_STATES][0], *c_term = &C_TERMS[k * N_OUTPUTS][0];
        for (i = 0; i < N_STATES * N_STATES; i++) s->a[i] += f * a_term[i];
        for (i = 0; i < N_OUTPUTS * N_STATES; i++) s->c[i] += f * c_term[i];
    }
    s->cached_h = 0.0;
}

int model_check_parameter(unsigned k, double value, char *why, size_t size) {
    if (!isfinite(value)) {
        snprintf(why, size, "not finite");
        return 0;
    }
    double slack = RANGE_SLACK * fmax(fabs(PARAMETER_MIN[k]), fabs(PARAMETER_MAX[k]));
    if (value < PARAMETER_MIN[k] - slack || value > PARAMETER_MAX[k] + slack) {
        if (strcmp(PARAMETER_UNITS[k], "K") == 0)
            snprintf(why, size, "outside the model's range %.6g to %.6g K (%.6g to %.6g degC)", PARAMETER_MIN[k],
                     PARAMETER_MAX[k], PARAMETER_MIN[k] - 273.15, PARAMETER_MAX[k] - 273.15);
        else
            snprintf(why, size, "outside the model's range %.6g to %.6g%s%s", PARAMETER_MIN[k], PARAMETER_MAX[k],
                     PARAMETER_UNITS[k][0] ? " " : "", PARAMETER_UNITS[k]);
        return 0;
    }
    return 1;
}

void model_set_parameter(ModelState *s, unsigned k, double value) {
    s->parameter[k] = value;
    form_matrices(s);
}

void model_reset(ModelState *s) {
    memset(s, 0, sizeof(ModelState));
    memcpy(s->parameter, PARAMETER_START, sizeof s->parameter);
    form_matrices(s);
}

void model_linear(const ModelState *s, const double *x, const double *u, double *dx, double *y) {
    int i, k, j;
    if (dx) {
        for (i = 0; i < N_STATES; i++) {
            const double *row = s->a + (size_t)i * N_STATES;
            double v = 0.0;
            for (k = 0; k < N_STATES; k++) v += row[k] * x[k];
            for (j = 0; j < N_INPUTS; j++) v += B_INPUT[i][j] * u[j];
            dx[i] = v;
        }
    }
    if (y) {
        for (i = 0; i < N_OUTPUTS; i++) {
            double v = 0.0;
            for (j = 0; j < N_INPUTS; j++) v += D_FEEDTHROUGH[i][j] * u[j];
            for (k = 0; k < N_STATES; k++) v += s->c[(size_t)i * N_STATES + k] * x[k];
            y[i] = v;
        }
    }
}

void model_outputs(const ModelState *s, double *y) { model_linear(s, s->x, s->u, NULL, y); }
void model_derivatives(const ModelState *s, double *dx) { model_linear(s, s->x, s->u, dx, NULL); }

/* Phi, G0, G1 for the step h from exp of the augmented matrix (module comment). */
static int discretize(ModelState *s, double h, double *work) {
    const int na = N_AUGMENTED;
    double *big = work, *e = big + (size_t)na * na;
    int i, k, j;
    if (s->cached_h > 0.0 && fabs(h - s->cached_h) <= STEP_TOLERANCE * s->cached_h) return 1;
    memset(big, 0, sizeof(double) * na * na);
    for (i = 0; i < N_STATES; i++) {
        for (k = 0; k < N_STATES; k++) big[(size_t)i * na + k] = s->a[(size_t)i * N_STATES + k] * h;
        for (j = 0; j < N_INPUTS; j++) big[(size_t)i * na + N_STATES + j] = B_INPUT[i][j] * h;
    }
    for (j = 0; j < N_INPUTS; j++) big[(size_t)(N_STATES + j) * na + N_STATES + N_INPUTS + j] = h;
    if (!expm(na, big, e, e + (size_t)na * na)) return 0;
    for (i = 0; i < N_STATES; i++) {
        memcpy(s->phi + (size_t)i * N_STATES, e + (size_t)i * na, sizeof(double) * N_STATES);
        for (j = 0; j < N_INPUTS; j++) {
            s->g0[i * N_INPUTS + j] = e[(size_t)i * na + N_STATES + j];
            s->g1[i * N_INPUTS + j] = e[(size_t)i * na + N_STATES + N_INPUTS + j];
        }
    }
    s->cached_h = h;
    return 1;
}

int model_step(ModelState *s, double h, void *workspace) {
    double *next = (double *)workspace; /* the discretization is done with its scratch by now */
    int i, k, j;
    if (!discretize(s, h, (double *)workspace)) return 0;
    for (i = 0; i < N_STATES; i++) {
        const double *row = s->phi + (size_t)i * N_STATES;
        double v = 0.0;
        for (k = 0; k < N_STATES; k++) v += row[k] * s->x[k];
        for (j = 0; j < N_INPUTS; j++) v += s->g0[i * N_INPUTS + j] * s->u[j] + s->g1[i * N_INPUTS + j] * s->du[j];
        next[i] = v;
    }
    memcpy(s->x, next, sizeof(double) * N_STATES);
    for (j = 0; j < N_INPUTS; j++) s->u[j] += s->du[j] * h;
    return 1;
}
