"""Compiled (Numba) kernels of the crane model; the NumPy reference is `telecrane.crane.model`.

All kernels take the packed parameter vector ``p = CraneModel(...).packed`` (1-D float64, layout
below), read their inputs from float64 arrays and write their outputs into caller-owned arrays;
nothing is allocated on the heap. They do no validation: the Python API (`CraneModel`) checks
shapes, finiteness and s > 0 before anything reaches them.

Equations (docs/model.md, section 3; Appendix of the paper)::

    M(q) qdd + b .* qdot + G(q) + F(q, qdot) = Q

``M qdd = Q - h`` (h = b .* qdot + G + F) is solved with the block structure of M
(m12 = m13 = m14 = m15 = m45 = 0, Muu = diag(m44, m55)): the Schur complement
``Meq = Maa - Mau Muu^-1 Mua`` (eq. 10) gives the actuated accelerations from a 2x2 solve, then
``qdd_u = Muu^-1 (r_u - Mua qdd_a)``. This is exact linear algebra, not an approximation.

Packed layout (indices are module constants, ``N_PACKED`` entries)::

    0 mp  1 lt  2 lb  3 mt  4 mb  5 Jt  6 Jb  7 kp  8 bp  9 kl  10 bl  11 ke  12 be  13 Rh
    14 Jh  15 a  16 d  17 n  18 k  19 gamma  20 lam  21 g
    22 b2_corrected (1/0)  23 luff_input geometric (1/0)  24 wind_map geometric (1/0)
    25 phi0  26 psi0  27 q0  28 s0  29 lls  30 les  31 T0  32 ll(psi0)   (spring references)
"""

from __future__ import annotations

import math

import numba

__all__ = [
    "N_PACKED",
    "generalized_force_nb",
    "mass_matrix_nb",
    "reduced_nb",
    "rhs_nb",
    "terms_nb",
    "weq_nb",
]

I_MP, I_LT, I_LB, I_MT, I_MB, I_JT, I_JB = 0, 1, 2, 3, 4, 5, 6
I_KP, I_BP, I_KL, I_BL, I_KE, I_BE = 7, 8, 9, 10, 11, 12
I_RH, I_JH, I_A, I_D, I_N, I_K, I_GAMMA, I_LAM, I_G = 13, 14, 15, 16, 17, 18, 19, 20, 21
I_B2C, I_LUFFGEO, I_WINDGEO = 22, 23, 24
I_PHI0, I_PSI0, I_Q0, I_S0, I_LLS, I_LES, I_T0, I_LL0 = 25, 26, 27, 28, 29, 30, 31, 32
N_PACKED = 33


@numba.njit(cache=True, inline="always")
def _mass_entries(p, psi, qq, s, th):
    mp = p[I_MP]
    L = 0.5 * (p[I_LT] + p[I_LB]) + qq
    Lt = 0.5 * p[I_LB] + qq
    k = p[I_K]
    S = math.sin(th - psi)
    C = math.cos(th - psi)
    m11 = p[I_JH]
    m22 = (
        p[I_JT] + p[I_JB] + 0.25 * p[I_MB] * p[I_LB] ** 2 + mp * (L * L + k * k) + p[I_MT] * Lt * Lt
    )
    m23 = mp * k
    m24 = mp * (k * S - L * C)
    m25 = mp * s * (k * C + L * S)
    m33 = mp + p[I_MT]
    m34 = mp * S
    m35 = mp * s * C
    m44 = mp
    m55 = mp * s * s
    return m11, m22, m23, m24, m25, m33, m34, m35, m44, m55


@numba.njit(cache=True, inline="always")
def _arm(p, psi):
    """(ll(psi), dll/dpsi) of the luffing cylinder."""
    n = p[I_N]
    d = p[I_D]
    beta = p[I_GAMMA] - p[I_LAM] + psi
    ll = math.sqrt(n * n + d * d - 2.0 * n * d * math.cos(beta))
    return ll, n * d * math.sin(beta) / ll


@numba.njit(cache=True, inline="always")
def _bgf(p, phi, psi, qq, s, th, dphi, dpsi, dqq, ds, dth):
    """The 15 scalars b1..b5, g1..g5, f1..f5 of the Appendix (docs/model.md, section 3)."""
    mp = p[I_MP]
    lt = p[I_LT]
    lb = p[I_LB]
    mt = p[I_MT]
    kp = p[I_KP]
    bp = p[I_BP]
    Rh = p[I_RH]
    a = p[I_A]
    k = p[I_K]
    g = p[I_G]
    T0 = p[I_T0]
    L = 0.5 * (lt + lb) + qq
    Lt = 0.5 * lb + qq
    S = math.sin(th - psi)
    C = math.cos(th - psi)
    ll, arm = _arm(p, psi)
    xi = Rh * (phi - p[I_PHI0]) + a * (s - p[I_S0]) + (qq - p[I_Q0])
    c2q = 2.0 * (mp + mt) if p[I_B2C] != 0.0 else (2.0 * mt + mp)

    b1 = bp * Rh * Rh
    b2 = (mp * lt + (mp + mt) * lb + c2q * qq) * dqq + p[I_BL] * arm * arm
    b3 = bp + p[I_BE]
    b4 = bp * a * a
    b5 = 2.0 * mp * s * ds

    g1 = Rh * T0
    g2 = (mp * L + 0.5 * p[I_MB] * lb + mt * Lt) * g * math.cos(psi)
    g3 = (mp + mt) * g * math.sin(psi) + T0
    g4 = a * T0 - mp * g * math.cos(th)
    g5 = mp * g * s * math.sin(th)

    f1 = bp * Rh * (a * ds + dqq) + kp * Rh * xi
    f2 = (
        2.0 * mp * ds * dth * (L * S + k * C)
        + mp * s * dth * dth * (L * C - k * S)
        + mp * k * g * math.sin(psi)
        + p[I_KL] * (p[I_LLS] + ll - p[I_LL0]) * arm
    )
    f3 = (
        p[I_KE] * (p[I_LES] + qq - p[I_Q0])
        + kp * xi
        + bp * (Rh * dphi + a * ds)
        - (mp * L + mt * Lt) * dpsi * dpsi
        + mp * (2.0 * ds * dth * C - s * dth * dth * S)
    )
    f4 = (
        bp * a * (Rh * dphi + dqq)
        + kp * a * xi
        - mp * (k * dpsi * dpsi + 2.0 * dqq * dpsi) * C
        - mp * L * dpsi * dpsi * S
        - mp * s * dth * dth
    )
    f5 = mp * s * dpsi * ((2.0 * dqq + k * dpsi) * S - L * dpsi * C)
    return b1, b2, b3, b4, b5, g1, g2, g3, g4, g5, f1, f2, f3, f4, f5


@numba.njit(cache=True, inline="always")
def _h(p, phi, psi, qq, s, th, dphi, dpsi, dqq, ds, dth):
    """h = b .* qdot + G + F (5 scalars)."""
    b1, b2, b3, b4, b5, g1, g2, g3, g4, g5, f1, f2, f3, f4, f5 = _bgf(
        p, phi, psi, qq, s, th, dphi, dpsi, dqq, ds, dth
    )
    return (
        b1 * dphi + g1 + f1,
        b2 * dpsi + g2 + f2,
        b3 * dqq + g3 + f3,
        b4 * ds + g4 + f4,
        b5 * dth + g5 + f5,
    )


@numba.njit(cache=True, inline="always")
def _wind_gen(p, psi, qq, s, th, wB, wC, wp):
    """Generalised wind force (5 scalars) for the printed or the geometric map."""
    if p[I_WINDGEO] != 0.0:
        L = 0.5 * (p[I_LT] + p[I_LB]) + qq
        Lt = 0.5 * p[I_LB] + qq
        sp = math.sin(psi)
        cp = math.cos(psi)
        w2 = -wB * 0.5 * p[I_LB] * sp - wC * Lt * sp + wp * (p[I_K] * cp - L * sp)
        return 0.0, w2, (wC + wp) * cp, wp * math.sin(th), wp * s * math.cos(th)
    return 0.0, -wB * math.sin(psi), wC * math.cos(psi), 0.0, wp * s * math.cos(th)


@numba.njit(cache=True, inline="always")
def _jua2(p, psi):
    if p[I_LUFFGEO] != 0.0:
        return _arm(p, psi)[1]
    return math.cos(psi)


@numba.njit(cache=True)
def mass_matrix_nb(p, q, out):
    """Write M(q) (5, 5) into ``out``."""
    m11, m22, m23, m24, m25, m33, m34, m35, m44, m55 = _mass_entries(p, q[1], q[2], q[3], q[4])
    for i in range(5):
        for j in range(5):
            out[i, j] = 0.0
    out[0, 0] = m11
    out[1, 1] = m22
    out[1, 2] = m23
    out[2, 1] = m23
    out[1, 3] = m24
    out[3, 1] = m24
    out[1, 4] = m25
    out[4, 1] = m25
    out[2, 2] = m33
    out[2, 3] = m34
    out[3, 2] = m34
    out[2, 4] = m35
    out[4, 2] = m35
    out[3, 3] = m44
    out[4, 4] = m55


@numba.njit(cache=True)
def terms_nb(p, q, dq, b_out, G_out, F_out):
    """Write the coefficient vector b (5,), gravity G (5,) and nonlinear F (5,)."""
    r = _bgf(p, q[0], q[1], q[2], q[3], q[4], dq[0], dq[1], dq[2], dq[3], dq[4])
    for i in range(5):
        b_out[i] = r[i]
        G_out[i] = r[5 + i]
        F_out[i] = r[10 + i]


@numba.njit(cache=True)
def generalized_force_nb(p, q, dq, u, wind, fault, out):
    """Q (5,) = input map Jua u + wind map (wind = [wB, wC, wp]) + fault (3,) on (phi, psi, q)."""
    w1, w2, w3, w4, w5 = _wind_gen(p, q[1], q[2], q[3], q[4], wind[0], wind[1], wind[2])
    out[0] = u[0] + w1 + fault[0]
    out[1] = u[1] * _jua2(p, q[1]) + w2 + fault[1]
    out[2] = u[2] + w3 + fault[2]
    out[3] = w4
    out[4] = w5


@numba.njit(cache=True)
def rhs_nb(p, x, Q, out):
    """dx/dt (10,) for the state x (10,) under the total generalised force Q (5,)."""
    phi, psi, qq, s, th = x[0], x[1], x[2], x[3], x[4]
    dphi, dpsi, dqq, ds, dth = x[5], x[6], x[7], x[8], x[9]
    m11, m22, m23, m24, m25, m33, m34, m35, m44, m55 = _mass_entries(p, psi, qq, s, th)
    h1, h2, h3, h4, h5 = _h(p, phi, psi, qq, s, th, dphi, dpsi, dqq, ds, dth)
    r1 = Q[0] - h1
    r2 = Q[1] - h2
    r3 = Q[2] - h3
    r4 = Q[3] - h4
    r5 = Q[4] - h5
    # Schur complement on the unactuated block (Muu diagonal): eq. (10)
    k24 = m24 / m44
    k25 = m25 / m55
    k34 = m34 / m44
    k35 = m35 / m55
    e22 = m22 - k24 * m24 - k25 * m25
    e23 = m23 - k24 * m34 - k25 * m35
    e33 = m33 - k34 * m34 - k35 * m35
    ra2 = r2 - k24 * r4 - k25 * r5
    ra3 = r3 - k34 * r4 - k35 * r5
    det = e22 * e33 - e23 * e23
    a2 = (e33 * ra2 - e23 * ra3) / det
    a3 = (e22 * ra3 - e23 * ra2) / det
    out[0] = dphi
    out[1] = dpsi
    out[2] = dqq
    out[3] = ds
    out[4] = dth
    out[5] = r1 / m11
    out[6] = a2
    out[7] = a3
    out[8] = (r4 - m24 * a2 - m34 * a3) / m44
    out[9] = (r5 - m25 * a2 - m35 * a3) / m55


@numba.njit(cache=True)
def reduced_nb(p, q, dq, Meq_out, Lnom_out, Jua_out):
    """Reduced dynamics (9)-(13): Meq (3, 3), L_nom (3,), Jua (3,).

    L_nom = Ba dqa + Beq dqu + Geq + Feq (the nominal lumped term of eq. 44).
    """
    phi, psi, qq, s, th = q[0], q[1], q[2], q[3], q[4]
    m11, m22, m23, m24, m25, m33, m34, m35, m44, m55 = _mass_entries(p, psi, qq, s, th)
    h1, h2, h3, h4, h5 = _h(p, phi, psi, qq, s, th, dq[0], dq[1], dq[2], dq[3], dq[4])
    k24 = m24 / m44
    k25 = m25 / m55
    k34 = m34 / m44
    k35 = m35 / m55
    Meq_out[0, 0] = m11
    Meq_out[0, 1] = 0.0
    Meq_out[0, 2] = 0.0
    Meq_out[1, 0] = 0.0
    Meq_out[2, 0] = 0.0
    Meq_out[1, 1] = m22 - k24 * m24 - k25 * m25
    e23 = m23 - k24 * m34 - k25 * m35
    Meq_out[1, 2] = e23
    Meq_out[2, 1] = e23
    Meq_out[2, 2] = m33 - k34 * m34 - k35 * m35
    Lnom_out[0] = h1
    Lnom_out[1] = h2 - k24 * h4 - k25 * h5
    Lnom_out[2] = h3 - k34 * h4 - k35 * h5
    Jua_out[0] = 1.0
    Jua_out[1] = _jua2(p, psi)
    Jua_out[2] = 1.0


@numba.njit(cache=True)
def weq_nb(p, q, wind, out):
    """Weq (3,) of eq. (14): the wind reduced onto the actuated coordinates."""
    psi, qq, s, th = q[1], q[2], q[3], q[4]
    _, _, _, m24, m25, _, m34, m35, m44, m55 = _mass_entries(p, psi, qq, s, th)
    w1, w2, w3, w4, w5 = _wind_gen(p, psi, qq, s, th, wind[0], wind[1], wind[2])
    out[0] = w1
    out[1] = w2 - (m24 / m44) * w4 - (m25 / m55) * w5
    out[2] = w3 - (m34 / m44) * w4 - (m35 / m55) * w5
