/* tc_fmu_params.h - from the FMU's parameter values to the packed vectors of the crane plant.
 *
 * The C twins of what Python does before a run: CraneParams validation, the static
 * deformations (63)-(64), the initial state of Section 4.1, the spring references,
 * CraneModel(params, options).packed, WindPulse.packed, ActuatorFaults.for_model(model).packed
 * and holding_inputs (telecrane.crane.operating_point).  Tested against those Python paths
 * (tests/export/test_fmu_plant_c.py).  No allocation, no global state.
 *
 * Flat parameter arrays (the FMU keeps its variables contiguously in this order):
 *   crane[TC_FMU_NCRANE]  the Table 1 values in the field order of telecrane's CraneParams:
 *       mp lt lb mt mb Jt Jb kp bp kl bl ke be Rh Jh a d n k gamma lam eta g h0 r m
 *       phi0 psi0 q0 s0                                       (SI units, angles in rad)
 *   opts[TC_FMU_NOPTS]    model readings (0/1): b2_corrected, spring_ref 'nominal',
 *                         luff_input 'geometric', wind_map 'geometric'
 *   wind[TC_FMU_NWIND]    qw, A[3], k[3], c[3], n[3], chi[3], t_on, t_off, scale    (eq. 62)
 *   fault[TC_FMU_NFAULT]  delta[3], rate[3], t_on[3], t_off[3], luff_loss, phi1[3], phi3[3]
 *                         (eq. 8; the reading 'efficiency80' is a separate 0/1 flag)
 */
#ifndef TC_FMU_PARAMS_H
#define TC_FMU_PARAMS_H

#include <stddef.h>

#include "tc_crane.h"

#ifdef TC_FLOAT
#error "the telecrane FMUs are built in double precision (drop -DTC_FLOAT)"
#endif

#define TC_FMU_NCRANE 30
#define TC_FMU_NOPTS 4
#define TC_FMU_NWIND 19
#define TC_FMU_NFAULT 19
#define TC_FMU_NPW 5
#define TC_FMU_NPF 24

#ifdef __cplusplus
extern "C" {
#endif

/* 0 if the Table 1 values satisfy the constraints of CraneParams, else 1 with a one-line
 * reason in msg[len]. */
int tc_fmu_check_crane(const double crane[], char *msg, size_t len);

/* 0 if the wind and fault data are admissible (finite, rates > 0, windows ordered), else 1. */
int tc_fmu_check_disturbances(const double wind[], const double fault[], char *msg, size_t len);

/* Static deformations (q_bar, s_bar) [m] of eqs. (64) and (63) (no wind at t = 0). */
void tc_fmu_static_deformations(const double crane[], double *q_bar, double *s_bar);

/* The paper's initial state x(0) = [phi0, psi0, q0 - q_bar, s0 + s_bar, 0, 0, ...] (10). */
void tc_fmu_initial_state(const double crane[], double x0[10]);

/* The packed crane vector p[TC_CRANE_NPACKED] (= CraneModel(params, options).packed). */
void tc_fmu_pack_crane(const double crane[], const int opts[], double p[]);

/* The packed wind pw[5] = [wB, wC, wp, t_on, t_off] (= WindPulse.packed); on = 0: no wind. */
void tc_fmu_pack_wind(const double wind[], int on, double pw[]);

/* pf[24] = ActuatorFaults(...).for_model(model).packed; on = 0: ActuatorFaults.none(). */
void tc_fmu_pack_faults(const double fault[], int efficiency80, int on, const double crane[],
                        const int opts[], double pf[]);

/* Inputs [Mh, Fl, Fe] that hold the actuated coordinates at rest at x0 (L_nom / Jua, dq = 0). */
void tc_fmu_holding_inputs(const double p[], const double x0[10], double u[3]);

#ifdef __cplusplus
}
#endif

#endif /* TC_FMU_PARAMS_H */
