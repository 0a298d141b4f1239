/* fmi2_cs.c - the generic FMI 2.0 co-simulation wrapper of the telecrane FMUs.
 *
 * Implements every function of tc_fmi2.h on top of the model interface of tc_fmu_model.h:
 * instance life cycle, the state machine (instantiated -> initialization mode -> step mode ->
 * terminated), value access by value reference with causality checks from the generated
 * tc_fmu_vars.h, FMU state get/set/serialize (one flat copy: no pointers inside), logging.
 * Model exchange, Integer and String variables are not provided (fmi2Error).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tc_fmi2.h"
#define TC_FMU_DEFINE_TABLES
#include "tc_fmu_model.h"

#define TC_MSG_LEN 512

typedef struct {
    fmi2CallbackFunctions cb;
    char name[128];
    int logging;
    char msg[TC_MSG_LEN];
    size_t model_size;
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

/* The message is passed as the logger's format with '%' doubled: importers whose logger does
 * not format (fmpy reads the format string only) and those that do both show the text. */
static void logmsg(tc_instance *c, fmi2Status st, const char *category, const char *msg)
{
    char buf[2 * TC_MSG_LEN];
    size_t i = 0;
    if (!c->cb.logger || !(c->logging || st >= fmi2Warning)) {
        return;
    }
    for (; *msg && i + 2 < sizeof(buf); ++msg) {
        if (*msg == '%') {
            buf[i++] = '%';
        }
        buf[i++] = *msg;
    }
    buf[i] = '\0';
    c->cb.logger(c->cb.componentEnvironment, c->name, st, category, buf);
}

static fmi2Status fail(tc_instance *c, const char *msg)
{
    if (c) {
        logmsg(c, fmi2Error, "logStatusError", msg);
    }
    return fmi2Error;
}

static fmi2Status model_error(tc_instance *c)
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
static fmi2Status refresh(tc_instance *c)
{
    int rc = 0;
    if (!c->d.dirty) {
        return fmi2OK;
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
    return fmi2OK;
}

/* is vr a Boolean value reference? (TC_NB may be 0) */
static int bool_vr_ok(fmi2ValueReference vr)
{
#if TC_NB > 0
    return vr < TC_NB;
#else
    (void)vr;
    return 0;
#endif
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    tc_instance *c = (tc_instance *)comp;
    (void)nCategories;
    (void)categories;
    if (!c) {
        return fmi2Error;
    }
    c->logging = loggingOn ? 1 : 0;
    return fmi2OK;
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
    c = (tc_instance *)functions->allocateMemory(1, instance_bytes());
    if (!c) {
        return NULL;
    }
    memcpy((void *)&c->cb, functions, sizeof(c->cb));
    snprintf(c->name, sizeof(c->name), "%s", instanceName ? instanceName : TC_FMU_ID);
    c->logging = loggingOn ? 1 : 0;
    c->model_size = tc_model_size();
    load_start(c);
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
    tc_instance *c = (tc_instance *)comp;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!c || c->d.phase != TC_PHASE_INSTANTIATED) {
        return c ? fail(c, "fmi2SetupExperiment: expected it right after fmi2Instantiate")
                 : fmi2Error;
    }
    c->d.t0 = startTime;
    c->d.time = startTime;
    c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp)
{
    tc_instance *c = (tc_instance *)comp;
    if (!c || c->d.phase != TC_PHASE_INSTANTIATED) {
        return c ? fail(c, "fmi2EnterInitializationMode: expected the instantiated state")
                 : fmi2Error;
    }
    c->d.phase = TC_PHASE_INIT;
    c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp)
{
    tc_instance *c = (tc_instance *)comp;
    fmi2Status st;
    if (!c || c->d.phase != TC_PHASE_INIT) {
        return c ? fail(c, "fmi2ExitInitializationMode: expected initialization mode")
                 : fmi2Error;
    }
    c->d.dirty = 1;
    st = refresh(c);
    if (st == fmi2OK) {
        c->d.phase = TC_PHASE_STEP;
        c->d.dirty = 1;
    }
    return st;
}

fmi2Status fmi2Terminate(fmi2Component comp)
{
    tc_instance *c = (tc_instance *)comp;
    if (!c) {
        return fmi2Error;
    }
    c->d.phase = TC_PHASE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component comp)
{
    tc_instance *c = (tc_instance *)comp;
    if (!c) {
        return fmi2Error;
    }
    load_start(c);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    tc_instance *c = (tc_instance *)comp;
    size_t i;
    fmi2Status st;
    if (!c || c->d.phase == TC_PHASE_ERROR) {
        return fmi2Error;
    }
    st = refresh(c);
    if (st != fmi2OK) {
        return st;
    }
    for (i = 0; i < nvr; ++i) {
        if (vr[i] >= TC_NR) {
            snprintf(c->msg, TC_MSG_LEN, "fmi2GetReal: unknown value reference %u", vr[i]);
            return fail(c, c->msg);
        }
        value[i] = c->d.r[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    tc_instance *c = (tc_instance *)comp;
    size_t i;
    if (!c) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        if (!bool_vr_ok(vr[i])) {
            snprintf(c->msg, TC_MSG_LEN, "fmi2GetBoolean: unknown value reference %u", vr[i]);
            return fail(c, c->msg);
        }
        value[i] = c->d.b[vr[i]] ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fail((tc_instance *)comp, "fmi2GetInteger: no Integer variables");
}

fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fail((tc_instance *)comp, "fmi2GetString: no String variables");
}

/* may variable vr (of kind tc_real_kind / tc_bool_kind) be set in the current phase? */
static const char *set_refusal(const tc_instance *c, int kind)
{
    if (kind == TC_KIND_INPUT) {
        return NULL;
    }
    if (kind != TC_KIND_PARAMETER) {
        return "only parameters and inputs can be set (this is an output, a calculated "
               "parameter or a constant)";
    }
    if (c->d.phase != TC_PHASE_INSTANTIATED && c->d.phase != TC_PHASE_INIT) {
        return "parameters are fixed: set them before fmi2ExitInitializationMode";
    }
    return NULL;
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    tc_instance *c = (tc_instance *)comp;
    size_t i;
    if (!c || c->d.phase == TC_PHASE_ERROR) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        const char *why = vr[i] < TC_NR ? set_refusal(c, tc_real_kind[vr[i]]) : "unknown";
        if (why) {
            snprintf(c->msg, TC_MSG_LEN, "fmi2SetReal: value reference %u: %s", vr[i], why);
            return fail(c, c->msg);
        }
        c->d.r[vr[i]] = value[i];
    }
    c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    tc_instance *c = (tc_instance *)comp;
    size_t i;
    if (!c || c->d.phase == TC_PHASE_ERROR) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; ++i) {
        const char *why = bool_vr_ok(vr[i]) ? set_refusal(c, TC_KIND_PARAMETER) : "unknown";
        if (why) {
            snprintf(c->msg, TC_MSG_LEN, "fmi2SetBoolean: value reference %u: %s", vr[i], why);
            return fail(c, c->msg);
        }
        c->d.b[vr[i]] = value[i] ? 1 : 0;
    }
    c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fail((tc_instance *)comp, "fmi2SetInteger: no Integer variables");
}

fmi2Status fmi2SetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    (void)vr;
    (void)value;
    return nvr == 0 ? fmi2OK : fail((tc_instance *)comp, "fmi2SetString: no String variables");
}

fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *state)
{
    tc_instance *c = (tc_instance *)comp;
    unsigned char *s;
    if (!c || !state) {
        return fmi2Error;
    }
    s = (unsigned char *)(*state ? *state : c->cb.allocateMemory(1, state_bytes()));
    if (!s) {
        return fail(c, "fmi2GetFMUstate: out of memory");
    }
    memcpy(s, &c->d, sizeof(tc_data));
    memcpy(s + sizeof(tc_data), c->model, model_doubles() * sizeof(double));
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate state)
{
    tc_instance *c = (tc_instance *)comp;
    const unsigned char *s = (const unsigned char *)state;
    if (!c || !s) {
        return fmi2Error;
    }
    memcpy(&c->d, s, sizeof(tc_data));
    memcpy(c->model, s + sizeof(tc_data), model_doubles() * sizeof(double));
    return fmi2OK;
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
    if (!comp || !size) {
        return fmi2Error;
    }
    *size = state_bytes();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate state,
                                 fmi2Byte serializedState[], size_t size)
{
    tc_instance *c = (tc_instance *)comp;
    if (!c || !state || size < state_bytes()) {
        return c ? fail(c, "fmi2SerializeFMUstate: buffer smaller than the state") : fmi2Error;
    }
    memcpy(serializedState, state, state_bytes());
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *state)
{
    tc_instance *c = (tc_instance *)comp;
    if (!c || !state || size != state_bytes()) {
        return c ? fail(c, "fmi2DeSerializeFMUstate: the size is not that of this FMU's state")
                 : fmi2Error;
    }
    if (!*state) {
        *state = c->cb.allocateMemory(1, state_bytes());
        if (!*state) {
            return fail(c, "fmi2DeSerializeFMUstate: out of memory");
        }
    }
    memcpy(*state, serializedState, size);
    return fmi2OK;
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
    return fail((tc_instance *)comp, "fmi2GetDirectionalDerivative: not provided");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component comp, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fail((tc_instance *)comp, "fmi2SetRealInputDerivatives: inputs are held (ZOH)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component comp, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fail((tc_instance *)comp, "fmi2GetRealOutputDerivatives: not provided");
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    tc_instance *c = (tc_instance *)comp;
    const double t = currentCommunicationPoint, H = communicationStepSize;
    fmi2Status st;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!c || c->d.phase != TC_PHASE_STEP) {
        return c ? fail(c, "fmi2DoStep: expected step mode (after fmi2ExitInitializationMode, "
                           "before fmi2Terminate, no earlier error)")
                 : fmi2Error;
    }
    if (!(H > 0.0) || fabs(t - c->d.time) > 1e-9 * (1.0 + fabs(t))) {
        snprintf(c->msg, TC_MSG_LEN,
                 "fmi2DoStep: expected the communication point %.17g and a step > 0, got "
                 "%.17g and %.17g", c->d.time, t, H);
        return fail(c, c->msg);
    }
    st = refresh(c);
    if (st != fmi2OK) {
        return st;
    }
    c->msg[0] = '\0';
    if (tc_model_do_step(c->model, &c->d, t, H, c->msg, TC_MSG_LEN) != 0) {
        return model_error(c);
    }
    c->d.time = t + H;
    c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component comp)
{
    return fail((tc_instance *)comp, "fmi2CancelStep: steps are synchronous");
}

fmi2Status fmi2GetStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Status *value)
{
    (void)s;
    (void)value;
    return fail((tc_instance *)comp, "fmi2GetStatus: steps are synchronous");
}

fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *value)
{
    tc_instance *c = (tc_instance *)comp;
    if (!c || s != fmi2LastSuccessfulTime) {
        return c ? fail(c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime") : fmi2Error;
    }
    *value = c->d.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return fail((tc_instance *)comp, "fmi2GetIntegerStatus: not provided");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Boolean *value)
{
    tc_instance *c = (tc_instance *)comp;
    if (!c || s != fmi2Terminated) {
        return c ? fail(c, "fmi2GetBooleanStatus: only fmi2Terminated") : fmi2Error;
    }
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component comp, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return fail((tc_instance *)comp, "fmi2GetStringStatus: not provided");
}
