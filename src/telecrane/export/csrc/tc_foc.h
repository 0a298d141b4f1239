/* tc_foc.h - the robust FOC core (24) with the exact lumped term: the oracle (twin of
 * foc_step_nb).  It is given the TRUE plant, wind and faults of the scenario (baked in). */
#ifndef TC_FOC_H
#define TC_FOC_H

#include "tc_law.h"

typedef struct {
    tc_fo_params fo;     /* the shared core, with fo.p = the TRUE plant */
    const tc_real *pw;   /* true wind pulse (TC_WIND_NPACKED) */
    const tc_real *pf;   /* true actuator faults (TC_FAULT_NPACKED) */
} tc_foc_params;

#ifdef __cplusplus
extern "C" {
#endif

/* One oracle sample k at time t: u (3), info (6) = [e, -H]; returns 0 or 1 (k beyond n_max). */
int tc_law_foc_step(const tc_foc_params *P, const tc_fo_mem *m, long k, tc_real t,
                    const tc_real x[10], tc_real u[3], tc_real info[6]);

#ifdef __cplusplus
}
#endif

#endif /* TC_FOC_H */
