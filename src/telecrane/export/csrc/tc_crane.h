/* tc_crane.h - the 5-DOF telescopic boom crane model (Tuan & Duong 2022, Appendix) in C99.
 *
 * A transliteration of telecrane.crane.kernels (the numba kernels), tested against them to
 * 1e-12 relative.  Every function takes the packed parameter vector p[TC_CRANE_NPACKED], laid
 * out exactly as telecrane's CraneModel(...).packed:
 *
 *    0 mp  1 lt  2 lb  3 mt  4 mb  5 Jt  6 Jb  7 kp  8 bp  9 kl  10 bl  11 ke  12 be  13 Rh
 *    14 Jh  15 a  16 d  17 n  18 k  19 gamma  20 lam  21 g
 *    22 b2_corrected (1/0)  23 luff_input geometric (1/0)  24 wind_map geometric (1/0)
 *    25 phi0  26 psi0  27 q0  28 s0  29 lls  30 les  31 T0  32 ll(psi0)   (spring references)
 *
 * Equations:  M(q) qdd + b .* qdot + G(q) + F(q, qdot) = Q.
 * State x = [phi, psi, q, s, theta, phi_dot, psi_dot, q_dot, s_dot, theta_dot] (rad, m, rad/s,
 * m/s); inputs u = [Mh, Fl, Fe] (N m, N, N); wind = [wB, wC, wp] (N); fault (3) is added to
 * Q on (phi, psi, q).  No validation (s > 0 is the caller's business), no allocation, no state.
 * Matrices are row-major.
 */
#ifndef TC_CRANE_H
#define TC_CRANE_H

#include "tc_real.h"

#define TC_CRANE_NPACKED 33

#ifdef __cplusplus
extern "C" {
#endif

/* M(q) (5 x 5, row-major) into M[25]. */
void tc_crane_mass_matrix(const tc_real p[], const tc_real q[5], tc_real M[25]);

/* Coefficient vector b (5), gravity G (5) and nonlinear term F (5). */
void tc_crane_terms(const tc_real p[], const tc_real q[5], const tc_real dq[5], tc_real b[5],
                    tc_real G[5], tc_real F[5]);

/* Q (5) = Jua u + wind map (wind = [wB, wC, wp]) + fault (3, on phi, psi, q). */
void tc_crane_generalized_force(const tc_real p[], const tc_real q[5], const tc_real dq[5],
                                const tc_real u[3], const tc_real wind[3],
                                const tc_real fault[3], tc_real Q[5]);

/* dx/dt (10) for the state x (10) under the total generalised force Q (5). */
void tc_crane_rhs(const tc_real p[], const tc_real x[10], const tc_real Q[5], tc_real dx[10]);

/* Reduced dynamics (9)-(13): Meq (3 x 3, row-major), L_nom (3) = Ba dqa + Beq dqu + Geq + Feq,
 * Jua (3, the diagonal of the input map). */
void tc_crane_reduced(const tc_real p[], const tc_real q[5], const tc_real dq[5],
                      tc_real Meq[9], tc_real Lnom[3], tc_real Jua[3]);

/* Weq (3) of eq. (14): the wind reduced onto the actuated coordinates. */
void tc_crane_weq(const tc_real p[], const tc_real q[5], const tc_real wind[3], tc_real out[3]);

#ifdef __cplusplus
}
#endif

#endif /* TC_CRANE_H */
