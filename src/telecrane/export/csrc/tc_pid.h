/* tc_pid.h - both PIDs: (59) as printed and the stabilised PID (twin of pid_step_nb):
 * Ua = Jua^-1 [L_nom + Meq nu], nu = -Kx [ea, eu, dqa, dqu, I], I the trapezoidal integral
 * of n_int signals of f = [ea, eu] starting at int_lo. */
#ifndef TC_PID_H
#define TC_PID_H

#include "tc_law.h"

#define TC_PID_MAX_INT 5

typedef struct {
    const tc_real *p;    /* packed nominal crane parameters */
    tc_real qd[5];
    const tc_real *Kx;   /* 3 x (10 + n_int), row-major */
    tc_real Ts;
    int int_lo;          /* first integrated entry of f (0: ea, 3: eu) */
    int n_int;           /* number of integrals (<= TC_PID_MAX_INT) */
} tc_pid_params;

typedef struct {
    tc_real *integral;   /* (n_int) */
    tc_real *prev;       /* (n_int) integrated signal at the previous sample */
} tc_pid_mem;

#ifdef __cplusplus
extern "C" {
#endif

/* One PID sample k: u (3), info (6) = [ea, 0, 0, 0]. */
void tc_law_pid_step(const tc_pid_params *P, const tc_pid_mem *m, long k, const tc_real x[10],
                     tc_real u[3], tc_real info[6]);

#ifdef __cplusplus
}
#endif

#endif /* TC_PID_H */
