/* tc_pid.c - the PID laws of tc_pid.h (the one C source of both). */
#include "tc_pid.h"
#include "tc_crane.h"

void tc_law_pid_step(const tc_pid_params *P, const tc_pid_mem *m, long k, const tc_real x[10],
                     tc_real u[3], tc_real info[6])
{
    tc_real Meq[9], Lnom[3], Jua[3], nu[3], xi[10 + TC_PID_MAX_INT];
    const tc_real *q = x;
    const tc_real *dq = x + 5;
    const int nx = 10 + P->n_int;
    int i, j;
    tc_crane_reduced(P->p, q, dq, Meq, Lnom, Jua);
    for (i = 0; i < 5; ++i) {
        xi[i] = q[i] - P->qd[i];
        xi[5 + i] = dq[i];
    }
    for (j = 0; j < P->n_int; ++j) {
        const tc_real sig = xi[P->int_lo + j];
        if (k == 0) {
            m->integral[j] = TC_R(0.0);
        } else {
            m->integral[j] += TC_R(0.5) * P->Ts * (m->prev[j] + sig);
        }
        m->prev[j] = sig;
        xi[10 + j] = m->integral[j];
    }
    for (i = 0; i < 3; ++i) {
        tc_real acc = TC_R(0.0);
        for (j = 0; j < nx; ++j) {
            acc += P->Kx[nx * i + j] * xi[j];
        }
        nu[i] = -acc;
    }
    for (i = 0; i < 3; ++i) {
        const tc_real *Mi = Meq + 3 * i;
        u[i] = (Lnom[i] + Mi[0] * nu[0] + Mi[1] * nu[1] + Mi[2] * nu[2]) / Jua[i];
        info[i] = xi[i];
        info[3 + i] = TC_R(0.0);
    }
}
