/* fmi3_cs.c - the generic FMI 3.0 co-simulation wrapper of the telecrane FMUs.
 *
 * The FMI 3.0 twin of fmi2_cs.c on the same model interface (tc_fmu_model.h): instance life
 * cycle, the state machine (instantiated -> initialization mode -> step mode -> terminated),
 * Float64 and Boolean access by value reference with the causality checks of the generated
 * tc_fmu_vars.h, FMU state get/set/serialize (one flat copy), logging.  Value references are
 * unique over all variables (FMI 3.0): the Float64 variables first (0 .. TC_NR - 1), then the
 * Booleans (TC_NR ..), then the independent variable `time`.  Co-simulation without event
 * mode, early return or intermediate update; every other function of the standard is in
 * fmi3_unsupported.c (importers bind them all) and returns fmi3Error with a logged reason.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tc_fmi3.h"
#define TC_FMU_DEFINE_TABLES
#include "tc_fmu_model.h"

#define TC_MSG_LEN 512
#define TC_VR_BOOL0 ((fmi3ValueReference)TC_NR)
#define TC_VR_TIME ((fmi3ValueReference)(TC_NR + TC_NB))

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    char name[128];
    int logging;
    char msg[TC_MSG_LEN];
    tc_data d;
    double model[1]; /* tc_model_size() bytes follow (double-aligned) */
} tc_instance;

static size_t model_doubles(void) { return tc_model_size() / sizeof(double) + 1; }

static size_t instance_bytes(void)
{
    return sizeof(tc_instance) + model_doubles() * sizeof(double);
}

/* flat FMU state: the data and the model block */
static size_t state_bytes(void) { return sizeof(tc_data) + model_doubles() * sizeof(double); }

static void logmsg(const tc_instance *c, fmi3Status st, const char *category, const char *msg)
{
    if (c->log && (c->logging || st >= fmi3Warning)) {
        c->log(c->env, st, category, msg);
    }
}

static fmi3Status fail(tc_instance *c, const char *msg)
{
    if (c) {
        logmsg(c, fmi3Error, "logStatusError", msg);
    }
    return fmi3Error;
}

static fmi3Status model_error(tc_instance *c)
{
    c->d.phase = TC_PHASE_ERROR;
    return fail(c, c->msg);
}

static void load_start(tc_instance *c)
{
    int i;
    memset(&c->d, 0, sizeof(c->d));
    for (i = 0; i < TC_NR; ++i) {
        c->d.r[i] = tc_real_start[i];
    }
    for (i = 0; i < TC_NB; ++i) {
        c->d.b[i] = tc_bool_start[i];
    }
    memset(c->model, 0, model_doubles() * sizeof(double));
    c->d.phase = TC_PHASE_INSTANTIATED;
    c->d.dirty = 1;
}

/* bring calculated values up to date before they are read */
static fmi3Status refresh(tc_instance *c)
{
    int rc = 0;
    if (!c->d.dirty) {
        return fmi3OK;
    }
    c->msg[0] = '\0';
    if (c->d.phase == TC_PHASE_INSTANTIATED || c->d.phase == TC_PHASE_INIT) {
        rc = tc_model_setup(c->model, &c->d, c->msg, TC_MSG_LEN);
        if (rc == 0) {
            rc = tc_model_outputs(c->model, &c->d, c->msg, TC_MSG_LEN);
        }
    } else if (c->d.phase == TC_PHASE_STEP) {
        rc = tc_model_outputs(c->model, &c->d, c->msg, TC_MSG_LEN);
    }
    if (rc != 0) {
        return model_error(c);
    }
    c->d.dirty = 0;
    return fmi3OK;
}

/* index of Boolean value reference vr in d.b, or -1 */
static int bool_index(fmi3ValueReference vr)
{
    return vr >= TC_VR_BOOL0 && vr < TC_VR_TIME ? (int)(vr - TC_VR_BOOL0) : -1;
}

/* may a variable of kind TC_KIND_* be set in the current phase? (NULL: yes) */
static const char *set_refusal(const tc_instance *c, int kind)
{
    if (kind == TC_KIND_INPUT) {
        return NULL;
    }
    if (kind != TC_KIND_PARAMETER) {
        return "only parameters and inputs can be set (this is an output, a calculated "
               "parameter, a constant or the time)";
    }
    if (c->d.phase != TC_PHASE_INSTANTIATED && c->d.phase != TC_PHASE_INIT) {
        return "parameters are fixed: set them before fmi3ExitInitializationMode";
    }
    return NULL;
}

static fmi3Status count_mismatch(tc_instance *c, const char *fn, size_t nvr, size_t nv)
{
    snprintf(c->msg, TC_MSG_LEN,
             "%s: expected as many values as value references (scalars), got %lu and %lu", fn,
             (unsigned long)nv, (unsigned long)nvr);
    return fail(c, c->msg);
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    tc_instance *c = (tc_instance *)instance;
    (void)nCategories;
    (void)categories;
    if (!c) {
        return fmi3Error;
    }
    c->logging = loggingOn ? 1 : 0;
    return fmi3OK;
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
    c = (tc_instance *)calloc(1, instance_bytes());
    if (!c) {
        return NULL;
    }
    c->env = instanceEnvironment;
    c->log = logMessage;
    snprintf(c->name, sizeof(c->name), "%s", instanceName ? instanceName : TC_FMU_ID);
    c->logging = loggingOn ? 1 : 0;
    load_start(c);
    return c;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    tc_instance *c = (tc_instance *)instance;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!c || c->d.phase != TC_PHASE_INSTANTIATED) {
        return c ? fail(c, "fmi3EnterInitializationMode: expected the instantiated state")
                 : fmi3Error;
    }
    c->d.t0 = startTime;
    c->d.time = startTime;
    c->d.phase = TC_PHASE_INIT;
    c->d.dirty = 1;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    tc_instance *c = (tc_instance *)instance;
    fmi3Status st;
    if (!c || c->d.phase != TC_PHASE_INIT) {
        return c ? fail(c, "fmi3ExitInitializationMode: expected initialization mode")
                 : fmi3Error;
    }
    c->d.dirty = 1;
    st = refresh(c);
    if (st == fmi3OK) {
        c->d.phase = TC_PHASE_STEP; /* co-simulation without event mode: step mode */
        c->d.dirty = 1;
    }
    return st;
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    tc_instance *c = (tc_instance *)instance;
    if (!c) {
        return fmi3Error;
    }
    c->d.phase = TC_PHASE_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    tc_instance *c = (tc_instance *)instance;
    if (!c) {
        return fmi3Error;
    }
    load_start(c);
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    tc_instance *c = (tc_instance *)instance;
    size_t i;
    fmi3Status st;
    if (!c || c->d.phase == TC_PHASE_ERROR) {
        return fmi3Error;
    }
    if (nValues != nValueReferences) {
        return count_mismatch(c, "fmi3GetFloat64", nValueReferences, nValues);
    }
    st = refresh(c);
    if (st != fmi3OK) {
        return st;
    }
    for (i = 0; i < nValueReferences; ++i) {
        const fmi3ValueReference vr = valueReferences[i];
        if (vr == TC_VR_TIME) {
            values[i] = c->d.time;
            continue;
        }
        if (vr >= (fmi3ValueReference)TC_NR) {
            snprintf(c->msg, TC_MSG_LEN, "fmi3GetFloat64: unknown value reference %lu",
                     (unsigned long)vr);
            return fail(c, c->msg);
        }
        values[i] = c->d.r[vr];
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    tc_instance *c = (tc_instance *)instance;
    size_t i;
    if (!c || c->d.phase == TC_PHASE_ERROR) {
        return fmi3Error;
    }
    if (nValues != nValueReferences) {
        return count_mismatch(c, "fmi3SetFloat64", nValueReferences, nValues);
    }
    for (i = 0; i < nValueReferences; ++i) {
        const fmi3ValueReference vr = valueReferences[i];
        const char *why = vr < (fmi3ValueReference)TC_NR ? set_refusal(c, tc_real_kind[vr])
                          : vr == TC_VR_TIME             ? set_refusal(c, -1)
                                                         : "unknown";
        if (why) {
            snprintf(c->msg, TC_MSG_LEN, "fmi3SetFloat64: value reference %lu: %s",
                     (unsigned long)vr, why);
            return fail(c, c->msg);
        }
        c->d.r[vr] = values[i];
    }
    c->d.dirty = 1;
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Boolean values[], size_t nValues)
{
    tc_instance *c = (tc_instance *)instance;
    size_t i;
    if (!c) {
        return fmi3Error;
    }
    if (nValues != nValueReferences) {
        return count_mismatch(c, "fmi3GetBoolean", nValueReferences, nValues);
    }
    for (i = 0; i < nValueReferences; ++i) {
        const int j = bool_index(valueReferences[i]);
        if (j < 0) {
            snprintf(c->msg, TC_MSG_LEN, "fmi3GetBoolean: unknown value reference %lu",
                     (unsigned long)valueReferences[i]);
            return fail(c, c->msg);
        }
        values[i] = c->d.b[j] ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Boolean values[], size_t nValues)
{
    tc_instance *c = (tc_instance *)instance;
    size_t i;
    if (!c || c->d.phase == TC_PHASE_ERROR) {
        return fmi3Error;
    }
    if (nValues != nValueReferences) {
        return count_mismatch(c, "fmi3SetBoolean", nValueReferences, nValues);
    }
    for (i = 0; i < nValueReferences; ++i) {
        const int j = bool_index(valueReferences[i]);
        const char *why = j >= 0 ? set_refusal(c, TC_KIND_PARAMETER) : "unknown";
        if (why) {
            snprintf(c->msg, TC_MSG_LEN, "fmi3SetBoolean: value reference %lu: %s",
                     (unsigned long)valueReferences[i], why);
            return fail(c, c->msg);
        }
        c->d.b[j] = values[i] ? 1 : 0;
    }
    c->d.dirty = 1;
    return fmi3OK;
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
                   : fail((tc_instance *)instance, "fmi3Get" #T ": no " #T " variables");     \
    }                                                                                         \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],  \
                          size_t nValueReferences, const fmi3##T values[], size_t nValues)    \
    {                                                                                         \
        (void)valueReferences;                                                                \
        (void)values;                                                                         \
        (void)nValues;                                                                        \
        return nValueReferences == 0                                                          \
                   ? fmi3OK                                                                   \
                   : fail((tc_instance *)instance, "fmi3Set" #T ": no " #T " variables");     \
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
                                 : fail((tc_instance *)instance, "fmi3GetBinary: no Binary");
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
                                 : fail((tc_instance *)instance, "fmi3SetBinary: no Binary");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    tc_instance *c = (tc_instance *)instance;
    unsigned char *s;
    if (!c || !FMUState) {
        return fmi3Error;
    }
    s = (unsigned char *)(*FMUState ? *FMUState : malloc(state_bytes()));
    if (!s) {
        return fail(c, "fmi3GetFMUState: out of memory");
    }
    memcpy(s, &c->d, sizeof(tc_data));
    memcpy(s + sizeof(tc_data), c->model, model_doubles() * sizeof(double));
    *FMUState = s;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    tc_instance *c = (tc_instance *)instance;
    const unsigned char *s = (const unsigned char *)FMUState;
    if (!c || !s) {
        return fmi3Error;
    }
    memcpy(&c->d, s, sizeof(tc_data));
    memcpy(c->model, s + sizeof(tc_data), model_doubles() * sizeof(double));
    return fmi3OK;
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
    if (!instance || !size) {
        return fmi3Error;
    }
    *size = state_bytes();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    tc_instance *c = (tc_instance *)instance;
    if (!c || !FMUState || size < state_bytes()) {
        return c ? fail(c, "fmi3SerializeFMUState: buffer smaller than the state") : fmi3Error;
    }
    memcpy(serializedState, FMUState, state_bytes());
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    tc_instance *c = (tc_instance *)instance;
    if (!c || !FMUState || size != state_bytes()) {
        return c ? fail(c, "fmi3DeserializeFMUState: the size is not that of this FMU's state")
                 : fmi3Error;
    }
    if (!*FMUState) {
        *FMUState = malloc(state_bytes());
        if (!*FMUState) {
            return fail(c, "fmi3DeserializeFMUState: out of memory");
        }
    }
    memcpy(*FMUState, serializedState, size);
    return fmi3OK;
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    tc_instance *c = (tc_instance *)instance;
    /* only reached from event mode, which this FMU does not have */
    return c && c->d.phase == TC_PHASE_STEP
               ? fmi3OK
               : fail(c, "fmi3EnterStepMode: no event mode (step mode follows initialization)");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    tc_instance *c = (tc_instance *)instance;
    const double t = currentCommunicationPoint, H = communicationStepSize;
    fmi3Status st;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!c || c->d.phase != TC_PHASE_STEP) {
        return c ? fail(c, "fmi3DoStep: expected step mode (after fmi3ExitInitializationMode, "
                           "before fmi3Terminate, no earlier error)")
                 : fmi3Error;
    }
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = c->d.time;
    if (!(H > 0.0) || fabs(t - c->d.time) > 1e-9 * (1.0 + fabs(t))) {
        snprintf(c->msg, TC_MSG_LEN,
                 "fmi3DoStep: expected the communication point %.17g and a step > 0, got "
                 "%.17g and %.17g", c->d.time, t, H);
        return fail(c, c->msg);
    }
    st = refresh(c);
    if (st != fmi3OK) {
        return st;
    }
    c->msg[0] = '\0';
    if (tc_model_do_step(c->model, &c->d, t, H, c->msg, TC_MSG_LEN) != 0) {
        *terminateSimulation = fmi3True;
        return model_error(c);
    }
    c->d.time = t + H;
    c->d.dirty = 1;
    *lastSuccessfulTime = c->d.time;
    return fmi3OK;
}

/* The functions of fmi3_unsupported.c log their refusal through this instance. */
fmi3Status tc_fmi3_refuse(fmi3Instance instance, const char *what);
fmi3Status tc_fmi3_refuse(fmi3Instance instance, const char *what)
{
    tc_instance *c = (tc_instance *)instance;
    if (c) {
        snprintf(c->msg, TC_MSG_LEN, "%s: not provided by this co-simulation FMU", what);
        return fail(c, c->msg);
    }
    return fmi3Error;
}
