/* The model side of the lvtorsion native FMU: what the FMI skeleton (fmi2.c) may know of the model.
 *
 * The model is a linear state-space system with one input u and N outputs y = C x + D u, stepped exactly
 * for a zero-order-hold input (model.c, with the data of the generated lvtorsion_model.h). Its whole state,
 * including the step-size cache, is one flat block of doubles of model_state_size() bytes: the skeleton
 * allocates it, copies it for fmi2GetFMUstate and serializes it without knowing what is inside.
 */
#ifndef LVTORSION_MODEL_INTERFACE_H
#define LVTORSION_MODEL_INTERFACE_H

#include <stddef.h>

typedef struct ModelState ModelState;

extern const char *const MODEL_GUID_TEXT;
extern const char *const MODEL_INPUT_NAME;
extern const unsigned MODEL_N_OUTPUTS; /* value references: 0 the input, 1..MODEL_N_OUTPUTS the outputs */

size_t model_state_size(void);
void model_reset(ModelState *s);                   /* at rest, input zero, time zero */
double model_time(const ModelState *s);
void model_set_time(ModelState *s, double t);
double model_input(const ModelState *s);
void model_set_input(ModelState *s, double u);          /* and the input derivative to 0 */
void model_set_input_derivative(ModelState *s, double du); /* first-order hold over the next step */
void model_outputs(const ModelState *s, double *y); /* y = C x + D u: MODEL_N_OUTPUTS values */
double model_feedthrough(unsigned output);           /* D of output 0..MODEL_N_OUTPUTS-1: dy/du */
void model_step(ModelState *s, double h); /* advance by h > 0, u + du t over the step, exactly; u += du h */

#endif
