/* tc_plant.h - wind pulse (62), actuator faults (8) and the RK4 step of the disturbed plant.
 *
 * The C twins of telecrane.disturbances.wind_force_nb / fault_force_nb and of
 * telecrane.simulation.plant.plant_f_nb / rk4_step_nb.  pw[5] = WindPulse.packed,
 * pf[24] = ActuatorFaults.for_model(model).packed, p = CraneModel.packed.
 */
#ifndef TC_PLANT_H
#define TC_PLANT_H

#include "tc_crane.h"

#ifdef __cplusplus
extern "C" {
#endif

/* [wB, wC, wp] (3) at time t: the amplitudes pw[0..2] on [pw[3], pw[4]), else zero. */
void tc_wind_force(const tc_real pw[], tc_real t, tc_real out[3]);

/* The additive generalised fault force (3) on (phi, psi, q) at (t, q, dq, u). */
void tc_fault_force(const tc_real pf[], tc_real t, const tc_real q[5], const tc_real dq[5],
                    const tc_real u[3], tc_real out[3]);

/* dx/dt (10) of the disturbed plant under the held input u (3). */
void tc_plant_f(const tc_real p[], const tc_real pw[], const tc_real pf[], tc_real t,
                const tc_real x[10], const tc_real u[3], tc_real dx[10]);

/* One classical RK4 step of size h from (t, x) with u held; x (10) updated in place. */
void tc_plant_rk4_step(const tc_real p[], const tc_real pw[], const tc_real pf[], tc_real t,
                       tc_real x[10], const tc_real u[3], tc_real h);

#ifdef __cplusplus
}
#endif

#endif /* TC_PLANT_H */
