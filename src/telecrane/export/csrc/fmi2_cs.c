/* fmi2_cs.c - the generic FMI 2.0 co-simulation wrapper of the telecrane FMUs.
 *
 * Implements every function of tc_fmi2.h: the FMI 2.0 API surface (callbacks, logging, value
 * reference types, status codes) on the version-independent core of tc_fmu_core.h (instance
 * set-up, state machine, value access with causality checks, stepping, the flat FMU state).
 * Model exchange, Integer and String variables are not provided (fmi2Error).
 */
#include <string.h>

#include "tc_fmi2.h"
#include "tc_fmu_core.h"

typedef struct {
    tc_core core; /* first: a tc_instance pointer is a tc_core pointer */
    fmi2CallbackFunctions cb;
} tc_instance;

#define CORE(comp) ((tc_core *)(comp))

/* The message is passed as the logger's format with '%' doubled: importers whose logger does
 * not format (fmpy reads the format string only) and those that do both show the text. */
static void report(tc_core *core, const char *msg)
{
    const tc_instance *c = (const tc_instance *)core;
    char buf[2 * TC_MSG_LEN];
    size_t i = 0;
    if (!c->cb.logger) {
        return;
    }
    for (; *msg && i + 2 < sizeof(buf); ++msg) {
        if (*msg == '%') {
            buf[i++] = '%';
        }
        buf[i++] = *msg;
    }
    buf[i] = '\0';
    c->cb.logger(c->cb.componentEnvironment, core->name, fmi2Error, "logStatusError", buf);
}

static void *alloc(tc_core *core, size_t bytes)
{
    return ((const tc_instance *)core)->cb.allocateMemory(1, bytes);
}

static fmi2Status fail(fmi2Component comp, const char *msg)
{
    return (fmi2Status)tc_core_fail(CORE(comp), msg);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    return (fmi2Status)tc_core_set_logging(CORE(comp), loggingOn);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    tc_instance *c;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) {
        return NULL;
    }
    if (fmuType != fmi2CoSimulation || !fmuGUID || strcmp(fmuGUID, TC_FMU_GUID) != 0) {
        if (functions->logger) {
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError",
                              fmuType != fmi2CoSimulation
                                  ? "expected fmi2CoSimulation: this FMU has no model exchange"
                                  : "the GUID does not match " TC_FMU_GUID
                                    " (a modelDescription.xml of another build?)");
        }
        return NULL;
    }
    c = (tc_instance *)functions->allocateMemory(1, tc_core_instance_bytes(sizeof(tc_instance)));
    if (!c) {
        return NULL;
    }
    memcpy((void *)&c->cb, functions, sizeof(c->cb));
    tc_core_init(&c->core, sizeof(tc_instance), instanceName, loggingOn, report, alloc,
                 "only parameters and inputs can be set (this is an output, a calculated "
                 "parameter or a constant)",
                 "parameters are fixed: set them before fmi2ExitInitializationMode");
    return c;
}

void fmi2FreeInstance(fmi2Component comp)
{
    tc_instance *c = (tc_instance *)comp;
    if (c) {
        c->cb.freeMemory(c);
    }
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    tc_core *c = CORE(comp);
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!c || c->d.phase != TC_PHASE_INSTANTIATED) {
        return fail(c, "fmi2SetupExperiment: expected it right after fmi2Instantiate");
    }
    c->d.t0 = startTime;
    c->d.time = startTime;
    c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp)
{
    tc_core *c = CORE(comp);
    if (!c || c->d.phase != TC_PHASE_INSTANTIATED) {
        return fail(c, "fmi2EnterInitializationMode: expected the instantiated state");
    }
    c->d.phase = TC_PHASE_INIT;
    c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp)
{
    return (fmi2Status)tc_core_exit_init(
        CORE(comp), "fmi2ExitInitializationMode: expected initialization mode");
}

fmi2Status fmi2Terminate(fmi2Component comp) { return (fmi2Status)tc_core_terminate(CORE(comp)); }

fmi2Status fmi2Reset(fmi2Component comp) { return (fmi2Status)tc_core_reset(CORE(comp)); }

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    tc_core *c = CORE(comp);
    size_t i;
    int st = tc_core_begin_get(c);
    for (i = 0; st == TC_OK && i < nvr; ++i) {
        st = tc_core_get_real(c, "fmi2GetReal", vr[i], &value[i]);
    }
    return (fmi2Status)st;
}

fmi2Status fmi2GetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    tc_core *c = CORE(comp);
    size_t i;
    int b = 0, st = c ? TC_OK : TC_ERROR;
    for (i = 0; st == TC_OK && i < nvr; ++i) {
        st = tc_core_get_bool(c, "fmi2GetBoolean", vr[i], 0, &b);
        if (st == TC_OK) {
            value[i] = b ? fmi2True : fmi2False;
        }
    }
    return (fmi2Status)st;
}

fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fail(comp, "fmi2GetInteger: no Integer variables");
}

fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fail(comp, "fmi2GetString: no String variables");
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    tc_core *c = CORE(comp);
    size_t i;
    int st = tc_core_usable(c);
    for (i = 0; st == TC_OK && i < nvr; ++i) {
        st = tc_core_set_real(c, "fmi2SetReal", vr[i], value[i]);
    }
    return (fmi2Status)tc_core_end_set(c, st);
}

fmi2Status fmi2SetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    tc_core *c = CORE(comp);
    size_t i;
    int st = tc_core_usable(c);
    for (i = 0; st == TC_OK && i < nvr; ++i) {
        st = tc_core_set_bool(c, "fmi2SetBoolean", vr[i], 0, value[i]);
    }
    return (fmi2Status)tc_core_end_set(c, st);
}

fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fail(comp, "fmi2SetInteger: no Integer variables");
}

fmi2Status fmi2SetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fail(comp, "fmi2SetString: no String variables");
}

fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *state)
{
    return (fmi2Status)tc_core_get_state(CORE(comp), "fmi2GetFMUstate", state);
}

fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate state)
{
    return (fmi2Status)tc_core_set_state(CORE(comp), state);
}

fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *state)
{
    tc_instance *c = (tc_instance *)comp;
    if (!c || !state) {
        return fmi2Error;
    }
    if (*state) {
        c->cb.freeMemory(*state);
        *state = NULL;
    }
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate state, size_t *size)
{
    (void)state;
    return (fmi2Status)tc_core_state_size(CORE(comp), size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate state,
                                 fmi2Byte serializedState[], size_t size)
{
    return (fmi2Status)tc_core_serialize(CORE(comp), "fmi2SerializeFMUstate", state,
                                         serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *state)
{
    return (fmi2Status)tc_core_deserialize(CORE(comp), "fmi2DeSerializeFMUstate",
                                           serializedState, size, state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component comp,
                                        const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return fail(comp, "fmi2GetDirectionalDerivative: not provided");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component comp, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fail(comp, "fmi2SetRealInputDerivatives: inputs are held (ZOH)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component comp, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fail(comp, "fmi2GetRealOutputDerivatives: not provided");
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    tc_core *c = CORE(comp);
    int model_failed;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!c || c->d.phase != TC_PHASE_STEP) {
        return fail(c, "fmi2DoStep: expected step mode (after fmi2ExitInitializationMode, "
                       "before fmi2Terminate, no earlier error)");
    }
    return (fmi2Status)tc_core_step(c, "fmi2DoStep", currentCommunicationPoint,
                                    communicationStepSize, &model_failed);
}

fmi2Status fmi2CancelStep(fmi2Component comp)
{
    return fail(comp, "fmi2CancelStep: steps are synchronous");
}

fmi2Status fmi2GetStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return fail(comp, "fmi2GetStatus: steps are synchronous");
}

fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *value)
{
    tc_core *c = CORE(comp);
    if (!c || s != fmi2LastSuccessfulTime) {
        return fail(c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime");
    }
    *value = c->d.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return fail(comp, "fmi2GetIntegerStatus: not provided");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Boolean *value)
{
    if (!comp || s != fmi2Terminated) {
        return fail(comp, "fmi2GetBooleanStatus: only fmi2Terminated");
    }
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component comp, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return fail(comp, "fmi2GetStringStatus: not provided");
}
