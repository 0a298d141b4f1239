/* tc_fmu_core.h - the part of the telecrane FMUs that does not depend on the FMI version.
 *
 * fmi2_cs.c (FMI 2.0) and fmi3_cs.c (FMI 3.0) keep only their version's API surface and call
 * this core (tc_fmu_core.c) for the rest: instance set-up and start values, the state machine
 * (instantiated -> initialization mode -> step mode -> terminated, error), value access by
 * value reference with the causality checks of the generated tc_fmu_vars.h, stepping the model
 * of tc_fmu_model.h, the flat FMU state.  The functions return TC_OK or TC_ERROR, whose values
 * are those of fmi2OK / fmi3OK and fmi2Error / fmi3Error; errors are logged through report.
 */
#ifndef TC_FMU_CORE_H
#define TC_FMU_CORE_H

#include <stddef.h>

#include "tc_fmu_model.h"

#define TC_MSG_LEN 512

enum { TC_OK = 0, TC_ERROR = 3 };

typedef struct tc_core tc_core;

/* The first member of each wrapper's instance (so an instance pointer is a tc_core pointer). */
struct tc_core {
    void (*report)(tc_core *c, const char *msg); /* logs an error line with the FMI logger */
    void *(*alloc)(tc_core *c, size_t bytes);    /* the FMI allocator (FMU states) */
    const char *why_not_settable;                /* refusal for outputs, constants, ... */
    const char *why_fixed;                       /* refusal for parameters after init */
    char name[128];
    int logging;
    char msg[TC_MSG_LEN];
    tc_data d;
    double *model; /* tc_model_size() bytes (double-aligned), after the wrapper's instance */
};

/* bytes to allocate for a wrapper instance of head bytes followed by the model block */
size_t tc_core_instance_bytes(size_t head);

/* set up c (the model block follows the head bytes of the instance) with the start values */
void tc_core_init(tc_core *c, size_t head, const char *name, int logging,
                  void (*report)(tc_core *c, const char *msg),
                  void *(*alloc)(tc_core *c, size_t bytes), const char *why_not_settable,
                  const char *why_fixed);

/* log msg as an error (unless c is NULL) and return TC_ERROR */
int tc_core_fail(tc_core *c, const char *msg);
/* fn: msg as a logged error, after the prefix "fn: " */
int tc_core_refuse(tc_core *c, const char *fn, const char *msg);

int tc_core_set_logging(tc_core *c, int on);
int tc_core_exit_init(tc_core *c, const char *wrong_phase);
int tc_core_terminate(tc_core *c);
int tc_core_reset(tc_core *c);

/* TC_OK if c is not NULL and had no error (before setting values) */
int tc_core_usable(const tc_core *c);
/* before reading Reals: usable, and the calculated values brought up to date */
int tc_core_begin_get(tc_core *c);
/* after setting values with status st: the outputs are to be recalculated */
int tc_core_end_set(tc_core *c, int st);

/* one value by value reference; fn names the FMI function in messages.  Booleans have the value
 * references first .. first + TC_NB - 1. */
int tc_core_get_real(tc_core *c, const char *fn, unsigned long vr, double *v);
int tc_core_set_real(tc_core *c, const char *fn, unsigned long vr, double v);
int tc_core_get_bool(tc_core *c, const char *fn, unsigned long vr, unsigned long first, int *v);
int tc_core_set_bool(tc_core *c, const char *fn, unsigned long vr, unsigned long first, int v);
/* the refusal of setting value reference vr (why: the reason) */
int tc_core_refuse_set(tc_core *c, const char *fn, unsigned long vr, const char *why);

/* advance from the communication point t by H (in step mode); *model_failed: the model's step
 * failed (not the arguments or the outputs before it) */
int tc_core_step(tc_core *c, const char *fn, double t, double H, int *model_failed);

/* The flat FMU state (the data and the model block, from c->alloc); fn names the FMI function
 * in messages.  Get: into *state (allocated if NULL); set: from state; size: the serialized
 * bytes; serialize: state into out[size]; deserialize: in[size] into *state (allocated if
 * NULL). */
int tc_core_get_state(tc_core *c, const char *fn, void **state);
int tc_core_set_state(tc_core *c, const void *state);
int tc_core_state_size(const tc_core *c, size_t *size);
int tc_core_serialize(tc_core *c, const char *fn, const void *state, void *out, size_t size);
int tc_core_deserialize(tc_core *c, const char *fn, const void *in, size_t size, void **state);

#endif /* TC_FMU_CORE_H */
