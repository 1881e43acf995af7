/* The FMI 2.0 entry points of the lvtorsion native FMU, Model Exchange and Co-Simulation: each names the
 * states it is allowed in (the FMI 2.0 state tables, sections 3.2.3 and 4.2.4 of the standard) and hands
 * the work to the shared skeleton fmu.c. The two interfaces' states are disjoint, so one mask per call
 * serves both, and a Model Exchange call on a co-simulation instance (or the reverse) is refused as not
 * allowed in its state. No Python, no allocation outside the host's callbacks.
 */
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu.h"

/* The FMI 2.0 logger is printf-like, but hosts that cannot take variadic arguments (fmpy, any ctypes
 * host) print the message as given: so the message goes as the format itself, every '%' doubled. */
static void log_fmi2(const Instance *m, int status, const char *message) {
    char escaped[1024];
    size_t i, j = 0;
    for (i = 0; message[i] && j + 2 < sizeof escaped; i++) {
        if (message[i] == '%') escaped[j++] = '%';
        escaped[j++] = message[i];
    }
    escaped[j] = '\0';
    ((fmi2CallbackLogger)m->host_logger)(m->environment, m->name, (fmi2Status)status, LOG_CATEGORY, escaped);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n, const fmi2String categories[]) {
    CHECK(c, "fmi2SetDebugLogging", ANY_STATE)
    return (fmi2Status)fmu_set_debug_logging(m, "fmi2SetDebugLogging", loggingOn, n, categories);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) fmuGUID = NULL; /* refused as such */
    return fmu_instantiate(2, fmuType == fmi2ModelExchange ? MODEL_EXCHANGE : CO_SIMULATION, instanceName,
                           fmuGUID, log_fmi2, (void (*)(void))functions->logger, functions->componentEnvironment,
                           functions->allocateMemory, functions->freeMemory, loggingOn);
}

void fmi2FreeInstance(fmi2Component c) { fmu_free((Instance *)c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    CHECK(c, "fmi2SetupExperiment", INSTANTIATED)
    (void)toleranceDefined;
    (void)tolerance;
    return (fmi2Status)fmu_setup(m, "fmi2SetupExperiment", startTime, stopTimeDefined, stopTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK(c, "fmi2EnterInitializationMode", INSTANTIATED)
    m->state = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    CHECK(c, "fmi2ExitInitializationMode", INITIALIZATION)
    return (fmi2Status)fmu_exit_initialization(m);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK(c, "fmi2Terminate", RUNNING)
    m->state = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    CHECK(c, "fmi2Reset", ANY_STATE)
    return (fmi2Status)fmu_reset(m);
}

/* ---- variables ---- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    CHECK(c, "fmi2GetReal", DIAGNOSIS)
    return (fmi2Status)fmu_get_real(m, "fmi2GetReal", vr, nvr, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    CHECK(c, "fmi2SetReal", SETTABLE)
    return (fmi2Status)fmu_set_real(m, "fmi2SetReal", vr, nvr, value);
}

#define NO_VARIABLES(function, type, constness)                                                              \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, constness type value[]) { \
        CHECK(c, #function, ANY_STATE)                                                                       \
        (void)vr;                                                                                            \
        (void)value;                                                                                         \
        return (fmi2Status)fmu_no_variables(m, #function, nvr);                                              \
    }
NO_VARIABLES(fmi2GetInteger, fmi2Integer, )
NO_VARIABLES(fmi2GetBoolean, fmi2Boolean, )
NO_VARIABLES(fmi2GetString, fmi2String, )
NO_VARIABLES(fmi2SetInteger, fmi2Integer, const)
NO_VARIABLES(fmi2SetBoolean, fmi2Boolean, const)
NO_VARIABLES(fmi2SetString, fmi2String, const)

/* ---- FMU state ---- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    CHECK(c, "fmi2GetFMUstate", ANY_STATE)
    return (fmi2Status)fmu_get_state(m, "fmi2GetFMUstate", FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    CHECK(c, "fmi2SetFMUstate", ANY_STATE)
    return (fmi2Status)fmu_set_state(m, "fmi2SetFMUstate", FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    CHECK(c, "fmi2FreeFMUstate", ANY_STATE)
    return (fmi2Status)fmu_free_state(m, FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    CHECK(c, "fmi2SerializedFMUstateSize", ANY_STATE)
    if (!FMUstate || !size) return (fmi2Status)fmu_fail(m, "fmi2SerializedFMUstateSize", "NULL pointer");
    *size = fmu_serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size) {
    CHECK(c, "fmi2SerializeFMUstate", ANY_STATE)
    return (fmi2Status)fmu_serialize(m, "fmi2SerializeFMUstate", FMUstate, (unsigned char *)serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    CHECK(c, "fmi2DeSerializeFMUstate", ANY_STATE)
    return (fmi2Status)fmu_deserialize(m, "fmi2DeSerializeFMUstate", (const unsigned char *)serializedState, size,
                                       FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    CHECK(c, "fmi2GetDirectionalDerivative", DIAGNOSIS)
    return (fmi2Status)fmu_directional_derivative(m, "fmi2GetDirectionalDerivative", vUnknown_ref, nUnknown,
                                                  vKnown_ref, nKnown, dvKnown, dvUnknown);
}

/* ---- co-simulation ---- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    CHECK(c, "fmi2SetRealInputDerivatives", INSTANTIATED | INITIALIZATION | STEP_COMPLETE)
    return (fmi2Status)fmu_set_input_derivatives(m, "fmi2SetRealInputDerivatives", vr, nvr, order, value);
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    CHECK(c, "fmi2GetRealOutputDerivatives", STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR_STATE)
    (void)vr; (void)nvr; (void)order; (void)value;
    return (fmi2Status)fmu_fail(m, "fmi2GetRealOutputDerivatives", "output derivatives are not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    CHECK(c, "fmi2DoStep", STEP_COMPLETE)
    (void)noSetFMUStatePriorToCurrentPoint;
    return (fmi2Status)fmu_do_step(m, "fmi2DoStep", currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    CHECK(c, "fmi2CancelStep", STEP_COMPLETE)
    return (fmi2Status)fmu_fail(m, "fmi2CancelStep", "steps are synchronous: nothing to cancel");
}

#define STATUS_STATES (STEP_COMPLETE | STEP_FAILED | TERMINATED)

/* Steps are synchronous: there is no pending status to report (fmi2Discard, as the standard says). */
#define NO_STATUS(function, type)                                             \
    fmi2Status function(fmi2Component c, const fmi2StatusKind s, type *value) { \
        CHECK(c, #function, STATUS_STATES)                                     \
        (void)s;                                                               \
        (void)value;                                                           \
        return fmi2Discard;                                                    \
    }
NO_STATUS(fmi2GetStatus, fmi2Status)
NO_STATUS(fmi2GetIntegerStatus, fmi2Integer)
NO_STATUS(fmi2GetBooleanStatus, fmi2Boolean)
NO_STATUS(fmi2GetStringStatus, fmi2String)

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    CHECK(c, "fmi2GetRealStatus", STATUS_STATES)
    if (!value) return (fmi2Status)fmu_fail(m, "fmi2GetRealStatus", "NULL pointer");
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = model_time(m->model);
    return fmi2OK;
}

/* ---- Model Exchange ---- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    CHECK(c, "fmi2EnterEventMode", EVENT_MODE | CONTINUOUS_TIME)
    m->state = EVENT_MODE;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    CHECK(c, "fmi2NewDiscreteStates", EVENT_MODE)
    if (!info) return (fmi2Status)fmu_fail(m, "fmi2NewDiscreteStates", "NULL pointer");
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
    if (!enterEventMode || !terminateSimulation)
        return (fmi2Status)fmu_fail(m, "fmi2CompletedIntegratorStep", "NULL pointer");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    CHECK(c, "fmi2SetTime", EVENT_MODE | CONTINUOUS_TIME)
    return (fmi2Status)fmu_set_time(m, "fmi2SetTime", time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    CHECK(c, "fmi2SetContinuousStates", CONTINUOUS_TIME)
    return (fmi2Status)fmu_set_states(m, "fmi2SetContinuousStates", x, nx);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    CHECK(c, "fmi2GetDerivatives", ME_EVALUATION)
    return (fmi2Status)fmu_get_derivatives(m, "fmi2GetDerivatives", derivatives, nx);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    CHECK(c, "fmi2GetEventIndicators", INITIALIZATION | ME_EVALUATION)
    (void)eventIndicators;
    return (fmi2Status)fmu_no_event_indicators(m, "fmi2GetEventIndicators", ni);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    CHECK(c, "fmi2GetContinuousStates", INITIALIZATION | ME_EVALUATION)
    return (fmi2Status)fmu_get_states(m, "fmi2GetContinuousStates", x, nx);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    CHECK(c, "fmi2GetNominalsOfContinuousStates", INSTANTIATED | ME_EVALUATION)
    return (fmi2Status)fmu_get_nominals(m, "fmi2GetNominalsOfContinuousStates", x_nominal, nx);
}
