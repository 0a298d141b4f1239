"""Small compiled helpers shared by the controllers' @njit step functions (private)."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def solve3_nb(A: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """Solve the 3x3 system ``A out = b`` by Gaussian elimination with partial pivoting.

    Writes into ``out``; no allocation (the matrix is copied into locals).
    """
    a00, a01, a02 = A[0, 0], A[0, 1], A[0, 2]
    a10, a11, a12 = A[1, 0], A[1, 1], A[1, 2]
    a20, a21, a22 = A[2, 0], A[2, 1], A[2, 2]
    b0, b1, b2 = b[0], b[1], b[2]
    # pivot column 0
    if abs(a10) > abs(a00) and abs(a10) >= abs(a20):
        a00, a01, a02, b0, a10, a11, a12, b1 = a10, a11, a12, b1, a00, a01, a02, b0
    elif abs(a20) > abs(a00):
        a00, a01, a02, b0, a20, a21, a22, b2 = a20, a21, a22, b2, a00, a01, a02, b0
    if a10 != 0.0:
        m = a10 / a00
        a11 -= m * a01
        a12 -= m * a02
        b1 -= m * b0
    if a20 != 0.0:
        m = a20 / a00
        a21 -= m * a01
        a22 -= m * a02
        b2 -= m * b0
    # pivot column 1
    if abs(a21) > abs(a11):
        a11, a12, b1, a21, a22, b2 = a21, a22, b2, a11, a12, b1
    if a21 != 0.0:
        m = a21 / a11
        a22 -= m * a12
        b2 -= m * b1
    x2 = b2 / a22
    x1 = (b1 - a12 * x2) / a11
    x0 = (b0 - a01 * x1 - a02 * x2) / a00
    out[0] = x0
    out[1] = x1
    out[2] = x2


@numba.njit(cache=True)
def rbf_nb(z: np.ndarray, c: np.ndarray, inv2b2: np.ndarray, out: np.ndarray) -> None:
    """Gaussian nodes of eq. (48): ``out_j = exp(-sum_i (z_i - c_j)^2 / (2 b_j^2))``."""
    for j in range(c.shape[0]):
        acc = 0.0
        for i in range(z.shape[0]):
            d = z[i] - c[j]
            acc += d * d
        out[j] = np.exp(-acc * inv2b2[j])
