/* tc_fmu_core.c - the FMI-version independent part of the telecrane FMUs (tc_fmu_core.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#define TC_FMU_DEFINE_TABLES
#include "tc_fmu_core.h"

static size_t model_doubles(void) { return tc_model_size() / sizeof(double) + 1; }

size_t tc_core_instance_bytes(size_t head) { return head + model_doubles() * sizeof(double); }

/* bytes of the flat FMU state: the data and the model block */
static size_t state_bytes(void) { return sizeof(tc_data) + model_doubles() * sizeof(double); }

static void load_start(tc_core *c)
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

void tc_core_init(tc_core *c, size_t head, const char *name, int logging,
                  void (*report)(tc_core *c, const char *msg),
                  void *(*alloc)(tc_core *c, size_t bytes), const char *why_not_settable,
                  const char *why_fixed)
{
    c->report = report;
    c->alloc = alloc;
    c->why_not_settable = why_not_settable;
    c->why_fixed = why_fixed;
    snprintf(c->name, sizeof(c->name), "%s", name ? name : TC_FMU_ID);
    c->logging = logging ? 1 : 0;
    c->model = (double *)(void *)((unsigned char *)c + head);
    load_start(c);
}

int tc_core_fail(tc_core *c, const char *msg)
{
    if (c) {
        c->report(c, msg);
    }
    return TC_ERROR;
}

int tc_core_refuse(tc_core *c, const char *fn, const char *msg)
{
    if (!c) {
        return TC_ERROR;
    }
    snprintf(c->msg, TC_MSG_LEN, "%s: %s", fn, msg);
    return tc_core_fail(c, c->msg);
}

static int model_error(tc_core *c)
{
    c->d.phase = TC_PHASE_ERROR;
    return tc_core_fail(c, c->msg);
}

/* bring calculated values up to date before they are read */
static int refresh(tc_core *c)
{
    int rc = 0;
    if (!c->d.dirty) {
        return TC_OK;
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
    return TC_OK;
}

int tc_core_set_logging(tc_core *c, int on)
{
    if (!c) {
        return TC_ERROR;
    }
    c->logging = on ? 1 : 0;
    return TC_OK;
}

int tc_core_exit_init(tc_core *c, const char *wrong_phase)
{
    int st;
    if (!c || c->d.phase != TC_PHASE_INIT) {
        return tc_core_fail(c, wrong_phase);
    }
    c->d.dirty = 1;
    st = refresh(c);
    if (st == TC_OK) {
        c->d.phase = TC_PHASE_STEP; /* co-simulation without event mode: step mode */
        c->d.dirty = 1;
    }
    return st;
}

int tc_core_terminate(tc_core *c)
{
    if (!c) {
        return TC_ERROR;
    }
    c->d.phase = TC_PHASE_TERMINATED;
    return TC_OK;
}

int tc_core_reset(tc_core *c)
{
    if (!c) {
        return TC_ERROR;
    }
    load_start(c);
    return TC_OK;
}

int tc_core_usable(const tc_core *c)
{
    return !c || c->d.phase == TC_PHASE_ERROR ? TC_ERROR : TC_OK;
}

int tc_core_begin_get(tc_core *c) { return tc_core_usable(c) == TC_OK ? refresh(c) : TC_ERROR; }

int tc_core_end_set(tc_core *c, int st)
{
    if (st == TC_OK) {
        c->d.dirty = 1;
    }
    return st;
}

static int unknown(tc_core *c, const char *fn, unsigned long vr)
{
    snprintf(c->msg, TC_MSG_LEN, "%s: unknown value reference %lu", fn, vr);
    return tc_core_fail(c, c->msg);
}

int tc_core_refuse_set(tc_core *c, const char *fn, unsigned long vr, const char *why)
{
    snprintf(c->msg, TC_MSG_LEN, "%s: value reference %lu: %s", fn, vr, why);
    return tc_core_fail(c, c->msg);
}

/* may a variable of kind TC_KIND_* be set in the current phase? (NULL: yes) */
static const char *set_refusal(const tc_core *c, int kind)
{
    if (kind == TC_KIND_INPUT) {
        return NULL;
    }
    if (kind != TC_KIND_PARAMETER) {
        return c->why_not_settable;
    }
    if (c->d.phase != TC_PHASE_INSTANTIATED && c->d.phase != TC_PHASE_INIT) {
        return c->why_fixed;
    }
    return NULL;
}

int tc_core_get_real(tc_core *c, const char *fn, unsigned long vr, double *v)
{
    if (vr >= (unsigned long)TC_NR) {
        return unknown(c, fn, vr);
    }
    *v = c->d.r[vr];
    return TC_OK;
}

int tc_core_set_real(tc_core *c, const char *fn, unsigned long vr, double v)
{
    const char *why = vr < (unsigned long)TC_NR ? set_refusal(c, tc_real_kind[vr]) : "unknown";
    if (why) {
        return tc_core_refuse_set(c, fn, vr, why);
    }
    c->d.r[vr] = v;
    return TC_OK;
}

/* is vr a Boolean value reference? (TC_NB may be 0) */
static int bool_vr_ok(unsigned long vr, unsigned long first)
{
#if TC_NB > 0
    return vr >= first && vr - first < (unsigned long)TC_NB;
#else
    (void)vr;
    (void)first;
    return 0;
#endif
}

int tc_core_get_bool(tc_core *c, const char *fn, unsigned long vr, unsigned long first, int *v)
{
    if (!bool_vr_ok(vr, first)) {
        return unknown(c, fn, vr);
    }
    *v = c->d.b[vr - first];
    return TC_OK;
}

int tc_core_set_bool(tc_core *c, const char *fn, unsigned long vr, unsigned long first, int v)
{
    const char *why = bool_vr_ok(vr, first) ? set_refusal(c, TC_KIND_PARAMETER) : "unknown";
    if (why) {
        return tc_core_refuse_set(c, fn, vr, why);
    }
    c->d.b[vr - first] = v ? 1 : 0;
    return TC_OK;
}

int tc_core_step(tc_core *c, const char *fn, double t, double H, int *model_failed)
{
    int st;
    *model_failed = 0;
    if (!(H > 0.0) || fabs(t - c->d.time) > 1e-9 * (1.0 + fabs(t))) {
        snprintf(c->msg, TC_MSG_LEN,
                 "%s: expected the communication point %.17g and a step > 0, got %.17g and %.17g",
                 fn, c->d.time, t, H);
        return tc_core_fail(c, c->msg);
    }
    st = refresh(c);
    if (st != TC_OK) {
        return st;
    }
    c->msg[0] = '\0';
    if (tc_model_do_step(c->model, &c->d, t, H, c->msg, TC_MSG_LEN) != 0) {
        *model_failed = 1;
        return model_error(c);
    }
    c->d.time = t + H;
    c->d.dirty = 1;
    return TC_OK;
}

int tc_core_get_state(tc_core *c, const char *fn, void **state)
{
    unsigned char *s;
    if (!c || !state) {
        return TC_ERROR;
    }
    s = (unsigned char *)(*state ? *state : c->alloc(c, state_bytes()));
    if (!s) {
        return tc_core_refuse(c, fn, "out of memory");
    }
    memcpy(s, &c->d, sizeof(tc_data));
    memcpy(s + sizeof(tc_data), c->model, model_doubles() * sizeof(double));
    *state = s;
    return TC_OK;
}

int tc_core_set_state(tc_core *c, const void *state)
{
    const unsigned char *s = (const unsigned char *)state;
    if (!c || !s) {
        return TC_ERROR;
    }
    memcpy(&c->d, s, sizeof(tc_data));
    memcpy(c->model, s + sizeof(tc_data), model_doubles() * sizeof(double));
    return TC_OK;
}

int tc_core_state_size(const tc_core *c, size_t *size)
{
    if (!c || !size) {
        return TC_ERROR;
    }
    *size = state_bytes();
    return TC_OK;
}

int tc_core_serialize(tc_core *c, const char *fn, const void *state, void *out, size_t size)
{
    if (!c || !state || size < state_bytes()) {
        return tc_core_refuse(c, fn, "buffer smaller than the state");
    }
    memcpy(out, state, state_bytes());
    return TC_OK;
}

int tc_core_deserialize(tc_core *c, const char *fn, const void *in, size_t size, void **state)
{
    if (!c || !state || size != state_bytes()) {
        return tc_core_refuse(c, fn, "the size is not that of this FMU's state");
    }
    if (!*state) {
        *state = c->alloc(c, state_bytes());
        if (!*state) {
            return tc_core_refuse(c, fn, "out of memory");
        }
    }
    memcpy(*state, in, size);
    return TC_OK;
}
