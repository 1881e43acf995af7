/* lvtorsion native FMI 2.0 co-simulation FMU: a linear state-space torsion model stepped exactly.
 *
 * Written for lvtorsion; the model itself (modal decomposition, output matrices) is in the generated
 * header lvtorsion_model.h. Each fmi2DoStep advances by the exact zero-order-hold discretization for the
 * step it is given (any h > 0): rigid-body double integrators in closed form, the other states in the
 * eigenbasis of A, z <- exp(lambda h) z + (exp(lambda h) - 1) / lambda * g u, with complex numbers kept as
 * separate real and imaginary arrays. No Python, no allocation outside the host's callbacks.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "lvtorsion_model.h"

#define STEP_TOLERANCE 1e-12 /* relative: steps closer than this reuse the cached factors */

/* The FMI 2.0 co-simulation states (section 4.2.4 of the standard); a mask of them says where a call is
 * allowed. Every fmi2Error moves the instance to ERROR, where only diagnosis, state access, reset and free
 * remain allowed. */
typedef enum {
    INSTANTIATED = 1 << 0,
    INITIALIZATION = 1 << 1,
    STEP_COMPLETE = 1 << 2,
    STEP_FAILED = 1 << 3,
    TERMINATED = 1 << 4,
    ERROR_STATE = 1 << 5
} ModelState;

#define DIAGNOSIS (INITIALIZATION | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR_STATE)
#define ANY_STATE (INSTANTIATED | DIAGNOSIS)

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

typedef struct {
    double time;
    double u;
    double y[N_OUTPUTS];
    double rigid[2 * N_RIGID_PAIRS + 1]; /* position, velocity per pair (+1: never zero-sized) */
    double z_re[N_MODAL + 1];
    double z_im[N_MODAL + 1];
} State;

/* A serialized state: this header, then the State. Refused for another model, size or layout version. */
#define STATE_MAGIC "LVTSTATE"
#define STATE_VERSION 1u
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
    fmi2Boolean log_errors; /* the one category, logStatusError */
    int state;
    int dirty; /* outputs must be recomputed (input or state changed since the last evaluation) */
    State s;
    double cached_h;
    double e_re[N_MODAL + 1], e_im[N_MODAL + 1]; /* exp(lambda h) */
    double w_re[N_MODAL + 1], w_im[N_MODAL + 1]; /* (exp(lambda h) - 1) / lambda * g */
} Instance;

/* Log through the host's logger, only as the host asked. The logger is printf-like, but hosts that cannot
 * take variadic arguments (fmpy, any ctypes host) print the message as given: so the message goes as the
 * format itself, with every '%' doubled, never as a format of our text with arguments. */
static void log_message(Instance *m, fmi2Status status, const char *format, ...) {
    char message[512], escaped[1024];
    size_t i, j = 0;
    va_list args;
    if (!m->callbacks.logger || !m->logging || !m->log_errors) return;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    for (i = 0; message[i] && j + 2 < sizeof escaped; i++) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    m->callbacks.logger(m->callbacks.componentEnvironment, m->name, status, "logStatusError", escaped);
}

/* fmi2Error, logged, and the instance enters the error state. */
static fmi2Status fail(Instance *m, const char *format, const char *call, const char *detail) {
    log_message(m, fmi2Error, format, call, detail);
    m->state = ERROR_STATE;
    return fmi2Error;
}

/* Is `call` allowed in the instance's state? Otherwise fmi2Error with a message naming both. */
static int allowed(Instance *m, const char *call, int mask) {
    if (m->state & mask) return 1;
    fail(m, "%s is not allowed in state %s", call, state_name(m->state));
    return 0;
}

#define CHECK(c, call, mask)                              \
    Instance *m = (Instance *)(c);                        \
    if (!m) return fmi2Error;                             \
    if (!allowed(m, call, mask)) return fmi2Error;

static void compute_outputs(Instance *m) {
    int i, k;
    for (i = 0; i < N_OUTPUTS; i++) {
        double y = D_FEEDTHROUGH[i] * m->s.u;
        for (k = 0; k < N_MODAL; k++) {
            y += CV_RE[i][k] * m->s.z_re[k] - CV_IM[i][k] * m->s.z_im[k];
        }
        for (k = 0; k < N_RIGID_PAIRS; k++) {
            y += C_RIGID_POS[i][k] * m->s.rigid[2 * k] + C_RIGID_VEL[i][k] * m->s.rigid[2 * k + 1];
        }
        m->s.y[i] = y;
    }
    m->dirty = 0;
}

static void step_factors(Instance *m, double h) {
    int k;
    if (m->cached_h > 0.0 && fabs(h - m->cached_h) <= STEP_TOLERANCE * m->cached_h) return;
    for (k = 0; k < N_MODAL; k++) {
        double a = LAMBDA_RE[k] * h, b = LAMBDA_IM[k] * h;
        double mag = exp(a), e_re = mag * cos(b), e_im = mag * sin(b);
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
        m->e_re[k] = e_re;
        m->e_im[k] = e_im;
        m->w_re[k] = f_re * G_RE[k] - f_im * G_IM[k];
        m->w_im[k] = f_re * G_IM[k] + f_im * G_RE[k];
    }
    m->cached_h = h;
}

/* ---- FMI 2.0 common functions ---- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[]) {
    size_t i;
    CHECK(c, "fmi2SetDebugLogging", ANY_STATE)
    if (n > 0 && !categories) return fail(m, "%s: %s", "fmi2SetDebugLogging", "categories is NULL");
    for (i = 0; i < n; i++) {
        if (!categories[i] || strcmp(categories[i], "logStatusError") != 0)
            return fail(m, "%s: unknown log category %s (declared: logStatusError)", "fmi2SetDebugLogging",
                        categories[i] ? categories[i] : "(NULL)");
    }
    m->logging = loggingOn;
    m->log_errors = fmi2True; /* n == 0: loggingOn applies to every category; otherwise to the one listed */
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *m;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (fmuType != fmi2CoSimulation || !fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error,
                              "logStatusError", "fmi2Instantiate: wrong GUID or FMU type (co-simulation only)");
        return NULL;
    }
    m = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!m) return NULL;
    memset(m, 0, sizeof(Instance));
    m->callbacks = *functions;
    snprintf(m->name, sizeof m->name, "%s", instanceName ? instanceName : "");
    m->logging = loggingOn;
    m->log_errors = fmi2True;
    m->state = INSTANTIATED;
    compute_outputs(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (m) m->callbacks.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    CHECK(c, "fmi2SetupExperiment", INSTANTIATED)
    (void)toleranceDefined;
    (void)tolerance;
    if (!isfinite(startTime)) return fail(m, "%s: %s", "fmi2SetupExperiment", "start time is not finite");
    if (stopTimeDefined && !(stopTime >= startTime))
        return fail(m, "%s: %s", "fmi2SetupExperiment", "stop time is before the start time");
    m->s.time = startTime;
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
    m->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK(c, "fmi2Terminate", STEP_COMPLETE | STEP_FAILED)
    m->state = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    CHECK(c, "fmi2Reset", ANY_STATE)
    memset(&m->s, 0, sizeof(State));
    m->cached_h = 0.0;
    m->state = INSTANTIATED;
    compute_outputs(m);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    size_t i;
    CHECK(c, "fmi2GetReal", DIAGNOSIS)
    if (nvr > 0 && (!vr || !value)) return fail(m, "%s: %s", "fmi2GetReal", "NULL array");
    if (m->dirty) compute_outputs(m); /* outputs always belong to the current input and state */
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 0) value[i] = m->s.u;
        else if (vr[i] <= N_OUTPUTS) value[i] = m->s.y[vr[i] - 1];
        else return fail(m, "%s: %s", "fmi2GetReal", "unknown value reference");
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    size_t i;
    CHECK(c, "fmi2SetReal", INSTANTIATED | INITIALIZATION | STEP_COMPLETE)
    if (nvr > 0 && (!vr || !value)) return fail(m, "%s: %s", "fmi2SetReal", "NULL array");
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 0)
            return fail(m, "%s: %s", "fmi2SetReal", "only the input (value reference 0) can be set");
        if (!isfinite(value[i])) {
            log_message(m, fmi2Error, "fmi2SetReal: input %s = %g is not finite", INPUT_NAME, value[i]);
            m->state = ERROR_STATE;
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) m->s.u = value[i];
    m->dirty = 1;
    return fmi2OK;
}

static fmi2Status no_variables(fmi2Component c, const char *call, size_t nvr) {
    CHECK(c, call, ANY_STATE)
    if (nvr) return fail(m, "%s: %s", call, "this FMU has Real variables only");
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

/* ---- FMU state: the State struct together with the machine state ---- */

typedef struct {
    State s;
    int state;
} Snapshot;

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Snapshot *copy;
    CHECK(c, "fmi2GetFMUstate", ANY_STATE)
    if (!FMUstate) return fail(m, "%s: %s", "fmi2GetFMUstate", "NULL pointer");
    copy = (Snapshot *)(*FMUstate ? *FMUstate : m->callbacks.allocateMemory(1, sizeof(Snapshot)));
    if (!copy) return fail(m, "%s: %s", "fmi2GetFMUstate", "out of memory");
    copy->s = m->s;
    copy->state = m->state;
    *FMUstate = copy;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    const Snapshot *snap = (const Snapshot *)FMUstate;
    CHECK(c, "fmi2SetFMUstate", ANY_STATE)
    if (!snap) return fail(m, "%s: %s", "fmi2SetFMUstate", "no state");
    m->s = snap->s;
    m->state = snap->state;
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
    if (!FMUstate || !size) return fail(m, "%s: %s", "fmi2SerializedFMUstateSize", "NULL pointer");
    *size = sizeof(StateHeader) + sizeof(Snapshot);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    StateHeader header;
    CHECK(c, "fmi2SerializeFMUstate", ANY_STATE)
    if (!FMUstate || !serializedState) return fail(m, "%s: %s", "fmi2SerializeFMUstate", "NULL pointer");
    if (size != sizeof(StateHeader) + sizeof(Snapshot)) return fail(m, "%s: %s", "fmi2SerializeFMUstate", "wrong size");
    memset(&header, 0, sizeof header);
    memcpy(header.magic, STATE_MAGIC, sizeof header.magic);
    header.version = STATE_VERSION;
    header.size = (unsigned int)sizeof(Snapshot);
    snprintf(header.guid, sizeof header.guid, "%s", MODEL_GUID);
    memcpy(serializedState, &header, sizeof header);
    memcpy(serializedState + sizeof header, FMUstate, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    StateHeader header;
    CHECK(c, "fmi2DeSerializeFMUstate", ANY_STATE)
    if (!serializedState || !FMUstate) return fail(m, "%s: %s", "fmi2DeSerializeFMUstate", "NULL pointer");
    if (size != sizeof(StateHeader) + sizeof(Snapshot)) return fail(m, "%s: %s", "fmi2DeSerializeFMUstate", "wrong size");
    memcpy(&header, serializedState, sizeof header);
    if (memcmp(header.magic, STATE_MAGIC, sizeof header.magic) != 0 || header.version != STATE_VERSION ||
        header.size != sizeof(Snapshot) || strncmp(header.guid, MODEL_GUID, sizeof header.guid) != 0)
        return fail(m, "%s: %s", "fmi2DeSerializeFMUstate", "the serialized state belongs to another model");
    if (!*FMUstate) *FMUstate = m->callbacks.allocateMemory(1, sizeof(Snapshot));
    if (!*FMUstate) return fail(m, "%s: %s", "fmi2DeSerializeFMUstate", "out of memory");
    memcpy(*FMUstate, serializedState + sizeof header, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    CHECK(c, "fmi2GetDirectionalDerivative", DIAGNOSIS)
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return fail(m, "%s: %s", "fmi2GetDirectionalDerivative", "not provided");
}

/* ---- FMI 2.0 co-simulation ---- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    CHECK(c, "fmi2SetRealInputDerivatives", INSTANTIATED | INITIALIZATION | STEP_COMPLETE)
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail(m, "%s: %s", "fmi2SetRealInputDerivatives", "input derivatives are not used (zero-order hold)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    CHECK(c, "fmi2GetRealOutputDerivatives", STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR_STATE)
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail(m, "%s: %s", "fmi2GetRealOutputDerivatives", "output derivatives are not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    double h = communicationStepSize;
    int k;
    CHECK(c, "fmi2DoStep", STEP_COMPLETE)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!isfinite(h) || h <= 0.0 || !isfinite(currentCommunicationPoint)) {
        log_message(m, fmi2Error, "communication step %g s at t = %g s must be finite and > 0: step rejected", h,
                    currentCommunicationPoint);
        m->state = ERROR_STATE;
        return fmi2Error;
    }
    step_factors(m, h);
    for (k = 0; k < N_MODAL; k++) {
        double re = m->e_re[k] * m->s.z_re[k] - m->e_im[k] * m->s.z_im[k] + m->w_re[k] * m->s.u;
        double im = m->e_re[k] * m->s.z_im[k] + m->e_im[k] * m->s.z_re[k] + m->w_im[k] * m->s.u;
        m->s.z_re[k] = re;
        m->s.z_im[k] = im;
    }
    for (k = 0; k < N_RIGID_PAIRS; k++) { /* x_pos' = rate x_vel, x_vel' = gain u */
        double *x = &m->s.rigid[2 * k];
        x[0] += RIGID_RATE[k] * h * (x[1] + 0.5 * RIGID_GAIN[k] * m->s.u * h);
        x[1] += RIGID_GAIN[k] * m->s.u * h;
    }
    m->s.time = currentCommunicationPoint + h;
    m->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    CHECK(c, "fmi2CancelStep", STEP_COMPLETE)
    return fail(m, "%s: %s", "fmi2CancelStep", "steps are synchronous: nothing to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    CHECK(c, "fmi2GetStatus", STEP_COMPLETE | STEP_FAILED | TERMINATED)
    (void)s; (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    CHECK(c, "fmi2GetRealStatus", STEP_COMPLETE | STEP_FAILED | TERMINATED)
    if (!value) return fail(m, "%s: %s", "fmi2GetRealStatus", "NULL pointer");
    if (s == fmi2LastSuccessfulTime) {
        *value = m->s.time;
        return fmi2OK;
    }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    CHECK(c, "fmi2GetIntegerStatus", STEP_COMPLETE | STEP_FAILED | TERMINATED)
    (void)s; (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    CHECK(c, "fmi2GetBooleanStatus", STEP_COMPLETE | STEP_FAILED | TERMINATED)
    (void)s; (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    CHECK(c, "fmi2GetStringStatus", STEP_COMPLETE | STEP_FAILED | TERMINATED)
    (void)s; (void)value;
    return fmi2Discard;
}
