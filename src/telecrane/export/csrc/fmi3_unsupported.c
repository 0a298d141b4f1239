/* fmi3_unsupported.c - the FMI 3.0 functions the telecrane co-simulation FMUs do not provide.
 *
 * Model exchange, scheduled execution, event mode, clocks, configuration mode, variable
 * dependencies at run time, directional and adjoint derivatives, output derivatives: each is
 * present (an importer binds every function of the standard) and returns fmi3Error with a
 * logged line naming it (the instantiation functions return NULL).
 */
#include "tc_fmi3.h"

fmi3Status tc_fmi3_refuse(fmi3Instance instance, const char *what); /* fmi3_cs.c */

/* The refusal of function `what`; the unused arguments follow (passed on to be ignored). */
static fmi3Status refuse(fmi3Instance instance, const char *what, ...)
{
    return tc_fmi3_refuse(instance, what);
}

/* The refusal of an instantiation (no instance yet: the logger of the call). */
static fmi3Instance no_instance(fmi3LogMessageCallback logMessage,
                                fmi3InstanceEnvironment instanceEnvironment, const char *what,
                                ...)
{
    if (logMessage) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError", what);
    }
    return NULL;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    return no_instance(logMessage, instanceEnvironment,
                       "fmi3InstantiateModelExchange: this FMU is co-simulation only",
                       instanceName, instantiationToken, resourcePath, visible, loggingOn);
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    return no_instance(logMessage, instanceEnvironment,
                       "fmi3InstantiateScheduledExecution: this FMU is co-simulation only",
                       instanceName, instantiationToken, resourcePath, visible, loggingOn,
                       clockUpdate, lockPreemption, unlockPreemption);
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return tc_fmi3_refuse(instance, "fmi3EnterEventMode (hasEventMode=false)");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    return refuse(instance, "fmi3GetClock (no clocks)", valueReferences, nValueReferences, values);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    return refuse(instance, "fmi3SetClock (no clocks)", valueReferences, nValueReferences, values);
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    return refuse(instance, "fmi3GetNumberOfVariableDependencies (see ModelStructure)",
                  valueReference, nDependencies);
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    return refuse(instance, "fmi3GetVariableDependencies (see ModelStructure)", dependent,
                  elementIndicesOfDependent, independents, elementIndicesOfIndependents,
                  dependencyKinds, nDependencies);
}

/* directional and adjoint derivatives share one signature */
#define TC_NO_DERIVATIVE(NAME)                                                                \
    fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference unknowns[],               \
                    size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,      \
                    const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],        \
                    size_t nSensitivity)                                                      \
    {                                                                                         \
        return refuse(instance, #NAME, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed,     \
                      sensitivity, nSensitivity);                                             \
    }
TC_NO_DERIVATIVE(fmi3GetDirectionalDerivative)
TC_NO_DERIVATIVE(fmi3GetAdjointDerivative)

/* functions of the instance alone */
#define TC_NO_MODE(NAME)                                                                      \
    fmi3Status NAME(fmi3Instance instance) { return tc_fmi3_refuse(instance, #NAME); }
TC_NO_MODE(fmi3EnterConfigurationMode)
TC_NO_MODE(fmi3ExitConfigurationMode)
TC_NO_MODE(fmi3EvaluateDiscreteStates)
TC_NO_MODE(fmi3EnterContinuousTimeMode)

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    return refuse(instance, "fmi3GetIntervalDecimal (no clocks)", valueReferences,
                  nValueReferences, intervals, qualifiers);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    return refuse(instance, "fmi3GetIntervalFraction (no clocks)", valueReferences,
                  nValueReferences, counters, resolutions, qualifiers);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    return refuse(instance, "fmi3GetShiftDecimal (no clocks)", valueReferences, nValueReferences,
                  shifts);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    return refuse(instance, "fmi3GetShiftFraction (no clocks)", valueReferences, nValueReferences,
                  counters, resolutions);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    return refuse(instance, "fmi3SetIntervalDecimal (no clocks)", valueReferences,
                  nValueReferences, intervals);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    return refuse(instance, "fmi3SetIntervalFraction (no clocks)", valueReferences,
                  nValueReferences, counters, resolutions);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    return refuse(instance, "fmi3SetShiftDecimal (no clocks)", valueReferences, nValueReferences,
                  shifts);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[])
{
    return refuse(instance, "fmi3SetShiftFraction (no clocks)", valueReferences, nValueReferences,
                  counters, resolutions);
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    return refuse(instance, "fmi3UpdateDiscreteStates (no event mode)", discreteStatesNeedUpdate,
                  terminateSimulation, nominalsOfContinuousStatesChanged,
                  valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation)
{
    return refuse(instance, "fmi3CompletedIntegratorStep (no model exchange)",
                  noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    return refuse(instance, "fmi3SetTime (no model exchange)", time);
}

/* model-exchange functions on an array of the continuous states (or event indicators) */
#define TC_NO_ME_ARRAY(NAME, CONST)                                                           \
    fmi3Status NAME(fmi3Instance instance, CONST fmi3Float64 values[], size_t n)              \
    {                                                                                         \
        return refuse(instance, #NAME " (no model exchange)", values, n);                     \
    }
#define TC_NOTHING
TC_NO_ME_ARRAY(fmi3SetContinuousStates, const)
TC_NO_ME_ARRAY(fmi3GetContinuousStateDerivatives, TC_NOTHING)
TC_NO_ME_ARRAY(fmi3GetEventIndicators, TC_NOTHING)
TC_NO_ME_ARRAY(fmi3GetContinuousStates, TC_NOTHING)
TC_NO_ME_ARRAY(fmi3GetNominalsOfContinuousStates, TC_NOTHING)

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    return refuse(instance, "fmi3GetNumberOfEventIndicators (no model exchange)",
                  nEventIndicators);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    return refuse(instance, "fmi3GetNumberOfContinuousStates (no model exchange)",
                  nContinuousStates);
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    return refuse(instance, "fmi3GetOutputDerivatives (providesOutputDerivatives=0)",
                  valueReferences, nValueReferences, orders, values, nValues);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    return refuse(instance, "fmi3ActivateModelPartition (no scheduled execution)", clockReference,
                  activationTime);
}
