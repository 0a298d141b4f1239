/* tc_fmu_model.h - the interface between the generic FMI wrappers (fmi2_cs.c for FMI 2.0,
 * fmi3_cs.c for FMI 3.0) and one kind of telecrane FMU (fmu_plant.c, fmu_controller.c,
 * fmu_closed_loop.c).
 *
 * The wrapper owns the variables (tc_data: every Real and Boolean by value reference, from the
 * generated tc_fmu_vars.h) and the FMI state machine; a model owns its integration state in a
 * block of tc_model_size() bytes.  Messages go into msg[len] (one line: what was expected, what
 * came, how to fix it); a non-zero return is an error the wrapper reports as fmi2Error.
 */
#ifndef TC_FMU_MODEL_H
#define TC_FMU_MODEL_H

#include <stddef.h>

#include "tc_fmu_vars.h"

typedef struct {
    double t0;     /* start time of the experiment [s] */
    double time;   /* current communication point [s] */
    int phase;     /* TC_PHASE_* */
    int dirty;     /* inputs or parameters changed since the model last updated its outputs */
    double r[TC_NR];
    int b[TC_NB > 0 ? TC_NB : 1];
} tc_data;

enum { TC_PHASE_INSTANTIATED, TC_PHASE_INIT, TC_PHASE_STEP, TC_PHASE_TERMINATED,
       TC_PHASE_ERROR };

/* bytes of the model's own state (copied as a whole by fmi2GetFMUstate / fmi3GetFMUState) */
size_t tc_model_size(void);

/* From the parameters in d: check them, set the initial state and the calculated parameters
 * and outputs at d->t0.  Called in initialization mode before values are read and at
 * fmi2/fmi3ExitInitializationMode; must be idempotent. */
int tc_model_setup(void *m, tc_data *d, char *msg, size_t len);

/* Make the outputs in d current at d->time (after inputs changed or a step). */
int tc_model_outputs(void *m, tc_data *d, char *msg, size_t len);

/* Advance from the communication point t (= d->time) by H > 0. */
int tc_model_do_step(void *m, tc_data *d, double t, double H, char *msg, size_t len);

#endif /* TC_FMU_MODEL_H */
