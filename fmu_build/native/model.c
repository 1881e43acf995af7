/* The equations of the lvtorsion native FMU: a linear state-space model in modal coordinates.
 *
 * The model data (eigenvalues, input and output weights) is in the generated header lvtorsion_model.h.
 * States x: each complex mode z (one of each conjugate pair) as (Re z, Im z), each real mode as z, each
 * rigid-body double integrator as (position, velocity). So z' = lambda z + g . u, and y = C x + D u.
 * A co-simulation step advances by the exact solution for the step it is given (any h > 0) with each input
 * linear over the step, u(t) = u + du t (du = 0: zero-order hold): rigid pairs in closed form, modes as
 * z <- exp(lambda h) z + (exp(lambda h) - 1) / lambda g.u + (exp(lambda h) - 1 - lambda h) / lambda^2 g.du.
 * The factors of the last step size are cached in the state.
 */
#include <math.h>
#include <string.h>

#include "lvtorsion_model.h"
#include "model.h"

#define STEP_TOLERANCE 1e-12 /* relative: steps closer than this reuse the cached factors */
#define REAL_START N_COMPLEX                  /* x index of real mode k is k + REAL_START (k >= N_COMPLEX) */
#define RIGID_START (N_COMPLEX + N_MODAL)      /* x index of rigid pair r's position is RIGID_START + 2 r */

struct ModelState {
    double time;
    double u[N_INPUTS];
    double du[N_INPUTS]; /* input derivatives over the next step (first-order hold); 0: zero-order hold */
    double x[N_STATES + 1]; /* +1: never zero-sized */
    double cached_h;       /* 0: no factors yet */
    double e_re[N_MODAL + 1], e_im[N_MODAL + 1]; /* exp(lambda h) */
    double f_re[N_MODAL + 1], f_im[N_MODAL + 1]; /* (exp(lambda h) - 1) / lambda */
    double p_re[N_MODAL + 1], p_im[N_MODAL + 1]; /* (exp(lambda h) - 1 - lambda h) / lambda^2 */
};

const char *const MODEL_GUID_TEXT = MODEL_GUID;
const unsigned MODEL_N_INPUTS = N_INPUTS;
const unsigned MODEL_N_OUTPUTS = N_OUTPUTS;
const unsigned MODEL_N_STATES = N_STATES;
const unsigned MODEL_N_PARAMETERS = 0;

const char *model_input_name(unsigned j) { return INPUT_NAMES[j]; }
const char *model_parameter_name(unsigned k) { (void)k; return ""; }
size_t model_state_size(void) { return sizeof(ModelState); }
size_t model_workspace_size(void) { return 0; }
void model_reset(ModelState *s) { memset(s, 0, sizeof(ModelState)); }
#include "model_signals.h"
double model_parameter(const ModelState *s, unsigned k) { (void)s; (void)k; return 0.0; }
int model_check_parameter(unsigned k, double value, char *why, size_t size) {
    (void)k; (void)value;
    if (size) why[0] = '\0';
    return 0; /* no parameters: the skeleton never asks */
}
void model_set_parameter(ModelState *s, unsigned k, double value) { (void)s; (void)k; (void)value; }

/* g_k . v for mode k: the mode's complex input weight times the inputs (or their derivatives). */
static void weighted(int k, const double *v, double *re, double *im) {
    int j;
    *re = 0.0;
    *im = 0.0;
    for (j = 0; j < N_INPUTS; j++) {
        *re += G_RE[k][j] * v[j];
        *im += G_IM[k][j] * v[j];
    }
}

static double mode_re(const double *x, int k) { return k < N_COMPLEX ? x[2 * k] : x[k + REAL_START]; }
static double mode_im(const double *x, int k) { return k < N_COMPLEX ? x[2 * k + 1] : 0.0; }

static void set_mode(double *x, int k, double re, double im) {
    if (k < N_COMPLEX) {
        x[2 * k] = re;
        x[2 * k + 1] = im;
    } else {
        x[k + REAL_START] = re; /* a real mode: real eigenvalue and weights, im is 0 */
    }
}

void model_linear(const ModelState *s, const double *x, const double *u, double *dx, double *y) {
    int i, k, j;
    (void)s; /* fixed: no parameters */
    if (dx) {
        for (k = 0; k < N_MODAL; k++) {
            double re = mode_re(x, k), im = mode_im(x, k), g_re, g_im;
            weighted(k, u, &g_re, &g_im);
            set_mode(dx, k, LAMBDA_RE[k] * re - LAMBDA_IM[k] * im + g_re, LAMBDA_IM[k] * re + LAMBDA_RE[k] * im + g_im);
        }
        for (k = 0; k < N_RIGID_PAIRS; k++) {
            double force = 0.0;
            for (j = 0; j < N_INPUTS; j++) force += RIGID_GAIN[k][j] * u[j];
            dx[RIGID_START + 2 * k] = RIGID_RATE[k] * x[RIGID_START + 2 * k + 1];
            dx[RIGID_START + 2 * k + 1] = force;
        }
    }
    if (y) {
        for (i = 0; i < N_OUTPUTS; i++) {
            double v = 0.0;
            for (j = 0; j < N_INPUTS; j++) v += D_FEEDTHROUGH[i][j] * u[j];
            for (k = 0; k < N_STATES; k++) v += C_STATES[i][k] * x[k];
            y[i] = v;
        }
    }
}

void model_outputs(const ModelState *s, double *y) { model_linear(s, s->x, s->u, NULL, y); }
void model_derivatives(const ModelState *s, double *dx) { model_linear(s, s->x, s->u, dx, NULL); }

static void step_factors(ModelState *s, double h) {
    int k;
    if (s->cached_h > 0.0 && fabs(h - s->cached_h) <= STEP_TOLERANCE * s->cached_h) return;
    for (k = 0; k < N_MODAL; k++) {
        double a = LAMBDA_RE[k] * h, b = LAMBDA_IM[k] * h;
        double mag = exp(a);
        double d = LAMBDA_RE[k] * LAMBDA_RE[k] + LAMBDA_IM[k] * LAMBDA_IM[k];
        if (sqrt(a * a + b * b) < 1e-4) { /* series: no cancellation; error of order (lambda h)^3 h^2 */
            s->f_re[k] = h * (1.0 + 0.5 * a + (a * a - b * b) / 6.0);
            s->f_im[k] = h * (0.5 * b + a * b / 3.0);
            s->p_re[k] = h * h * (0.5 + a / 6.0 + (a * a - b * b) / 24.0);
            s->p_im[k] = h * h * (b / 6.0 + a * b / 12.0);
        } else { /* f = (exp(lambda h) - 1) / lambda, p = (f - h) / lambda */
            double n_re = expm1(a) * cos(b) - 2.0 * sin(0.5 * b) * sin(0.5 * b), n_im = mag * sin(b);
            s->f_re[k] = (n_re * LAMBDA_RE[k] + n_im * LAMBDA_IM[k]) / d;
            s->f_im[k] = (n_im * LAMBDA_RE[k] - n_re * LAMBDA_IM[k]) / d;
            s->p_re[k] = ((s->f_re[k] - h) * LAMBDA_RE[k] + s->f_im[k] * LAMBDA_IM[k]) / d;
            s->p_im[k] = (s->f_im[k] * LAMBDA_RE[k] - (s->f_re[k] - h) * LAMBDA_IM[k]) / d;
        }
        s->e_re[k] = mag * cos(b);
        s->e_im[k] = mag * sin(b);
    }
    s->cached_h = h;
}

int model_step(ModelState *s, double h, void *workspace) {
    int k, j;
    (void)workspace;
    step_factors(s, h);
    for (k = 0; k < N_MODAL; k++) {
        double re = mode_re(s->x, k), im = mode_im(s->x, k), gu_re, gu_im, gd_re, gd_im;
        weighted(k, s->u, &gu_re, &gu_im);
        weighted(k, s->du, &gd_re, &gd_im);
        set_mode(s->x, k,
                 s->e_re[k] * re - s->e_im[k] * im + s->f_re[k] * gu_re - s->f_im[k] * gu_im + s->p_re[k] * gd_re -
                     s->p_im[k] * gd_im,
                 s->e_re[k] * im + s->e_im[k] * re + s->f_re[k] * gu_im + s->f_im[k] * gu_re + s->p_re[k] * gd_im +
                     s->p_im[k] * gd_re);
    }
    for (k = 0; k < N_RIGID_PAIRS; k++) { /* x_pos' = rate x_vel, x_vel' = gain . (u + du t) */
        double *x = &s->x[RIGID_START + 2 * k], force = 0.0, slope = 0.0;
        for (j = 0; j < N_INPUTS; j++) {
            force += RIGID_GAIN[k][j] * s->u[j];
            slope += RIGID_GAIN[k][j] * s->du[j];
        }
        x[0] += RIGID_RATE[k] * h * (x[1] + h * (0.5 * force + slope * h / 6.0));
        x[1] += h * (force + 0.5 * slope * h);
    }
    for (j = 0; j < N_INPUTS; j++) s->u[j] += s->du[j] * h; /* the input at the end of the step, on its line */
    return 1;
}
