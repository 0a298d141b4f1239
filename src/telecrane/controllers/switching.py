"""Switching functions (Remark 1) and a chattering measure of the control inputs.

Remark 1 of the paper: the discontinuous ``eta sgn(e)`` (and the SMC's ``K sgn(s)``) may
cause chattering; it can be replaced by a boundary layer or a sigmoid. Every switching
controller takes ``switching=`` one of :data:`SWITCHING` and a ``boundary`` width ``phi``
(in the units of the sliding variable: rad/s for the drum and luff channels, m/s for the
extension; a scalar or one value per channel):

=========  ==================================  =====================================
name       function of the sliding variable s   limit as phi -> 0
=========  ==================================  =====================================
sign       ``sgn(s)`` (numpy.sign, sgn 0 = 0)   (itself; ``boundary`` must be None)
sat        ``clip(s / phi, -1, 1)``             sgn(s) for s != 0, 0 at s = 0
tanh       ``tanh(s / phi)``                    sgn(s)
sigmoid    ``s / (|s| + phi)``                  sgn(s)
=========  ==================================  =====================================

(``sigmoid`` is the rational sigmoid common in sliding-mode practice; the logistic
``2/(1 + exp(-s/phi)) - 1`` equals ``tanh(s/(2 phi))`` and so is already covered by ``tanh``.)
All four are odd, bounded by 1 in magnitude, and zero at s = 0.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import ArrayLike

from telecrane.errors import ConfigError

#: Valid names of the switching function, in the order of their integer codes.
SWITCHING: tuple[str, ...] = ("sign", "sat", "tanh", "sigmoid")

#: Boundary width used when a smooth switching function is chosen and ``boundary`` is None.
DEFAULT_BOUNDARY: float = 0.01


def switching_code(kind: str) -> int:
    """Integer code of a switching function (for the compiled kernels)."""
    try:
        return SWITCHING.index(kind)
    except ValueError:
        raise ConfigError(f"switching: expected one of {list(SWITCHING)}, got {kind!r}.") from None


def resolve_boundary(cls: str, kind: str, boundary: object) -> tuple[float, float, float] | None:
    """Validate ``boundary`` for the switching function ``kind``.

    Returns None for ``sign`` (which has no boundary; giving one is an error so it is never
    silently ignored) and a tuple of three positive widths otherwise (``None`` ->
    :data:`DEFAULT_BOUNDARY` on every channel, a scalar -> the same width on every channel).
    """
    switching_code(kind)
    if kind == "sign":
        if boundary is not None:
            raise ConfigError(
                f"{cls}.boundary: the 'sign' switching function has no boundary layer, got "
                f"boundary={boundary!r}; choose switching='sat', 'tanh' or 'sigmoid' to use a "
                f"boundary, or leave boundary=None."
            )
        return None
    if boundary is None:
        return (DEFAULT_BOUNDARY,) * 3
    arr = np.asarray(boundary, dtype=float)
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or not np.all(arr > 0):
        raise ConfigError(
            f"{cls}.boundary: expected a positive width (scalar or 3 values, in the units of "
            f"the sliding variable), got {boundary!r}."
        )
    return tuple(float(v) for v in arr)  # type: ignore[return-value]


def switch(s: ArrayLike, kind: str = "sign", boundary: ArrayLike | None = None) -> np.ndarray:
    """Evaluate a switching function elementwise (NumPy reference).

    Parameters
    ----------
    s : array_like, shape (n,)
        Sliding variable(s).
    kind : {"sign", "sat", "tanh", "sigmoid"}
        The function (see the module table).
    boundary : float or array_like, shape (n,), optional
        Boundary width phi > 0 (ignored only by ``sign``, which refuses a value).

    Returns
    -------
    ndarray
        Values in [-1, 1], zero where ``s == 0``.
    """
    s = np.asarray(s, dtype=float)
    switching_code(kind)
    if kind == "sign":
        if boundary is not None:
            raise ConfigError("switch: 'sign' takes no boundary; pass boundary=None.")
        return np.sign(s)
    phi = DEFAULT_BOUNDARY if boundary is None else np.asarray(boundary, dtype=float)
    if np.any(np.asarray(phi) <= 0):
        raise ConfigError(f"switch: expected boundary > 0, got {boundary!r}.")
    if kind == "sat":
        return np.clip(s / phi, -1.0, 1.0)
    if kind == "tanh":
        return np.tanh(s / phi)
    return s / (np.abs(s) + phi)


@numba.njit(cache=True)
def switch_scalar_nb(code: int, s: float, phi: float) -> float:
    """Compiled twin of :func:`switch` for one value (``code`` from :func:`switching_code`)."""
    if code == 0:
        if s > 0.0:
            return 1.0
        if s < 0.0:
            return -1.0
        return 0.0 * s  # keeps NaN a NaN, like numpy.sign
    if code == 1:
        r = s / phi
        if r > 1.0:
            return 1.0
        if r < -1.0:
            return -1.0
        return r
    if code == 2:
        return np.tanh(s / phi)
    return s / (abs(s) + phi)


# The chattering measures are signal measures, not control laws: their one home is
# telecrane.signals (telecrane.metrics uses them too); re-exported here for the
# controllers' public API.
from telecrane.signals import (  # noqa: E402
    chattering_index,
    highpass_power,
    total_variation_rate,
)

__all__ = [
    "DEFAULT_BOUNDARY",
    "SWITCHING",
    "chattering_index",
    "highpass_power",
    "resolve_boundary",
    "switch",
    "switch_scalar_nb",
    "switching_code",
    "total_variation_rate",
]
