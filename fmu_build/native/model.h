/* The model side of the lvtorsion native FMU: what the FMI skeletons may know of the model.
 *
 * The model is a linear state-space system with MODEL_N_INPUTS inputs u, MODEL_N_STATES continuous states x
 * and MODEL_N_OUTPUTS outputs, x' = A x + B u, y = C x + D u, in the modal coordinates of its exact stepper
 * (model.c, with the data of the generated lvtorsion_model.h): co-simulation steps them exactly, Model
 * Exchange hands them to the host's integrator. Its whole state, including the step-size cache, is one flat
 * block of doubles of model_state_size() bytes: the skeleton allocates it, copies it for FMU states and
 * serializes it without knowing what is inside.
 */
#ifndef LVTORSION_MODEL_INTERFACE_H
#define LVTORSION_MODEL_INTERFACE_H

#include <stddef.h>

typedef struct ModelState ModelState;

extern const char *const MODEL_GUID_TEXT;
extern const unsigned MODEL_N_INPUTS;
extern const unsigned MODEL_N_OUTPUTS;
extern const unsigned MODEL_N_STATES;
const char *model_input_name(unsigned j);

size_t model_state_size(void);
void model_reset(ModelState *s); /* at rest, inputs zero, time zero */
double model_time(const ModelState *s);
void model_set_time(ModelState *s, double t);
double model_input(const ModelState *s, unsigned j);
void model_set_input(ModelState *s, unsigned j, double u);          /* and its derivative to 0 */
void model_set_input_derivative(ModelState *s, unsigned j, double du); /* first-order hold, next step */
double *model_states(ModelState *s);                               /* the MODEL_N_STATES states x */
void model_outputs(const ModelState *s, double *y);                 /* y = C x + D u */
void model_derivatives(const ModelState *s, double *dx);            /* x' = A x + B u */
/* The linear map itself, for directional derivatives: dx = A x + B u and y = C x + D u of any x, u
 * (either result may be NULL). */
void model_linear(const double *x, const double *u, double *dx, double *y);
/* Advance by h > 0 exactly, each input u + du t over the step; then u += du h. */
void model_step(ModelState *s, double h);

#endif
