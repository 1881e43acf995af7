/* The signal accessors of model.h that both model files share (model.c, tunable_model.c), written once:
 * each includes this after its own struct ModelState, whose time, u, du and x they read and write. One model
 * file is compiled into an FMU, so the definitions are made once there. */
#ifndef LVTORSION_MODEL_SIGNALS_H
#define LVTORSION_MODEL_SIGNALS_H

double model_time(const ModelState *s) { return s->time; }
void model_set_time(ModelState *s, double t) { s->time = t; }
double model_input(const ModelState *s, unsigned j) { return s->u[j]; }
void model_set_input(ModelState *s, unsigned j, double u) {
    s->u[j] = u;
    s->du[j] = 0.0;
}
void model_set_input_derivative(ModelState *s, unsigned j, double du) { s->du[j] = du; }
double *model_states(ModelState *s) { return s->x; }

#endif
