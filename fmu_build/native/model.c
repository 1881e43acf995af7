/* The equations of the lvtorsion native FMU: exact zero-order-hold steps of a linear state-space model.
 *
 * The model data (modal decomposition, output matrices) is in the generated header lvtorsion_model.h.
 * Each step advances by the exact solution for the step it is given (any h > 0) with the input linear over
 * the step, u(t) = u + du t (du = 0: zero-order hold): rigid-body double integrators in closed form, the
 * other states in the eigenbasis of A,
 * z <- exp(lambda h) z + (exp(lambda h) - 1) / lambda * g u + (exp(lambda h) - 1 - lambda h) / lambda^2 * g du,
 * with complex numbers kept as separate real and imaginary arrays. The factors of the last step size are
 * cached in the state.
 */
#include <math.h>
#include <string.h>

#include "lvtorsion_model.h"
#include "model.h"

#define STEP_TOLERANCE 1e-12 /* relative: steps closer than this reuse the cached factors */

struct ModelState {
    double time;
    double u;
    double du; /* input derivative over the next step (first-order hold); 0: zero-order hold */
    double rigid[2 * N_RIGID_PAIRS + 1]; /* position, velocity per pair (+1: never zero-sized) */
    double z_re[N_MODAL + 1];
    double z_im[N_MODAL + 1];
    double cached_h; /* 0: no factors yet */
    double e_re[N_MODAL + 1], e_im[N_MODAL + 1]; /* exp(lambda h) */
    double w_re[N_MODAL + 1], w_im[N_MODAL + 1]; /* (exp(lambda h) - 1) / lambda * g */
    double q_re[N_MODAL + 1], q_im[N_MODAL + 1]; /* (exp(lambda h) - 1 - lambda h) / lambda^2 * g */
};

const char *const MODEL_GUID_TEXT = MODEL_GUID;
const char *const MODEL_INPUT_NAME = INPUT_NAME;
const unsigned MODEL_N_OUTPUTS = N_OUTPUTS;

size_t model_state_size(void) { return sizeof(ModelState); }
void model_reset(ModelState *s) { memset(s, 0, sizeof(ModelState)); }
double model_time(const ModelState *s) { return s->time; }
void model_set_time(ModelState *s, double t) { s->time = t; }
double model_input(const ModelState *s) { return s->u; }
void model_set_input(ModelState *s, double u) {
    s->u = u;
    s->du = 0.0;
}
void model_set_input_derivative(ModelState *s, double du) { s->du = du; }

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

double model_feedthrough(unsigned output) { return D_FEEDTHROUGH[output]; }

static void step_factors(ModelState *s, double h) {
    int k;
    if (s->cached_h > 0.0 && fabs(h - s->cached_h) <= STEP_TOLERANCE * s->cached_h) return;
    for (k = 0; k < N_MODAL; k++) {
        double a = LAMBDA_RE[k] * h, b = LAMBDA_IM[k] * h;
        double mag = exp(a);
        double f_re, f_im; /* (exp(lambda h) - 1) / lambda */
        double p_re, p_im; /* (exp(lambda h) - 1 - lambda h) / lambda^2 = (f - h) / lambda */
        double d = LAMBDA_RE[k] * LAMBDA_RE[k] + LAMBDA_IM[k] * LAMBDA_IM[k];
        if (sqrt(a * a + b * b) < 1e-4) { /* series: no cancellation; error of order (lambda h)^3 h^2 */
            f_re = h * (1.0 + 0.5 * a + (a * a - b * b) / 6.0);
            f_im = h * (0.5 * b + a * b / 3.0);
            p_re = h * h * (0.5 + a / 6.0 + (a * a - b * b) / 24.0);
            p_im = h * h * (b / 6.0 + a * b / 12.0);
        } else {
            double n_re = expm1(a) * cos(b) - 2.0 * sin(0.5 * b) * sin(0.5 * b), n_im = mag * sin(b);
            f_re = (n_re * LAMBDA_RE[k] + n_im * LAMBDA_IM[k]) / d;
            f_im = (n_im * LAMBDA_RE[k] - n_re * LAMBDA_IM[k]) / d;
            p_re = ((f_re - h) * LAMBDA_RE[k] + f_im * LAMBDA_IM[k]) / d;
            p_im = (f_im * LAMBDA_RE[k] - (f_re - h) * LAMBDA_IM[k]) / d;
        }
        s->e_re[k] = mag * cos(b);
        s->e_im[k] = mag * sin(b);
        s->w_re[k] = f_re * G_RE[k] - f_im * G_IM[k];
        s->w_im[k] = f_re * G_IM[k] + f_im * G_RE[k];
        s->q_re[k] = p_re * G_RE[k] - p_im * G_IM[k];
        s->q_im[k] = p_re * G_IM[k] + p_im * G_RE[k];
    }
    s->cached_h = h;
}

void model_step(ModelState *s, double h) {
    int k;
    step_factors(s, h);
    for (k = 0; k < N_MODAL; k++) {
        double re = s->e_re[k] * s->z_re[k] - s->e_im[k] * s->z_im[k] + s->w_re[k] * s->u + s->q_re[k] * s->du;
        double im = s->e_re[k] * s->z_im[k] + s->e_im[k] * s->z_re[k] + s->w_im[k] * s->u + s->q_im[k] * s->du;
        s->z_re[k] = re;
        s->z_im[k] = im;
    }
    for (k = 0; k < N_RIGID_PAIRS; k++) { /* x_pos' = rate x_vel, x_vel' = gain (u + du t) */
        double *x = &s->rigid[2 * k];
        x[0] += RIGID_RATE[k] * h * (x[1] + RIGID_GAIN[k] * h * (0.5 * s->u + s->du * h / 6.0));
        x[1] += RIGID_GAIN[k] * h * (s->u + 0.5 * s->du * h);
    }
    s->u += s->du * h; /* the input at the end of the step, on its line */
}
