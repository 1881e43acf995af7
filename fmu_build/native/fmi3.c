/* The FMI 3.0 entry points of the lvtorsion native FMU, Model Exchange and Co-Simulation, on the shared
 * skeleton fmu.c: each names the states it is allowed in and translates its signature. What the model does
 * not have is refused with fmi3Error and a message: Scheduled Execution, clocks, configuration mode (no
 * structural parameters), event mode in co-simulation, adjoint derivatives, per-element dependencies,
 * output derivatives. Co-simulation inputs are held over a step (FMI 3.0 has no counterpart of FMI 2.0's
 * fmi2SetRealInputDerivatives); the FMI 2.0 variant of the same model interpolates them.
 */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu.h"

static void log_fmi3(const Instance *m, int status, const char *message) {
    ((fmi3LogMessageCallback)m->host_logger)(m->environment, (fmi3Status)status, LOG_CATEGORY, message);
}

static void *zeroed(size_t n, size_t size) { return calloc(n, size); }

static Instance *instantiate(Interface interface, fmi3String name, fmi3String token, fmi3Boolean loggingOn,
                             fmi3InstanceEnvironment environment, fmi3LogMessageCallback logMessage) {
    return fmu_instantiate(3, interface, name, token, log_fmi3, (void (*)(void))logMessage, environment, zeroed,
                           free, loggingOn);
}

/* A call for something this FMU does not have: refused, in any state. */
#define NOT_PROVIDED(call, what)      \
    CHECK(instance, call, ANY_STATE) \
    return (fmi3Status)fmu_fail(m, call, what);

/* Scalar variables only: one value per value reference. */
#define SCALARS(call, n_refs, n_values) \
    if ((n_refs) != (n_values)) return (fmi3Status)fmu_fail(m, call, "nValues differs from nValueReferences");

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    CHECK(instance, "fmi3SetDebugLogging", ANY_STATE)
    return (fmi3Status)fmu_set_debug_logging(m, "fmi3SetDebugLogging", loggingOn, nCategories, categories);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath;
    (void)visible;
    return instantiate(MODEL_EXCHANGE, instanceName, instantiationToken, loggingOn, instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed; /* steps never return early */
    (void)requiredIntermediateVariables;
    (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    if (eventModeUsed) { /* hasEventMode is false: the importer asks for what the FMU does not offer */
        if (logMessage) logMessage(instanceEnvironment, fmi3Error, LOG_CATEGORY,
                                   "fmi3InstantiateCoSimulation: this FMU has no event mode");
        return NULL;
    }
    return instantiate(CO_SIMULATION, instanceName, instantiationToken, loggingOn, instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, LOG_CATEGORY,
                               "fmi3InstantiateScheduledExecution: Model Exchange and Co-Simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { fmu_free((Instance *)instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    CHECK(instance, "fmi3EnterInitializationMode", INSTANTIATED)
    (void)toleranceDefined;
    (void)tolerance;
    if (fmu_setup(m, "fmi3EnterInitializationMode", startTime, stopTimeDefined, stopTime) != FMU_OK) return fmi3Error;
    m->state = INITIALIZATION;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    CHECK(instance, "fmi3ExitInitializationMode", INITIALIZATION)
    return (fmi3Status)fmu_exit_initialization(m);
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    CHECK(instance, "fmi3EnterEventMode", EVENT_MODE | CONTINUOUS_TIME)
    m->state = EVENT_MODE;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    CHECK(instance, "fmi3Terminate", RUNNING)
    m->state = TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    CHECK(instance, "fmi3Reset", ANY_STATE)
    return (fmi3Status)fmu_reset(m);
}

/* ---- variables: Float64 only ---- */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    CHECK(instance, "fmi3GetFloat64", DIAGNOSIS)
    SCALARS("fmi3GetFloat64", nValueReferences, nValues)
    return (fmi3Status)fmu_get_real(m, "fmi3GetFloat64", valueReferences, nValueReferences, values);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues) {
    CHECK(instance, "fmi3SetFloat64", SETTABLE)
    SCALARS("fmi3SetFloat64", nValueReferences, nValues)
    return (fmi3Status)fmu_set_real(m, "fmi3SetFloat64", valueReferences, nValueReferences, values);
}

#define NO_VARIABLES(function, type, constness)                                                         \
    fmi3Status function(fmi3Instance instance, const fmi3ValueReference valueReferences[],              \
                        size_t nValueReferences, constness type values[], size_t nValues) {             \
        CHECK(instance, #function, ANY_STATE)                                                           \
        (void)valueReferences;                                                                          \
        (void)values;                                                                                   \
        (void)nValues;                                                                                  \
        return (fmi3Status)fmu_no_variables(m, #function, nValueReferences);                            \
    }
NO_VARIABLES(fmi3GetFloat32, fmi3Float32, )
NO_VARIABLES(fmi3GetInt8, fmi3Int8, )
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8, )
NO_VARIABLES(fmi3GetInt16, fmi3Int16, )
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16, )
NO_VARIABLES(fmi3GetInt32, fmi3Int32, )
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32, )
NO_VARIABLES(fmi3GetInt64, fmi3Int64, )
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64, )
NO_VARIABLES(fmi3GetBoolean, fmi3Boolean, )
NO_VARIABLES(fmi3GetString, fmi3String, )
NO_VARIABLES(fmi3SetFloat32, fmi3Float32, const)
NO_VARIABLES(fmi3SetInt8, fmi3Int8, const)
NO_VARIABLES(fmi3SetUInt8, fmi3UInt8, const)
NO_VARIABLES(fmi3SetInt16, fmi3Int16, const)
NO_VARIABLES(fmi3SetUInt16, fmi3UInt16, const)
NO_VARIABLES(fmi3SetInt32, fmi3Int32, const)
NO_VARIABLES(fmi3SetUInt32, fmi3UInt32, const)
NO_VARIABLES(fmi3SetInt64, fmi3Int64, const)
NO_VARIABLES(fmi3SetUInt64, fmi3UInt64, const)
NO_VARIABLES(fmi3SetBoolean, fmi3Boolean, const)
NO_VARIABLES(fmi3SetString, fmi3String, const)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    CHECK(instance, "fmi3GetBinary", ANY_STATE)
    (void)valueReferences; (void)valueSizes; (void)values; (void)nValues;
    return (fmi3Status)fmu_no_variables(m, "fmi3GetBinary", nValueReferences);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    CHECK(instance, "fmi3SetBinary", ANY_STATE)
    (void)valueReferences; (void)valueSizes; (void)values; (void)nValues;
    return (fmi3Status)fmu_no_variables(m, "fmi3SetBinary", nValueReferences);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        fmi3Clock values[]) {
    CHECK(instance, "fmi3GetClock", ANY_STATE)
    (void)valueReferences; (void)values;
    return (fmi3Status)fmu_no_variables(m, "fmi3GetClock", nValueReferences);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                        const fmi3Clock values[]) {
    CHECK(instance, "fmi3SetClock", ANY_STATE)
    (void)valueReferences; (void)values;
    return (fmi3Status)fmu_no_variables(m, "fmi3SetClock", nValueReferences);
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    (void)valueReference; (void)nDependencies;
    NOT_PROVIDED("fmi3GetNumberOfVariableDependencies", "per-element dependencies are not provided "
                 "(the modelDescription's ModelStructure has them)")
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    (void)dependent; (void)elementIndicesOfDependent; (void)independents; (void)elementIndicesOfIndependents;
    (void)dependencyKinds; (void)nDependencies;
    NOT_PROVIDED("fmi3GetVariableDependencies", "per-element dependencies are not provided "
                 "(the modelDescription's ModelStructure has them)")
}

/* ---- FMU state ---- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    CHECK(instance, "fmi3GetFMUState", ANY_STATE)
    return (fmi3Status)fmu_get_state(m, "fmi3GetFMUState", FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    CHECK(instance, "fmi3SetFMUState", ANY_STATE)
    return (fmi3Status)fmu_set_state(m, "fmi3SetFMUState", FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    CHECK(instance, "fmi3FreeFMUState", ANY_STATE)
    return (fmi3Status)fmu_free_state(m, FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    CHECK(instance, "fmi3SerializedFMUStateSize", ANY_STATE)
    if (!FMUState || !size) return (fmi3Status)fmu_fail(m, "fmi3SerializedFMUStateSize", "NULL pointer");
    *size = fmu_serialized_size();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size) {
    CHECK(instance, "fmi3SerializeFMUState", ANY_STATE)
    return (fmi3Status)fmu_serialize(m, "fmi3SerializeFMUState", FMUState, serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState) {
    CHECK(instance, "fmi3DeserializeFMUState", ANY_STATE)
    return (fmi3Status)fmu_deserialize(m, "fmi3DeserializeFMUState", serializedState, size, FMUState);
}

/* ---- derivatives ---- */

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    CHECK(instance, "fmi3GetDirectionalDerivative", DIAGNOSIS)
    if (nSeed != nKnowns || nSensitivity != nUnknowns)
        return (fmi3Status)fmu_fail(m, "fmi3GetDirectionalDerivative", "seed or sensitivity of the wrong size");
    return (fmi3Status)fmu_directional_derivative(m, "fmi3GetDirectionalDerivative", unknowns, nUnknowns, knowns,
                                                  nKnowns, seed, sensitivity);
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity) {
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed; (void)sensitivity;
    (void)nSensitivity;
    NOT_PROVIDED("fmi3GetAdjointDerivative", "adjoint derivatives are not provided (directional ones are)")
}

/* ---- what the model does not have: configuration, clocks ---- */

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    NOT_PROVIDED("fmi3EnterConfigurationMode", "this FMU has no structural parameters")
}
fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    NOT_PROVIDED("fmi3ExitConfigurationMode", "this FMU has no structural parameters")
}

/* No clocks: every clock call is refused. */

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences; (void)nValueReferences; (void)intervals; (void)qualifiers;
    NOT_PROVIDED("fmi3GetIntervalDecimal", "this FMU has no clocks")
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]) {
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions; (void)qualifiers;
    NOT_PROVIDED("fmi3GetIntervalFraction", "this FMU has no clocks")
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    fmi3Float64 shifts[]) {
    (void)valueReferences; (void)nValueReferences; (void)shifts;
    NOT_PROVIDED("fmi3GetShiftDecimal", "this FMU has no clocks")
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3GetShiftFraction", "this FMU has no clocks")
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const fmi3Float64 intervals[]) {
    (void)valueReferences; (void)nValueReferences; (void)intervals;
    NOT_PROVIDED("fmi3SetIntervalDecimal", "this FMU has no clocks")
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3SetIntervalFraction", "this FMU has no clocks")
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const fmi3Float64 shifts[]) {
    (void)valueReferences; (void)nValueReferences; (void)shifts;
    NOT_PROVIDED("fmi3SetShiftDecimal", "this FMU has no clocks")
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
    const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    (void)valueReferences; (void)nValueReferences; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3SetShiftFraction", "this FMU has no clocks")
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    NOT_PROVIDED("fmi3EvaluateDiscreteStates", "this FMU has no discrete states")
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    CHECK(instance, "fmi3UpdateDiscreteStates", EVENT_MODE)
    if (!discreteStatesNeedUpdate || !terminateSimulation || !nominalsOfContinuousStatesChanged ||
        !valuesOfContinuousStatesChanged || !nextEventTimeDefined || !nextEventTime)
        return (fmi3Status)fmu_fail(m, "fmi3UpdateDiscreteStates", "NULL pointer");
    *discreteStatesNeedUpdate = *terminateSimulation = fmi3False; /* nothing discrete, no time events */
    *nominalsOfContinuousStatesChanged = *valuesOfContinuousStatesChanged = *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0.0;
    return fmi3OK;
}

/* ---- Model Exchange ---- */

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    CHECK(instance, "fmi3EnterContinuousTimeMode", EVENT_MODE)
    m->state = CONTINUOUS_TIME;
    return fmi3OK;
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    CHECK(instance, "fmi3CompletedIntegratorStep", CONTINUOUS_TIME)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!enterEventMode || !terminateSimulation)
        return (fmi3Status)fmu_fail(m, "fmi3CompletedIntegratorStep", "NULL pointer");
    *enterEventMode = fmi3False;
    *terminateSimulation = fmi3False;
    return fmi3OK;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    CHECK(instance, "fmi3SetTime", EVENT_MODE | CONTINUOUS_TIME)
    return (fmi3Status)fmu_set_time(m, "fmi3SetTime", time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
    CHECK(instance, "fmi3SetContinuousStates", CONTINUOUS_TIME)
    return (fmi3Status)fmu_set_states(m, "fmi3SetContinuousStates", continuousStates, nContinuousStates);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
    CHECK(instance, "fmi3GetContinuousStateDerivatives", INITIALIZATION | ME_EVALUATION)
    return (fmi3Status)fmu_get_derivatives(m, "fmi3GetContinuousStateDerivatives", derivatives, nContinuousStates);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
    CHECK(instance, "fmi3GetEventIndicators", INITIALIZATION | ME_EVALUATION)
    (void)eventIndicators;
    return (fmi3Status)fmu_no_event_indicators(m, "fmi3GetEventIndicators", nEventIndicators);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
    CHECK(instance, "fmi3GetContinuousStates", INITIALIZATION | ME_EVALUATION)
    return (fmi3Status)fmu_get_states(m, "fmi3GetContinuousStates", continuousStates, nContinuousStates);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates) {
    CHECK(instance, "fmi3GetNominalsOfContinuousStates", INSTANTIATED | ME_EVALUATION)
    return (fmi3Status)fmu_get_nominals(m, "fmi3GetNominalsOfContinuousStates", nominals, nContinuousStates);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    CHECK(instance, "fmi3GetNumberOfEventIndicators", ANY_STATE)
    if (!nEventIndicators) return (fmi3Status)fmu_fail(m, "fmi3GetNumberOfEventIndicators", "NULL pointer");
    *nEventIndicators = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    CHECK(instance, "fmi3GetNumberOfContinuousStates", ANY_STATE)
    if (!nContinuousStates) return (fmi3Status)fmu_fail(m, "fmi3GetNumberOfContinuousStates", "NULL pointer");
    *nContinuousStates = MODEL_N_STATES;
    return fmi3OK;
}

/* ---- Co-Simulation ---- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    NOT_PROVIDED("fmi3EnterStepMode", "this FMU has no event mode in co-simulation")
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    (void)valueReferences; (void)nValueReferences; (void)orders; (void)values; (void)nValues;
    NOT_PROVIDED("fmi3GetOutputDerivatives", "output derivatives are not provided")
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime) {
    CHECK(instance, "fmi3DoStep", STEP_COMPLETE)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!eventHandlingNeeded || !terminateSimulation || !earlyReturn || !lastSuccessfulTime)
        return (fmi3Status)fmu_fail(m, "fmi3DoStep", "NULL pointer");
    if (fmu_do_step(m, "fmi3DoStep", currentCommunicationPoint, communicationStepSize) != FMU_OK) return fmi3Error;
    *eventHandlingNeeded = *terminateSimulation = *earlyReturn = fmi3False;
    *lastSuccessfulTime = model_time(m->model);
    return fmi3OK;
}

/* ---- Scheduled Execution ---- */

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    (void)clockReference;
    (void)activationTime;
    NOT_PROVIDED("fmi3ActivateModelPartition", "Model Exchange and Co-Simulation only")
}
