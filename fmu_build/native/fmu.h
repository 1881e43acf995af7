/* The FMI skeleton of the lvtorsion native FMU, shared by FMI 2.0 (fmi2.c) and FMI 3.0 (fmi3.c): one
 * instance, one state machine, the argument checks, logging, lazy outputs, FMU states and the linear
 * model's derivatives, written once. The two API files only translate their signatures and name the
 * states each call is allowed in; the equations are behind model.h.
 *
 * Every function here returns a status with the values of fmi2Status and fmi3Status alike, and assumes its
 * caller has checked the machine state (CHECK). A refusal logs "<call>: <detail>" and enters the error
 * state, where only diagnosis, FMU-state access, reset and free remain allowed.
 */
#ifndef LVTORSION_FMU_H
#define LVTORSION_FMU_H

#include <stddef.h>

#include "model.h"

/* Plain ints, so that they convert silently to either version's status enumeration. */
#define FMU_OK 0
#define FMU_DISCARD 2
#define FMU_ERROR 3

/* The machine states of both interfaces of both versions; an instance only ever visits its own. */
typedef enum {
    INSTANTIATED = 1 << 0,
    INITIALIZATION = 1 << 1,
    STEP_COMPLETE = 1 << 2, /* co-simulation: FMI 2.0 "step complete", FMI 3.0 "step mode" */
    STEP_FAILED = 1 << 3,
    TERMINATED = 1 << 4,
    ERROR_STATE = 1 << 5,
    EVENT_MODE = 1 << 6,     /* Model Exchange */
    CONTINUOUS_TIME = 1 << 7 /* Model Exchange */
} MachineState;

#define LAST_STATE CONTINUOUS_TIME
#define RUNNING (STEP_COMPLETE | STEP_FAILED | EVENT_MODE | CONTINUOUS_TIME)
#define DIAGNOSIS (INITIALIZATION | RUNNING | TERMINATED | ERROR_STATE)
#define ANY_STATE (INSTANTIATED | DIAGNOSIS)
#define SETTABLE (INSTANTIATED | INITIALIZATION | STEP_COMPLETE | EVENT_MODE | CONTINUOUS_TIME)
#define ME_EVALUATION (EVENT_MODE | CONTINUOUS_TIME | TERMINATED | ERROR_STATE)

/* Value references: inputs 0..NI-1, outputs NI..NI+NO-1, states NI+NO..NI+NO+NX-1, their derivatives after
 * them, then the parameters; FMI 3.0 adds the independent variable time last. */
#define FIRST_OUTPUT MODEL_N_INPUTS
#define FIRST_STATE (MODEL_N_INPUTS + MODEL_N_OUTPUTS)
#define FIRST_DERIVATIVE (FIRST_STATE + MODEL_N_STATES)
#define FIRST_PARAMETER (FIRST_DERIVATIVE + MODEL_N_STATES)
#define N_VARIABLES (FIRST_PARAMETER + MODEL_N_PARAMETERS)
#define TIME_REFERENCE N_VARIABLES

#define LOG_CATEGORY "logStatusError" /* the one category of the modelDescription */

typedef enum { MODEL_EXCHANGE, CO_SIMULATION } Interface;

typedef struct Instance Instance;
/* Hands one finished message to the host's logger, in the version's own calling convention. */
typedef void (*Logger)(const Instance *m, int status, const char *message);

struct Instance {
    int version; /* 2 or 3: the states' names in messages */
    Interface interface;
    char name[128];
    int logging;
    int state;
    Logger log;
    void (*host_logger)(void); /* the host's callback, in its own type only to `log` */
    void *environment;         /* and its argument */
    void *(*allocate)(size_t n, size_t size);
    void (*release)(void *p);
    int dirty_y, dirty_dx; /* outputs, derivatives must be recomputed (input or state changed since) */
    ModelState *model;
    void *work; /* model_step's scratch */
    double *y, *dx;
};

#define CHECK(instance, call, mask)                    \
    Instance *m = (Instance *)(instance);              \
    if (!m) return FMU_ERROR;                          \
    if (!fmu_allowed(m, call, mask)) return FMU_ERROR;

/* NULL if the token is not this model's or memory runs out (nothing allocated then). */
Instance *fmu_instantiate(int version, Interface interface, const char *name, const char *token, Logger log,
                          void (*host_logger)(void), void *environment, void *(*allocate)(size_t, size_t),
                          void (*release)(void *), int logging);
void fmu_free(Instance *m);
int fmu_allowed(Instance *m, const char *call, int mask);
int fmu_fail(Instance *m, const char *call, const char *detail);
void fmu_log(const Instance *m, int status, const char *message);

int fmu_set_debug_logging(Instance *m, const char *call, int on, size_t n, const char *const categories[]);
int fmu_setup(Instance *m, const char *call, double start, int stop_defined, double stop);
int fmu_exit_initialization(Instance *m);
int fmu_reset(Instance *m);
int fmu_get_real(Instance *m, const char *call, const unsigned vr[], size_t n, double values[]);
int fmu_set_real(Instance *m, const char *call, const unsigned vr[], size_t n, const double values[]);
int fmu_no_variables(Instance *m, const char *call, size_t n);
int fmu_set_input_derivatives(Instance *m, const char *call, const unsigned vr[], size_t n, const int order[],
                              const double values[]);
int fmu_directional_derivative(Instance *m, const char *call, const unsigned unknowns[], size_t n_unknowns,
                               const unsigned knowns[], size_t n_knowns, const double seed[], double sensitivity[]);
int fmu_do_step(Instance *m, const char *call, double t, double h);

int fmu_get_state(Instance *m, const char *call, void **state);
int fmu_set_state(Instance *m, const char *call, const void *state);
int fmu_free_state(Instance *m, void **state);
size_t fmu_serialized_size(void);
int fmu_serialize(Instance *m, const char *call, const void *state, unsigned char *bytes, size_t size);
int fmu_deserialize(Instance *m, const char *call, const unsigned char *bytes, size_t size, void **state);

int fmu_set_time(Instance *m, const char *call, double t);
int fmu_set_states(Instance *m, const char *call, const double x[], size_t nx);
int fmu_get_states(Instance *m, const char *call, double x[], size_t nx);
int fmu_get_derivatives(Instance *m, const char *call, double dx[], size_t nx);
int fmu_get_nominals(Instance *m, const char *call, double nominal[], size_t nx);
int fmu_no_event_indicators(Instance *m, const char *call, size_t ni);

#endif
