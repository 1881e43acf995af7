/* The FMI 2.0 skeleton of the lvtorsion native FMU, Model Exchange and Co-Simulation: the state machine,
 * argument checks, logging, lazy outputs and FMU states, written once; the equations are behind model.h.
 *
 * States and allowed calls follow the FMI 2.0 state tables (sections 3.2.3 and 4.2.4 of the standard); the
 * two interfaces' states are disjoint, so one mask per call serves both, and a Model Exchange call on a
 * co-simulation instance (or the reverse) is refused as not allowed in its state. A call that is not
 * allowed, a NULL pointer where the standard forbids one, a value reference that cannot be set, a
 * non-finite value or a non-positive step returns fmi2Error, logs a message naming the call (and the
 * state), and moves the instance to the error state, where only diagnosis, FMU-state access, reset and
 * free remain allowed. No Python, no allocation outside the host's callbacks.
 *
 * Value references: inputs 0..NI-1, outputs NI..NI+NO-1, states NI+NO..NI+NO+NX-1, their derivatives after.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"

typedef enum {
    INSTANTIATED = 1 << 0,
    INITIALIZATION = 1 << 1,
    STEP_COMPLETE = 1 << 2,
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

#define FIRST_OUTPUT MODEL_N_INPUTS
#define FIRST_STATE (MODEL_N_INPUTS + MODEL_N_OUTPUTS)
#define FIRST_DERIVATIVE (FIRST_STATE + MODEL_N_STATES)
#define N_VARIABLES (FIRST_DERIVATIVE + MODEL_N_STATES)
#define LOG_CATEGORY "logStatusError" /* the one category of the modelDescription */

static const char *state_name(int s) {
    switch (s) {
    case INSTANTIATED: return "instantiated";
    case INITIALIZATION: return "initialization mode";
    case STEP_COMPLETE: return "step complete";
    case STEP_FAILED: return "step failed";
    case TERMINATED: return "terminated";
    case EVENT_MODE: return "event mode";
    case CONTINUOUS_TIME: return "continuous-time mode";
    default: return "error";
    }
}

/* An FMU state: the machine state, then the model's state block (aligned for doubles). */
typedef struct {
    int machine;
    double align;
} SnapshotHead;
#define SNAPSHOT_SIZE (sizeof(SnapshotHead) + model_state_size())
#define SNAPSHOT_MODEL(p) ((ModelState *)((char *)(p) + sizeof(SnapshotHead)))

/* A serialized state: this header, then the snapshot. Refused for another model, size or layout version. */
#define STATE_MAGIC "LVTSTATE"
#define STATE_VERSION 2u
typedef struct {
    char magic[8];
    unsigned int version;
    unsigned int size;
    char guid[40];
} StateHeader;

typedef struct {
    fmi2CallbackFunctions callbacks;
    char name[128];
    fmi2Boolean logging;
    int state;
    fmi2Type type;
    int dirty_y, dirty_dx; /* outputs, derivatives must be recomputed (input or state changed since) */
    ModelState *model;
    double *y, *dx;
} Instance;

static void changed(Instance *m) {
    m->dirty_y = 1;
    m->dirty_dx = 1;
}

/* Log through the host's logger, only as the host asked. The logger is printf-like, but hosts that cannot
 * take variadic arguments (fmpy, any ctypes host) print the message as given: so the message goes as the
 * format itself, with every '%' doubled, never as a format of our text with arguments. */
static void log_message(Instance *m, fmi2Status status, const char *format, ...) {
    char message[512], escaped[1024];
    size_t i, j = 0;
    va_list args;
    if (!m->callbacks.logger || !m->logging) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    for (i = 0; message[i] && j + 2 < sizeof escaped; i++) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    m->callbacks.logger(m->callbacks.componentEnvironment, m->name, status, LOG_CATEGORY, escaped);
}

/* fmi2Error for `call`, logged as "<call>: <detail>", and the instance enters the error state. */
static fmi2Status fail(Instance *m, const char *call, const char *detail) {
    log_message(m, fmi2Error, "%s: %s", call, detail);
    m->state = ERROR_STATE;
    return fmi2Error;
}

static int allowed(Instance *m, const char *call, int mask) {
    char detail[64];
    if (m->state & mask) return 1;
    snprintf(detail, sizeof detail, "not allowed in state %s", state_name(m->state));
    fail(m, call, detail);
    return 0;
}

#define CHECK(c, call, mask)                              \
    Instance *m = (Instance *)(c);                        \
    if (!m) return fmi2Error;                             \
    if (!allowed(m, call, mask)) return fmi2Error;

static void *allocate(Instance *m, size_t size) { return m->callbacks.allocateMemory(1, size); }

/* ---- FMI 2.0 common functions ---- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[]) {
    size_t i;
    char detail[160];
    CHECK(c, "fmi2SetDebugLogging", ANY_STATE)
    if (n > 0 && !categories) return fail(m, "fmi2SetDebugLogging", "categories is NULL");
    for (i = 0; i < n; i++) {
        if (!categories[i] || strcmp(categories[i], LOG_CATEGORY) != 0) {
            snprintf(detail, sizeof detail, "unknown log category %.64s (declared: " LOG_CATEGORY ")",
                     categories[i] ? categories[i] : "(NULL)");
            return fail(m, "fmi2SetDebugLogging", detail);
        }
    }
    m->logging = loggingOn; /* n == 0: every category; otherwise the one listed */
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *m;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if ((fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) || !fmuGUID ||
        strcmp(fmuGUID, MODEL_GUID_TEXT) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error,
                              LOG_CATEGORY, "fmi2Instantiate: wrong GUID or FMU type");
        return NULL;
    }
    m = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!m) return NULL;
    memset(m, 0, sizeof(Instance));
    m->callbacks = *functions;
    m->model = (ModelState *)allocate(m, model_state_size());
    m->y = (double *)allocate(m, (MODEL_N_OUTPUTS + 1) * sizeof(double));
    m->dx = (double *)allocate(m, (MODEL_N_STATES + 1) * sizeof(double));
    if (!m->model || !m->y || !m->dx) {
        if (m->model) functions->freeMemory(m->model);
        if (m->y) functions->freeMemory(m->y);
        if (m->dx) functions->freeMemory(m->dx);
        functions->freeMemory(m);
        return NULL;
    }
    snprintf(m->name, sizeof m->name, "%s", instanceName ? instanceName : "");
    m->logging = loggingOn;
    m->state = INSTANTIATED;
    m->type = fmuType;
    model_reset(m->model);
    changed(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (!m) return;
    m->callbacks.freeMemory(m->model);
    m->callbacks.freeMemory(m->y);
    m->callbacks.freeMemory(m->dx);
    m->callbacks.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    CHECK(c, "fmi2SetupExperiment", INSTANTIATED)
    (void)toleranceDefined;
    (void)tolerance;
    if (!isfinite(startTime)) return fail(m, "fmi2SetupExperiment", "start time is not finite");
    if (stopTimeDefined && !(stopTime >= startTime))
        return fail(m, "fmi2SetupExperiment", "stop time is before the start time");
    model_set_time(m->model, startTime);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK(c, "fmi2EnterInitializationMode", INSTANTIATED)
    m->state = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    CHECK(c, "fmi2ExitInitializationMode", INITIALIZATION)
    m->state = m->type == fmi2ModelExchange ? EVENT_MODE : STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK(c, "fmi2Terminate", RUNNING)
    m->state = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    CHECK(c, "fmi2Reset", ANY_STATE)
    model_reset(m->model);
    m->state = INSTANTIATED;
    changed(m);
    return fmi2OK;
}

/* ---- variables ---- */

/* Outputs and derivatives, recomputed only after the input or the state changed. */
static const double *outputs_of(Instance *m) {
    if (m->dirty_y) model_outputs(m->model, m->y);
    m->dirty_y = 0;
    return m->y;
}

static const double *derivatives_of(Instance *m) {
    if (m->dirty_dx) model_derivatives(m->model, m->dx);
    m->dirty_dx = 0;
    return m->dx;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    size_t i;
    CHECK(c, "fmi2GetReal", DIAGNOSIS)
    if (nvr > 0 && (!vr || !value)) return fail(m, "fmi2GetReal", "NULL array");
    for (i = 0; i < nvr; i++)
        if (vr[i] >= N_VARIABLES) return fail(m, "fmi2GetReal", "unknown value reference");
    for (i = 0; i < nvr; i++) {
        fmi2ValueReference r = vr[i];
        if (r < FIRST_OUTPUT) {
            value[i] = model_input(m->model, r);
        } else if (r < FIRST_STATE) {
            value[i] = outputs_of(m)[r - FIRST_OUTPUT];
        } else if (r < FIRST_DERIVATIVE) {
            value[i] = model_states(m->model)[r - FIRST_STATE];
        } else {
            value[i] = derivatives_of(m)[r - FIRST_DERIVATIVE];
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    size_t i;
    char detail[200];
    CHECK(c, "fmi2SetReal", SETTABLE)
    if (nvr > 0 && (!vr || !value)) return fail(m, "fmi2SetReal", "NULL array");
    for (i = 0; i < nvr; i++) { /* all or nothing: check every value before taking any */
        int state = vr[i] >= FIRST_STATE && vr[i] < FIRST_DERIVATIVE;
        if (state && !(m->state & (INSTANTIATED | INITIALIZATION))) {
            snprintf(detail, sizeof detail, "state value reference %u: initial states are set before or during "
                     "initialization (fmi2SetContinuousStates in continuous-time mode)", (unsigned)vr[i]);
            return fail(m, "fmi2SetReal", detail);
        }
        if (vr[i] >= MODEL_N_INPUTS && !state) {
            snprintf(detail, sizeof detail, "value reference %u is not an input; inputs are 0..%u",
                     (unsigned)vr[i], MODEL_N_INPUTS - 1);
            return fail(m, "fmi2SetReal", detail);
        }
        if (!isfinite(value[i])) {
            snprintf(detail, sizeof detail, "value reference %u = %g is not finite", (unsigned)vr[i], value[i]);
            return fail(m, "fmi2SetReal", detail);
        }
    }
    for (i = 0; i < nvr; i++) {
        if (vr[i] < MODEL_N_INPUTS)
            model_set_input(m->model, vr[i], value[i]);
        else
            model_states(m->model)[vr[i] - FIRST_STATE] = value[i];
    }
    if (nvr > 0) changed(m);
    return fmi2OK;
}

static fmi2Status no_variables(fmi2Component c, const char *call, size_t nvr) {
    CHECK(c, call, ANY_STATE)
    if (nvr) return fail(m, call, "this FMU has Real variables only");
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2GetInteger", nvr);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2GetBoolean", nvr);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2GetString", nvr);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2SetInteger", nvr);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2SetBoolean", nvr);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)vr; (void)value;
    return no_variables(c, "fmi2SetString", nvr);
}

/* ---- FMU state ---- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    void *copy;
    CHECK(c, "fmi2GetFMUstate", ANY_STATE)
    if (!FMUstate) return fail(m, "fmi2GetFMUstate", "NULL pointer");
    copy = *FMUstate ? *FMUstate : allocate(m, SNAPSHOT_SIZE);
    if (!copy) return fail(m, "fmi2GetFMUstate", "out of memory");
    ((SnapshotHead *)copy)->machine = m->state;
    memcpy(SNAPSHOT_MODEL(copy), m->model, model_state_size());
    *FMUstate = copy;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    CHECK(c, "fmi2SetFMUstate", ANY_STATE)
    if (!FMUstate) return fail(m, "fmi2SetFMUstate", "no state");
    m->state = ((const SnapshotHead *)FMUstate)->machine;
    memcpy(m->model, SNAPSHOT_MODEL(FMUstate), model_state_size());
    changed(m);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    CHECK(c, "fmi2FreeFMUstate", ANY_STATE)
    if (FMUstate && *FMUstate) {
        m->callbacks.freeMemory(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    CHECK(c, "fmi2SerializedFMUstateSize", ANY_STATE)
    if (!FMUstate || !size) return fail(m, "fmi2SerializedFMUstateSize", "NULL pointer");
    *size = sizeof(StateHeader) + SNAPSHOT_SIZE;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    StateHeader header;
    CHECK(c, "fmi2SerializeFMUstate", ANY_STATE)
    if (!FMUstate || !serializedState) return fail(m, "fmi2SerializeFMUstate", "NULL pointer");
    if (size != sizeof(StateHeader) + SNAPSHOT_SIZE) return fail(m, "fmi2SerializeFMUstate", "wrong size");
    memset(&header, 0, sizeof header);
    memcpy(header.magic, STATE_MAGIC, sizeof header.magic);
    header.version = STATE_VERSION;
    header.size = (unsigned int)SNAPSHOT_SIZE;
    snprintf(header.guid, sizeof header.guid, "%s", MODEL_GUID_TEXT);
    memcpy(serializedState, &header, sizeof header);
    memcpy(serializedState + sizeof header, FMUstate, SNAPSHOT_SIZE);
    return fmi2OK;
}

/* A snapshot from outside: one valid machine state and a model block of finite doubles. */
static int plausible(const char *snapshot) {
    SnapshotHead head;
    size_t k, n = model_state_size() / sizeof(double);
    double v;
    memcpy(&head, snapshot, sizeof head);
    if (head.machine <= 0 || head.machine > LAST_STATE || (head.machine & (head.machine - 1))) return 0;
    for (k = 0; k < n; k++) {
        memcpy(&v, snapshot + sizeof(SnapshotHead) + k * sizeof(double), sizeof v);
        if (!isfinite(v)) return 0;
    }
    return 1;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    StateHeader header;
    void *copy;
    CHECK(c, "fmi2DeSerializeFMUstate", ANY_STATE)
    if (!serializedState || !FMUstate) return fail(m, "fmi2DeSerializeFMUstate", "NULL pointer");
    if (size != sizeof(StateHeader) + SNAPSHOT_SIZE)
        return fail(m, "fmi2DeSerializeFMUstate", "the state belongs to another model (GUID, size or version differ)");
    memcpy(&header, serializedState, sizeof header);
    if (memcmp(header.magic, STATE_MAGIC, sizeof header.magic) != 0 || header.version != STATE_VERSION ||
        header.size != SNAPSHOT_SIZE || strncmp(header.guid, MODEL_GUID_TEXT, sizeof header.guid) != 0)
        return fail(m, "fmi2DeSerializeFMUstate", "the state belongs to another model (GUID, size or version differ)");
    if (!plausible(serializedState + sizeof header))
        return fail(m, "fmi2DeSerializeFMUstate", "the state is corrupt (machine state or values)");
    copy = *FMUstate ? *FMUstate : allocate(m, SNAPSHOT_SIZE);
    if (!copy) return fail(m, "fmi2DeSerializeFMUstate", "out of memory");
    memcpy(copy, serializedState + sizeof header, SNAPSHOT_SIZE);
    *FMUstate = copy;
    return fmi2OK;
}

/* The model is linear: the derivative of (x', y) along a seed of (x, u) is the linear map applied to the
 * seed, exact. Knowns are inputs and states, unknowns outputs and state derivatives. */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    size_t i;
    double *seed, *dx, *dy;
    const char *call = "fmi2GetDirectionalDerivative";
    CHECK(c, call, DIAGNOSIS)
    if ((nUnknown > 0 && (!vUnknown_ref || !dvUnknown)) || (nKnown > 0 && (!vKnown_ref || !dvKnown)))
        return fail(m, call, "NULL array");
    for (i = 0; i < nKnown; i++) {
        if (vKnown_ref[i] >= FIRST_OUTPUT && (vKnown_ref[i] < FIRST_STATE || vKnown_ref[i] >= FIRST_DERIVATIVE))
            return fail(m, call, "a known must be an input or a state");
        if (!isfinite(dvKnown[i])) return fail(m, call, "a seed is not finite");
    }
    for (i = 0; i < nUnknown; i++)
        if (vUnknown_ref[i] < FIRST_OUTPUT || (vUnknown_ref[i] >= FIRST_STATE && vUnknown_ref[i] < FIRST_DERIVATIVE) ||
            vUnknown_ref[i] >= N_VARIABLES)
            return fail(m, call, "an unknown must be an output or a state derivative");
    /* one block: the seed [x; u], then x' and y */
    seed = (double *)allocate(m, (2 * MODEL_N_STATES + MODEL_N_INPUTS + MODEL_N_OUTPUTS + 1) * sizeof(double));
    if (!seed) return fail(m, call, "out of memory");
    memset(seed, 0, (MODEL_N_STATES + MODEL_N_INPUTS) * sizeof(double));
    dx = seed + MODEL_N_STATES + MODEL_N_INPUTS;
    dy = dx + MODEL_N_STATES;
    for (i = 0; i < nKnown; i++) {
        fmi2ValueReference r = vKnown_ref[i];
        seed[r < FIRST_OUTPUT ? MODEL_N_STATES + r : r - FIRST_STATE] += dvKnown[i];
    }
    model_linear(seed, seed + MODEL_N_STATES, dx, dy);
    for (i = 0; i < nUnknown; i++) {
        fmi2ValueReference r = vUnknown_ref[i];
        dvUnknown[i] = r < FIRST_STATE ? dy[r - FIRST_OUTPUT] : dx[r - FIRST_DERIVATIVE];
    }
    m->callbacks.freeMemory(seed);
    return fmi2OK;
}

/* ---- FMI 2.0 co-simulation ---- */

/* First-order hold: the input's derivative over the next step (canInterpolateInputs). fmi2SetReal of the
 * input resets it to 0, so a host that sets values only gets a zero-order hold. */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    size_t i;
    char detail[160];
    CHECK(c, "fmi2SetRealInputDerivatives", INSTANTIATED | INITIALIZATION | STEP_COMPLETE)
    if (m->type != fmi2CoSimulation)
        return fail(m, "fmi2SetRealInputDerivatives", "input derivatives are for co-simulation");
    if (nvr > 0 && (!vr || !order || !value)) return fail(m, "fmi2SetRealInputDerivatives", "NULL array");
    for (i = 0; i < nvr; i++) {
        if (vr[i] >= MODEL_N_INPUTS) {
            snprintf(detail, sizeof detail, "value reference %u is not an input", (unsigned)vr[i]);
            return fail(m, "fmi2SetRealInputDerivatives", detail);
        }
        if (order[i] != 1)
            return fail(m, "fmi2SetRealInputDerivatives", "only the first derivative (order 1) is used");
        if (!isfinite(value[i])) return fail(m, "fmi2SetRealInputDerivatives", "the derivative is not finite");
    }
    for (i = 0; i < nvr; i++) model_set_input_derivative(m->model, vr[i], value[i]);
    return fmi2OK;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    CHECK(c, "fmi2GetRealOutputDerivatives", STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR_STATE)
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail(m, "fmi2GetRealOutputDerivatives", "output derivatives are not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    char detail[160];
    CHECK(c, "fmi2DoStep", STEP_COMPLETE)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!isfinite(communicationStepSize) || communicationStepSize <= 0.0 || !isfinite(currentCommunicationPoint)) {
        snprintf(detail, sizeof detail, "communication step %g s at t = %g s must be finite and > 0",
                 communicationStepSize, currentCommunicationPoint);
        return fail(m, "fmi2DoStep", detail);
    }
    model_step(m->model, communicationStepSize);
    model_set_time(m->model, currentCommunicationPoint + communicationStepSize);
    changed(m);
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    CHECK(c, "fmi2CancelStep", STEP_COMPLETE)
    return fail(m, "fmi2CancelStep", "steps are synchronous: nothing to cancel");
}

#define STATUS_STATES (STEP_COMPLETE | STEP_FAILED | TERMINATED)

/* Steps are synchronous: there is no pending status to report (fmi2Discard, as the standard says). */
static fmi2Status no_status(fmi2Component c, const char *call) {
    CHECK(c, call, STATUS_STATES)
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    CHECK(c, "fmi2GetRealStatus", STATUS_STATES)
    if (!value) return fail(m, "fmi2GetRealStatus", "NULL pointer");
    if (s == fmi2LastSuccessfulTime) {
        *value = model_time(m->model);
        return fmi2OK;
    }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return no_status(c, "fmi2GetStringStatus");
}

/* ---- FMI 2.0 Model Exchange: no events, no event indicators; the states are the model's ---- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    CHECK(c, "fmi2EnterEventMode", EVENT_MODE | CONTINUOUS_TIME)
    m->state = EVENT_MODE;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    CHECK(c, "fmi2NewDiscreteStates", EVENT_MODE)
    if (!info) return fail(m, "fmi2NewDiscreteStates", "NULL pointer");
    memset(info, 0, sizeof *info); /* nothing discrete: no new states, no time events */
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    CHECK(c, "fmi2EnterContinuousTimeMode", EVENT_MODE)
    m->state = CONTINUOUS_TIME;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    CHECK(c, "fmi2CompletedIntegratorStep", CONTINUOUS_TIME)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!enterEventMode || !terminateSimulation) return fail(m, "fmi2CompletedIntegratorStep", "NULL pointer");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    CHECK(c, "fmi2SetTime", EVENT_MODE | CONTINUOUS_TIME)
    if (!isfinite(time)) return fail(m, "fmi2SetTime", "time is not finite");
    model_set_time(m->model, time); /* the model is time invariant: nothing else changes */
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    size_t i;
    CHECK(c, "fmi2SetContinuousStates", CONTINUOUS_TIME)
    if (nx != MODEL_N_STATES) return fail(m, "fmi2SetContinuousStates", "wrong number of states");
    if (nx > 0 && !x) return fail(m, "fmi2SetContinuousStates", "NULL array");
    for (i = 0; i < nx; i++)
        if (!isfinite(x[i])) return fail(m, "fmi2SetContinuousStates", "a state is not finite");
    memcpy(model_states(m->model), x, nx * sizeof(double));
    changed(m);
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    CHECK(c, "fmi2GetDerivatives", ME_EVALUATION)
    if (nx != MODEL_N_STATES) return fail(m, "fmi2GetDerivatives", "wrong number of states");
    if (nx > 0 && !derivatives) return fail(m, "fmi2GetDerivatives", "NULL array");
    memcpy(derivatives, derivatives_of(m), nx * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    CHECK(c, "fmi2GetEventIndicators", INITIALIZATION | ME_EVALUATION)
    (void)eventIndicators;
    if (ni != 0) return fail(m, "fmi2GetEventIndicators", "this FMU has no event indicators");
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    CHECK(c, "fmi2GetContinuousStates", INITIALIZATION | ME_EVALUATION)
    if (nx != MODEL_N_STATES) return fail(m, "fmi2GetContinuousStates", "wrong number of states");
    if (nx > 0 && !x) return fail(m, "fmi2GetContinuousStates", "NULL array");
    memcpy(x, model_states(m->model), nx * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    size_t i;
    CHECK(c, "fmi2GetNominalsOfContinuousStates", INSTANTIATED | ME_EVALUATION)
    if (nx != MODEL_N_STATES) return fail(m, "fmi2GetNominalsOfContinuousStates", "wrong number of states");
    if (nx > 0 && !x_nominal) return fail(m, "fmi2GetNominalsOfContinuousStates", "NULL array");
    for (i = 0; i < nx; i++) x_nominal[i] = 1.0;
    return fmi2OK;
}
