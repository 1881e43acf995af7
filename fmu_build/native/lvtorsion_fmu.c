/* lvtorsion native FMI 2.0 co-simulation FMU: a linear state-space torsion model stepped exactly.
 *
 * Written for lvtorsion; the model itself (modal decomposition, output matrices) is in the generated
 * header lvtorsion_model.h. Each fmi2DoStep advances by the exact zero-order-hold discretization for the
 * step it is given (any h > 0): rigid-body double integrators in closed form, the other states in the
 * eigenbasis of A, z <- exp(lambda h) z + (exp(lambda h) - 1) / lambda * g u, with complex numbers kept as
 * separate real and imaginary arrays. No Python, no allocation outside the host's callbacks.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "lvtorsion_model.h"

#define STEP_TOLERANCE 1e-12 /* relative: steps closer than this reuse the cached factors */

typedef struct {
    double time;
    double u;
    double y[N_OUTPUTS];
    double rigid[2 * N_RIGID_PAIRS + 1]; /* position, velocity per pair (+1: never zero-sized) */
    double z_re[N_MODAL + 1];
    double z_im[N_MODAL + 1];
} State;

typedef struct {
    fmi2CallbackFunctions callbacks;
    char name[128];
    fmi2Boolean logging;
    State s;
    double cached_h;
    double e_re[N_MODAL + 1], e_im[N_MODAL + 1]; /* exp(lambda h) */
    double w_re[N_MODAL + 1], w_im[N_MODAL + 1]; /* (exp(lambda h) - 1) / lambda * g */
} Instance;

static void log_error(Instance *m, const char *message) {
    if (m->callbacks.logger) {
        m->callbacks.logger(m->callbacks.componentEnvironment, m->name, fmi2Error, "logStatusError", message);
    }
}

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
    (void)n;
    (void)categories;
    ((Instance *)c)->logging = loggingOn;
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
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                              "fmi2Instantiate: wrong GUID or FMU type (co-simulation only)");
        return NULL;
    }
    m = (Instance *)functions->allocateMemory(1, sizeof(Instance));
    if (!m) return NULL;
    memset(m, 0, sizeof(Instance));
    m->callbacks = *functions;
    snprintf(m->name, sizeof m->name, "%s", instanceName ? instanceName : "");
    m->logging = loggingOn;
    compute_outputs(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (m) m->callbacks.freeMemory(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    ((Instance *)c)->s.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    compute_outputs((Instance *)c);
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *m = (Instance *)c;
    memset(&m->s, 0, sizeof(State));
    m->cached_h = 0.0;
    compute_outputs(m);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 0) value[i] = m->s.u;
        else if (vr[i] <= N_OUTPUTS) value[i] = m->s.y[vr[i] - 1];
        else { log_error(m, "fmi2GetReal: unknown value reference"); return fmi2Error; }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t i;
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 0) { log_error(m, "fmi2SetReal: only the input (value reference 0) can be set"); return fmi2Error; }
        m->s.u = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    (void)vr; (void)value;
    if (nvr) { log_error((Instance *)c, "no Integer variables"); return fmi2Error; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    (void)vr; (void)value;
    if (nvr) { log_error((Instance *)c, "no Boolean variables"); return fmi2Error; }
    return fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    (void)vr; (void)value;
    if (nvr) { log_error((Instance *)c, "no String variables"); return fmi2Error; }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
    (void)vr; (void)value;
    if (nvr) { log_error((Instance *)c, "no Integer variables"); return fmi2Error; }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
    (void)vr; (void)value;
    if (nvr) { log_error((Instance *)c, "no Boolean variables"); return fmi2Error; }
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    (void)vr; (void)value;
    if (nvr) { log_error((Instance *)c, "no String variables"); return fmi2Error; }
    return fmi2OK;
}

/* ---- FMU state: the whole State struct ---- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *m = (Instance *)c;
    State *copy = (State *)(*FMUstate ? *FMUstate : m->callbacks.allocateMemory(1, sizeof(State)));
    if (!copy) { log_error(m, "fmi2GetFMUstate: out of memory"); return fmi2Error; }
    *copy = m->s;
    *FMUstate = copy;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Instance *m = (Instance *)c;
    if (!FMUstate) { log_error(m, "fmi2SetFMUstate: no state"); return fmi2Error; }
    m->s = *(State *)FMUstate;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *m = (Instance *)c;
    if (FMUstate && *FMUstate) { m->callbacks.freeMemory(*FMUstate); *FMUstate = NULL; }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    (void)c; (void)FMUstate;
    *size = sizeof(State);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    if (size != sizeof(State)) { log_error((Instance *)c, "fmi2SerializeFMUstate: wrong size"); return fmi2Error; }
    memcpy(serializedState, FMUstate, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *m = (Instance *)c;
    if (size != sizeof(State)) { log_error(m, "fmi2DeSerializeFMUstate: wrong size"); return fmi2Error; }
    if (!*FMUstate) *FMUstate = m->callbacks.allocateMemory(1, sizeof(State));
    if (!*FMUstate) { log_error(m, "fmi2DeSerializeFMUstate: out of memory"); return fmi2Error; }
    memcpy(*FMUstate, serializedState, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    log_error((Instance *)c, "fmi2GetDirectionalDerivative is not provided");
    return fmi2Error;
}

/* ---- FMI 2.0 co-simulation ---- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    log_error((Instance *)c, "input derivatives are not used (zero-order hold)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    log_error((Instance *)c, "output derivatives are not provided");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *m = (Instance *)c;
    double h = communicationStepSize, u = m->s.u;
    char message[200];
    int k;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!isfinite(u)) {
        snprintf(message, sizeof message, "input %s = %g at t = %g s is not finite: step rejected", INPUT_NAME, u,
                 currentCommunicationPoint);
        log_error(m, message);
        return fmi2Error;
    }
    if (!isfinite(h) || h <= 0.0) {
        snprintf(message, sizeof message,
                 "communication step %g s at t = %g s must be finite and > 0: step rejected", h,
                 currentCommunicationPoint);
        log_error(m, message);
        return fmi2Error;
    }
    step_factors(m, h);
    for (k = 0; k < N_MODAL; k++) {
        double re = m->e_re[k] * m->s.z_re[k] - m->e_im[k] * m->s.z_im[k] + m->w_re[k] * u;
        double im = m->e_re[k] * m->s.z_im[k] + m->e_im[k] * m->s.z_re[k] + m->w_im[k] * u;
        m->s.z_re[k] = re;
        m->s.z_im[k] = im;
    }
    for (k = 0; k < N_RIGID_PAIRS; k++) { /* x_pos' = rate x_vel, x_vel' = gain u */
        double *x = &m->s.rigid[2 * k];
        x[0] += RIGID_RATE[k] * h * (x[1] + 0.5 * RIGID_GAIN[k] * u * h);
        x[1] += RIGID_GAIN[k] * u * h;
    }
    m->s.time = currentCommunicationPoint + h;
    compute_outputs(m);
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *m = (Instance *)c;
    if (s == fmi2LastSuccessfulTime) { *value = m->s.time; return fmi2OK; }
    return fmi2Discard;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)c; (void)s; (void)value;
    return fmi2Discard;
}
