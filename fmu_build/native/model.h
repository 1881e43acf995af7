/* The model side of the lvtorsion native FMU: what the FMI skeletons may know of the model.
 *
 * The model is a linear state-space system with MODEL_N_INPUTS inputs u, MODEL_N_STATES continuous states x
 * and MODEL_N_OUTPUTS outputs, x' = A x + B u, y = C x + D u, in the modal coordinates of its exact stepper
 * (model.c, with the data of the generated lvtorsion_model.h): co-simulation steps them exactly, Model
 * Exchange hands them to the host's integrator. Its whole state, including the step-size cache, is one flat
 * block of doubles of model_state_size() bytes: the skeleton allocates it, copies it for FMU states and
 * serializes it without knowing what is inside.
 *
 * Two models implement this interface: model.c, fixed, in the modal coordinates of its exact stepper, and
 * tunable_model.c, whose A depends on MODEL_N_PARAMETERS parameters set before initialization ends (its
 * reduced coordinates dense, each step discretized by a matrix exponential, expm.c).
 */
#ifndef LVTORSION_MODEL_INTERFACE_H
#define LVTORSION_MODEL_INTERFACE_H

#include <stddef.h>

typedef struct ModelState ModelState;

extern const char *const MODEL_GUID_TEXT;
extern const unsigned MODEL_N_INPUTS;
extern const unsigned MODEL_N_OUTPUTS;
extern const unsigned MODEL_N_STATES;
extern const unsigned MODEL_N_PARAMETERS; /* 0 for a fixed model */
const char *model_input_name(unsigned j);
const char *model_parameter_name(unsigned k);

size_t model_state_size(void);
size_t model_workspace_size(void); /* scratch bytes model_step may use (the skeleton allocates them once) */
void model_reset(ModelState *s); /* at rest, inputs zero, time zero */
double model_time(const ModelState *s);
void model_set_time(ModelState *s, double t);
double model_input(const ModelState *s, unsigned j);
void model_set_input(ModelState *s, unsigned j, double u);          /* and its derivative to 0 */
void model_set_input_derivative(ModelState *s, unsigned j, double du); /* first-order hold, next step */
double model_parameter(const ModelState *s, unsigned k);
/* 1 if `value` is allowed for parameter k; otherwise 0 and the reason in `why` (nothing changes). */
int model_check_parameter(unsigned k, double value, char *why, size_t size);
void model_set_parameter(ModelState *s, unsigned k, double value); /* a checked value */
double *model_states(ModelState *s);                               /* the MODEL_N_STATES states x */
void model_outputs(const ModelState *s, double *y);                 /* y = C x + D u */
void model_derivatives(const ModelState *s, double *dx);            /* x' = A x + B u */
/* The linear map itself, for directional derivatives: dx = A x + B u and y = C x + D u of any x, u
 * (either result may be NULL), A at the parameters of `s`. */
void model_linear(const ModelState *s, const double *x, const double *u, double *dx, double *y);
/* Advance by h > 0 exactly, each input u + du t over the step; then u += du h. 0 if it could not (the
 * discretization failed: a singular Pade denominator), the state then unchanged. */
int model_step(ModelState *s, double h, void *workspace);

#endif
