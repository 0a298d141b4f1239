/* fmi3_unsupported.c - the FMI 3.0 functions the telecrane co-simulation FMUs do not provide.
 *
 * Model exchange, scheduled execution, event mode, clocks, configuration mode, variable
 * dependencies at run time, directional and adjoint derivatives, output derivatives: each is
 * present (an importer binds every function of the standard) and returns fmi3Error with a
 * logged line naming it (the instantiation functions return NULL).
 */
#include "tc_fmi3.h"

fmi3Status tc_fmi3_refuse(fmi3Instance instance, const char *what); /* fmi3_cs.c */

#define TC_UNUSED(x) (void)(x)

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    TC_UNUSED(instanceName);
    TC_UNUSED(instantiationToken);
    TC_UNUSED(resourcePath);
    TC_UNUSED(visible);
    TC_UNUSED(loggingOn);
    if (logMessage) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateModelExchange: this FMU is co-simulation only");
    }
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    TC_UNUSED(instanceName);
    TC_UNUSED(instantiationToken);
    TC_UNUSED(resourcePath);
    TC_UNUSED(visible);
    TC_UNUSED(loggingOn);
    TC_UNUSED(clockUpdate);
    TC_UNUSED(lockPreemption);
    TC_UNUSED(unlockPreemption);
    if (logMessage) {
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: this FMU is co-simulation only");
    }
    return NULL;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return tc_fmi3_refuse(instance, "fmi3EnterEventMode (hasEventMode=false)");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(values);
    return tc_fmi3_refuse(instance, "fmi3GetClock (no clocks)");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(values);
    return tc_fmi3_refuse(instance, "fmi3SetClock (no clocks)");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    TC_UNUSED(valueReference);
    TC_UNUSED(nDependencies);
    return tc_fmi3_refuse(instance, "fmi3GetNumberOfVariableDependencies (see ModelStructure)");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    TC_UNUSED(dependent);
    TC_UNUSED(elementIndicesOfDependent);
    TC_UNUSED(independents);
    TC_UNUSED(elementIndicesOfIndependents);
    TC_UNUSED(dependencyKinds);
    TC_UNUSED(nDependencies);
    return tc_fmi3_refuse(instance, "fmi3GetVariableDependencies (see ModelStructure)");
}

/* directional and adjoint derivatives share one signature */
#define TC_NO_DERIVATIVE(NAME)                                                                \
    fmi3Status NAME(fmi3Instance instance, const fmi3ValueReference unknowns[],               \
                    size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,      \
                    const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],        \
                    size_t nSensitivity)                                                      \
    {                                                                                         \
        TC_UNUSED(unknowns);                                                                  \
        TC_UNUSED(nUnknowns);                                                                 \
        TC_UNUSED(knowns);                                                                    \
        TC_UNUSED(nKnowns);                                                                   \
        TC_UNUSED(seed);                                                                      \
        TC_UNUSED(nSeed);                                                                     \
        TC_UNUSED(sensitivity);                                                               \
        TC_UNUSED(nSensitivity);                                                              \
        return tc_fmi3_refuse(instance, #NAME);                                               \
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
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(intervals);
    TC_UNUSED(qualifiers);
    return tc_fmi3_refuse(instance, "fmi3GetIntervalDecimal (no clocks)");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(counters);
    TC_UNUSED(resolutions);
    TC_UNUSED(qualifiers);
    return tc_fmi3_refuse(instance, "fmi3GetIntervalFraction (no clocks)");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(shifts);
    return tc_fmi3_refuse(instance, "fmi3GetShiftDecimal (no clocks)");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[],
                                fmi3UInt64 resolutions[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(counters);
    TC_UNUSED(resolutions);
    return tc_fmi3_refuse(instance, "fmi3GetShiftFraction (no clocks)");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                  const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(intervals);
    return tc_fmi3_refuse(instance, "fmi3SetIntervalDecimal (no clocks)");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(counters);
    TC_UNUSED(resolutions);
    return tc_fmi3_refuse(instance, "fmi3SetIntervalFraction (no clocks)");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(shifts);
    return tc_fmi3_refuse(instance, "fmi3SetShiftDecimal (no clocks)");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[])
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(counters);
    TC_UNUSED(resolutions);
    return tc_fmi3_refuse(instance, "fmi3SetShiftFraction (no clocks)");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    TC_UNUSED(discreteStatesNeedUpdate);
    TC_UNUSED(terminateSimulation);
    TC_UNUSED(nominalsOfContinuousStatesChanged);
    TC_UNUSED(valuesOfContinuousStatesChanged);
    TC_UNUSED(nextEventTimeDefined);
    TC_UNUSED(nextEventTime);
    return tc_fmi3_refuse(instance, "fmi3UpdateDiscreteStates (no event mode)");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation)
{
    TC_UNUSED(noSetFMUStatePriorToCurrentPoint);
    TC_UNUSED(enterEventMode);
    TC_UNUSED(terminateSimulation);
    return tc_fmi3_refuse(instance, "fmi3CompletedIntegratorStep (no model exchange)");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    TC_UNUSED(time);
    return tc_fmi3_refuse(instance, "fmi3SetTime (no model exchange)");
}

/* model-exchange functions on an array of the continuous states (or event indicators) */
#define TC_NO_ME_ARRAY(NAME, CONST)                                                           \
    fmi3Status NAME(fmi3Instance instance, CONST fmi3Float64 values[], size_t n)              \
    {                                                                                         \
        TC_UNUSED(values);                                                                    \
        TC_UNUSED(n);                                                                         \
        return tc_fmi3_refuse(instance, #NAME " (no model exchange)");                        \
    }
#define TC_NOTHING
TC_NO_ME_ARRAY(fmi3SetContinuousStates, const)
TC_NO_ME_ARRAY(fmi3GetContinuousStateDerivatives, TC_NOTHING)
TC_NO_ME_ARRAY(fmi3GetEventIndicators, TC_NOTHING)
TC_NO_ME_ARRAY(fmi3GetContinuousStates, TC_NOTHING)
TC_NO_ME_ARRAY(fmi3GetNominalsOfContinuousStates, TC_NOTHING)

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    TC_UNUSED(nEventIndicators);
    return tc_fmi3_refuse(instance, "fmi3GetNumberOfEventIndicators (no model exchange)");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    TC_UNUSED(nContinuousStates);
    return tc_fmi3_refuse(instance, "fmi3GetNumberOfContinuousStates (no model exchange)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    TC_UNUSED(valueReferences);
    TC_UNUSED(nValueReferences);
    TC_UNUSED(orders);
    TC_UNUSED(values);
    TC_UNUSED(nValues);
    return tc_fmi3_refuse(instance, "fmi3GetOutputDerivatives (providesOutputDerivatives=0)");
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    TC_UNUSED(clockReference);
    TC_UNUSED(activationTime);
    return tc_fmi3_refuse(instance, "fmi3ActivateModelPartition (no scheduled execution)");
}
