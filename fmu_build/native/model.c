/* The equations of the lvtorsion native FMU: exact zero-order-hold steps of a linear state-space model.
 *
 * The model data (modal decomposition, output matrices) is in the generated header lvtorsion_model.h.
 * Each step advances by the exact discretization for the step it is given (any h > 0): rigid-body double
 * integrators in closed form, the other states in the eigenbasis of A,
 * z <- exp(lambda h) z + (exp(lambda h) - 1) / lambda * g u, with complex numbers kept as separate real and
 * imaginary arrays. The factors of the last step size are cached in the state.
 */
#include <math.h>
#include <string.h>

#include "lvtorsion_model.h"
#include "model.h"

#define STEP_TOLERANCE 1e-12 /* relative: steps closer than this reuse the cached factors */

struct ModelState {
    double time;
    double u;
    double rigid[2 * N_RIGID_PAIRS + 1]; /* position, velocity per pair (+1: never zero-sized) */
    double z_re[N_MODAL + 1];
    double z_im[N_MODAL + 1];
    double cached_h; /* 0: no factors yet */
    double e_re[N_MODAL + 1], e_im[N_MODAL + 1]; /* exp(lambda h) */
    double w_re[N_MODAL + 1], w_im[N_MODAL + 1]; /* (exp(lambda h) - 1) / lambda * g */
};

const char *const MODEL_GUID_TEXT = MODEL_GUID;
const char *const MODEL_INPUT_NAME = INPUT_NAME;
const unsigned MODEL_N_OUTPUTS = N_OUTPUTS;

size_t model_state_size(void) { return sizeof(ModelState); }
void model_reset(ModelState *s) { memset(s, 0, sizeof(ModelState)); }
double model_time(const ModelState *s) { return s->time; }
void model_set_time(ModelState *s, double t) { s->time = t; }
double model_input(const ModelState *s) { return s->u; }
void model_set_input(ModelState *s, double u) { s->u = u; }

void model_outputs(const ModelState *s, double *y) {
    int i, k;
    for (i = 0; i < N_OUTPUTS; i++) {
        double v = D_FEEDTHROUGH[i] * s->u;
        for (k = 0; k < N_MODAL; k++) v += CV_RE[i][k] * s->z_re[k] - CV_IM[i][k] * s->z_im[k];
        for (k = 0; k < N_RIGID_PAIRS; k++)
            v += C_RIGID_POS[i][k] * s->rigid[2 * k] + C_RIGID_VEL[i][k] * s->rigid[2 * k + 1];
        y[i] = v;
    }
}

static void step_factors(ModelState *s, double h) {
    int k;
    if (s->cached_h > 0.0 && fabs(h - s->cached_h) <= STEP_TOLERANCE * s->cached_h) return;
    for (k = 0; k < N_MODAL; k++) {
        double a = LAMBDA_RE[k] * h, b = LAMBDA_IM[k] * h;
        double mag = exp(a);
        double f_re, f_im; /* (exp(lambda h) - 1) / lambda */
        if (sqrt(a * a + b * b) < 1e-8) {
            f_re = h * (1.0 + 0.5 * a);
            f_im = h * 0.5 * b;
        } else {
            double n_re = expm1(a) * cos(b) - 2.0 * sin(0.5 * b) * sin(0.5 * b), n_im = mag * sin(b);
            double d = LAMBDA_RE[k] * LAMBDA_RE[k] + LAMBDA_IM[k] * LAMBDA_IM[k];
            f_re = (n_re * LAMBDA_RE[k] + n_im * LAMBDA_IM[k]) / d;
            f_im = (n_im * LAMBDA_RE[k] - n_re * LAMBDA_IM[k]) / d;
        }
        s->e_re[k] = mag * cos(b);
        s->e_im[k] = mag * sin(b);
        s->w_re[k] = f_re * G_RE[k] - f_im * G_IM[k];
        s->w_im[k] = f_re * G_IM[k] + f_im * G_RE[k];
    }
    s->cached_h = h;
}

void model_step(ModelState *s, double h) {
    int k;
    step_factors(s, h);
    for (k = 0; k < N_MODAL; k++) {
        double re = s->e_re[k] * s->z_re[k] - s->e_im[k] * s->z_im[k] + s->w_re[k] * s->u;
        double im = s->e_re[k] * s->z_im[k] + s->e_im[k] * s->z_re[k] + s->w_im[k] * s->u;
        s->z_re[k] = re;
        s->z_im[k] = im;
    }
    for (k = 0; k < N_RIGID_PAIRS; k++) { /* x_pos' = rate x_vel, x_vel' = gain u */
        double *x = &s->rigid[2 * k];
        x[0] += RIGID_RATE[k] * h * (x[1] + 0.5 * RIGID_GAIN[k] * s->u * h);
        x[1] += RIGID_GAIN[k] * s->u * h;
    }
}
