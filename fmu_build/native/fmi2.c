/* The FMI 2.0 co-simulation skeleton of the lvtorsion native FMU: the state machine, argument checks,
 * logging, lazy outputs and FMU states, written once; the equations are behind model.h.
 *
 * States and allowed calls follow the FMI 2.0 co-simulation state diagram (section 4.2.4 of the standard).
 * A call that is not allowed, a NULL pointer where the standard forbids one, a value reference that is not
 * the input, a non-finite input or a non-positive step returns fmi2Error, logs a message naming the call
 * (and the state), and moves the instance to the error state, where only diagnosis, FMU-state access,
 * reset and free remain allowed. No Python, no allocation outside the host's callbacks.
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
    ERROR_STATE = 1 << 5
} MachineState;

#define DIAGNOSIS (INITIALIZATION | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR_STATE)
#define ANY_STATE (INSTANTIATED | DIAGNOSIS)
#define LOG_CATEGORY "logStatusError" /* the one category of the modelDescription */

static const char *state_name(int s) {
    switch (s) {
    case INSTANTIATED: return "instantiated";
    case INITIALIZATION: return "initialization mode";
    case STEP_COMPLETE: return "step complete";
    case STEP_FAILED: return "step failed";
    case TERMINATED: return "terminated";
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
    int dirty; /* outputs must be recomputed (input or state changed since the last evaluation) */
    ModelState *model;
    double *y;
} Instance;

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
    if (fmuType != fmi2CoSimulation || !fmuGUID || strcmp(fmuGUID, MODEL_GUID_TEXT) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error,
                              LOG_CATEGORY, "fmi2Instantiate: wrong GUID or FMU type (co-simulation only)");
        return NULL;
    }
    m = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!m) return NULL;
    memset(m, 0, sizeof(Instance));
    m->callbacks = *functions;
    m->model = (ModelState *)allocate(m, model_state_size());
    m->y = (double *)allocate(m, (MODEL_N_OUTPUTS + 1) * sizeof(double));
    if (!m->model || !m->y) {
        if (m->model) functions->freeMemory(m->model);
        if (m->y) functions->freeMemory(m->y);
        functions->freeMemory(m);
        return NULL;
    }
    snprintf(m->name, sizeof m->name, "%s", instanceName ? instanceName : "");
    m->logging = loggingOn;
    m->state = INSTANTIATED;
    model_reset(m->model);
    m->dirty = 1;
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (!m) return;
    m->callbacks.freeMemory(m->model);
    m->callbacks.freeMemory(m->y);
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
    m->state = STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK(c, "fmi2Terminate", STEP_COMPLETE | STEP_FAILED)
    m->state = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    CHECK(c, "fmi2Reset", ANY_STATE)
    model_reset(m->model);
    m->state = INSTANTIATED;
    m->dirty = 1;
    return fmi2OK;
}

/* ---- variables: value reference 0 is the input, 1..MODEL_N_OUTPUTS the outputs ---- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    size_t i;
    CHECK(c, "fmi2GetReal", DIAGNOSIS)
    if (nvr > 0 && (!vr || !value)) return fail(m, "fmi2GetReal", "NULL array");
    for (i = 0; i < nvr; i++)
        if (vr[i] > MODEL_N_OUTPUTS) return fail(m, "fmi2GetReal", "unknown value reference");
    if (m->dirty) { /* outputs always belong to the current input and state */
        model_outputs(m->model, m->y);
        m->dirty = 0;
    }
    for (i = 0; i < nvr; i++) value[i] = vr[i] == 0 ? model_input(m->model) : m->y[vr[i] - 1];
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    size_t i;
    char detail[160];
    CHECK(c, "fmi2SetReal", INSTANTIATED | INITIALIZATION | STEP_COMPLETE)
    if (nvr > 0 && (!vr || !value)) return fail(m, "fmi2SetReal", "NULL array");
    for (i = 0; i < nvr; i++) { /* all or nothing: check every value before taking any */
        if (vr[i] != 0) {
            snprintf(detail, sizeof detail, "value reference %u is not an input; only %s (0) can be set",
                     (unsigned)vr[i], MODEL_INPUT_NAME);
            return fail(m, "fmi2SetReal", detail);
        }
        if (!isfinite(value[i])) {
            snprintf(detail, sizeof detail, "input %s = %g is not finite", MODEL_INPUT_NAME, value[i]);
            return fail(m, "fmi2SetReal", detail);
        }
    }
    if (nvr > 0) {
        model_set_input(m->model, value[nvr - 1]);
        m->dirty = 1;
    }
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
    m->dirty = 1;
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
    if (head.machine <= 0 || head.machine > ERROR_STATE || (head.machine & (head.machine - 1))) return 0;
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

/* Co-simulation exposes no states: the only derivatives are those of outputs with respect to the input,
 * dy/du = D, exact. */
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    size_t i;
    double du = 0.0;
    CHECK(c, "fmi2GetDirectionalDerivative", DIAGNOSIS)
    if ((nUnknown > 0 && (!vUnknown_ref || !dvUnknown)) || (nKnown > 0 && (!vKnown_ref || !dvKnown)))
        return fail(m, "fmi2GetDirectionalDerivative", "NULL array");
    for (i = 0; i < nKnown; i++) {
        if (vKnown_ref[i] != 0) return fail(m, "fmi2GetDirectionalDerivative", "a known must be the input (0)");
        du += dvKnown[i];
    }
    for (i = 0; i < nUnknown; i++)
        if (vUnknown_ref[i] < 1 || vUnknown_ref[i] > MODEL_N_OUTPUTS)
            return fail(m, "fmi2GetDirectionalDerivative", "an unknown must be an output");
    for (i = 0; i < nUnknown; i++) dvUnknown[i] = model_feedthrough(vUnknown_ref[i] - 1) * du;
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
    if (nvr > 0 && (!vr || !order || !value)) return fail(m, "fmi2SetRealInputDerivatives", "NULL array");
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 0) {
            snprintf(detail, sizeof detail, "value reference %u is not an input", (unsigned)vr[i]);
            return fail(m, "fmi2SetRealInputDerivatives", detail);
        }
        if (order[i] != 1)
            return fail(m, "fmi2SetRealInputDerivatives", "only the first derivative (order 1) is used");
        if (!isfinite(value[i])) return fail(m, "fmi2SetRealInputDerivatives", "the derivative is not finite");
    }
    if (nvr > 0) model_set_input_derivative(m->model, value[nvr - 1]);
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
    m->dirty = 1;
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
