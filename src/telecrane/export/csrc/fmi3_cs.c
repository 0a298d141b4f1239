/* fmi3_cs.c - the generic FMI 3.0 co-simulation wrapper of the telecrane FMUs.
 *
 * The FMI 3.0 twin of fmi2_cs.c: the FMI 3.0 API surface on the version-independent core of
 * tc_fmu_core.h (instance set-up, state machine, Float64 and Boolean access by value
 * reference with causality checks, stepping, the flat FMU state).  Value references are
 * unique over all variables (FMI 3.0): the Float64 variables first (0 .. TC_NR - 1), then the
 * Booleans (TC_NR ..), then the independent variable `time`.  Co-simulation without event
 * mode, early return or intermediate update; every other function of the standard is in
 * fmi3_unsupported.c (importers bind them all) and returns fmi3Error with a logged reason.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tc_fmi3.h"
#include "tc_fmu_core.h"

#define TC_VR_BOOL0 ((unsigned long)TC_NR)
#define TC_VR_TIME ((fmi3ValueReference)(TC_NR + TC_NB))

typedef struct {
    tc_core core; /* first: a tc_instance pointer is a tc_core pointer */
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} tc_instance;

#define CORE(instance) ((tc_core *)(instance))

static void report(tc_core *core, const char *msg)
{
    const tc_instance *c = (const tc_instance *)core;
    if (c->log) {
        c->log(c->env, fmi3Error, "logStatusError", msg);
    }
}

static fmi3Status fail(fmi3Instance instance, const char *msg)
{
    return (fmi3Status)tc_core_fail(CORE(instance), msg);
}

static void *alloc(tc_core *core, size_t bytes)
{
    (void)core;
    return malloc(bytes);
}

/* st, or the refusal of value and value reference counts that differ (scalars only) */
static int counted(tc_core *c, int st, const char *fn, size_t nvr, size_t nv)
{
    if (st != TC_OK || nv == nvr) {
        return st;
    }
    snprintf(c->msg, TC_MSG_LEN,
             "%s: expected as many values as value references (scalars), got %lu and %lu", fn,
             (unsigned long)nv, (unsigned long)nvr);
    return tc_core_fail(c, c->msg);
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    (void)nCategories;
    (void)categories;
    return (fmi3Status)tc_core_set_logging(CORE(instance), loggingOn);
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    tc_instance *c;
    const char *why = NULL;
    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed; /* never used: steps do not return early */
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (!instantiationToken || strcmp(instantiationToken, TC_FMU_GUID) != 0) {
        why = "the instantiation token does not match " TC_FMU_GUID
              " (a modelDescription.xml of another build?)";
    } else if (eventModeUsed) {
        why = "eventModeUsed: this FMU has no event mode (hasEventMode=false)";
    } else if (nRequiredIntermediateVariables > 0) {
        why = "requiredIntermediateVariables: this FMU provides no intermediate update";
    }
    if (why) {
        if (logMessage) {
            logMessage(instanceEnvironment, fmi3Error, "logStatusError", why);
        }
        return NULL;
    }
    c = (tc_instance *)calloc(1, tc_core_instance_bytes(sizeof(tc_instance)));
    if (!c) {
        return NULL;
    }
    c->env = instanceEnvironment;
    c->log = logMessage;
    tc_core_init(&c->core, sizeof(tc_instance), instanceName, loggingOn, report, alloc,
                 "only parameters and inputs can be set (this is an output, a calculated "
                 "parameter, a constant or the time)",
                 "parameters are fixed: set them before fmi3ExitInitializationMode");
    return c;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    tc_core *c = CORE(instance);
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!c || c->d.phase != TC_PHASE_INSTANTIATED) {
        return fail(c, "fmi3EnterInitializationMode: expected the instantiated state");
    }
    c->d.t0 = startTime;
    c->d.time = startTime;
    c->d.phase = TC_PHASE_INIT;
    c->d.dirty = 1;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    return (fmi3Status)tc_core_exit_init(
        CORE(instance), "fmi3ExitInitializationMode: expected initialization mode");
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    return (fmi3Status)tc_core_terminate(CORE(instance));
}

fmi3Status fmi3Reset(fmi3Instance instance) { return (fmi3Status)tc_core_reset(CORE(instance)); }

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    tc_core *c = CORE(instance);
    size_t i;
    int st = counted(c, tc_core_usable(c), "fmi3GetFloat64", nValueReferences, nValues);
    st = st == TC_OK ? tc_core_begin_get(c) : st;
    for (i = 0; st == TC_OK && i < nValueReferences; ++i) {
        if (valueReferences[i] == TC_VR_TIME) {
            values[i] = c->d.time;
        } else {
            st = tc_core_get_real(c, "fmi3GetFloat64", valueReferences[i], &values[i]);
        }
    }
    return (fmi3Status)st;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    tc_core *c = CORE(instance);
    size_t i;
    int st = counted(c, tc_core_usable(c), "fmi3SetFloat64", nValueReferences, nValues);
    for (i = 0; st == TC_OK && i < nValueReferences; ++i) {
        st = valueReferences[i] == TC_VR_TIME
                 ? tc_core_refuse_set(c, "fmi3SetFloat64", TC_VR_TIME, c->why_not_settable)
                 : tc_core_set_real(c, "fmi3SetFloat64", valueReferences[i], values[i]);
    }
    return (fmi3Status)tc_core_end_set(c, st);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues)
{
    tc_core *c = CORE(instance);
    size_t i;
    int b = 0, st = counted(c, c ? TC_OK : TC_ERROR, "fmi3GetBoolean", nValueReferences, nValues);
    for (i = 0; st == TC_OK && i < nValueReferences; ++i) {
        st = tc_core_get_bool(c, "fmi3GetBoolean", valueReferences[i], TC_VR_BOOL0, &b);
        if (st == TC_OK) {
            values[i] = b ? fmi3True : fmi3False;
        }
    }
    return (fmi3Status)st;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[], size_t nValues)
{
    tc_core *c = CORE(instance);
    size_t i;
    int st = counted(c, tc_core_usable(c), "fmi3SetBoolean", nValueReferences, nValues);
    for (i = 0; st == TC_OK && i < nValueReferences; ++i) {
        st = tc_core_set_bool(c, "fmi3SetBoolean", valueReferences[i], TC_VR_BOOL0, values[i]);
    }
    return (fmi3Status)tc_core_end_set(c, st);
}

/* Get/Set of the types this FMU has no variables of: fine for none, else an error. */
#define TC_NO_VARIABLES(T)                                                                    \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],  \
                          size_t nValueReferences, fmi3##T values[], size_t nValues)          \
    {                                                                                         \
        (void)valueReferences;                                                                \
        (void)values;                                                                         \
        (void)nValues;                                                                        \
        return nValueReferences == 0                                                          \
                   ? fmi3OK                                                                   \
                   : fail(instance, "fmi3Get" #T ": no " #T " variables");     \
    }                                                                                         \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],  \
                          size_t nValueReferences, const fmi3##T values[], size_t nValues)    \
    {                                                                                         \
        (void)valueReferences;                                                                \
        (void)values;                                                                         \
        (void)nValues;                                                                        \
        return nValueReferences == 0                                                          \
                   ? fmi3OK                                                                   \
                   : fail(instance, "fmi3Set" #T ": no " #T " variables");     \
    }
TC_NO_VARIABLES(Float32)
TC_NO_VARIABLES(Int8)
TC_NO_VARIABLES(UInt8)
TC_NO_VARIABLES(Int16)
TC_NO_VARIABLES(UInt16)
TC_NO_VARIABLES(Int32)
TC_NO_VARIABLES(UInt32)
TC_NO_VARIABLES(Int64)
TC_NO_VARIABLES(UInt64)
TC_NO_VARIABLES(String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return nValueReferences == 0 ? fmi3OK
                                 : fail(instance, "fmi3GetBinary: no Binary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[],
                         const fmi3Binary values[], size_t nValues)
{
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return nValueReferences == 0 ? fmi3OK
                                 : fail(instance, "fmi3SetBinary: no Binary");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return (fmi3Status)tc_core_get_state(CORE(instance), "fmi3GetFMUState", FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    return (fmi3Status)tc_core_set_state(CORE(instance), FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    if (!instance || !FMUState) {
        return fmi3Error;
    }
    free(*FMUState);
    *FMUState = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size)
{
    (void)FMUState;
    return (fmi3Status)tc_core_state_size(CORE(instance), size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    return (fmi3Status)tc_core_serialize(CORE(instance), "fmi3SerializeFMUState", FMUState,
                                         serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    return (fmi3Status)tc_core_deserialize(CORE(instance), "fmi3DeserializeFMUState",
                                           serializedState, size, FMUState);
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    const tc_core *c = CORE(instance);
    /* only reached from event mode, which this FMU does not have */
    return c && c->d.phase == TC_PHASE_STEP
               ? fmi3OK
               : fail(instance,
                      "fmi3EnterStepMode: no event mode (step mode follows initialization)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    tc_core *c = CORE(instance);
    int st, model_failed;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!c || c->d.phase != TC_PHASE_STEP) {
        return fail(c, "fmi3DoStep: expected step mode (after fmi3ExitInitializationMode, "
                       "before fmi3Terminate, no earlier error)");
    }
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = c->d.time;
    st = tc_core_step(c, "fmi3DoStep", currentCommunicationPoint, communicationStepSize,
                      &model_failed);
    if (model_failed) {
        *terminateSimulation = fmi3True;
    }
    if (st == TC_OK) {
        *lastSuccessfulTime = c->d.time;
    }
    return (fmi3Status)st;
}

/* The functions of fmi3_unsupported.c log their refusal through this instance. */
fmi3Status tc_fmi3_refuse(fmi3Instance instance, const char *what);
fmi3Status tc_fmi3_refuse(fmi3Instance instance, const char *what)
{
    return (fmi3Status)tc_core_refuse(CORE(instance), what,
                                      "not provided by this co-simulation FMU");
}
