"""Why a closed loop stopped early: one :class:`Divergence` enum, its checks and its messages.

The compiled kernels return the enum's integer values (numba types an ``IntEnum`` member as an
``int64``), so the same codes come out of the fused sampled loop, the NumPy engines and the
Gymnasium environment. The words of every reason live in one table, :data:`_TEXT`, keyed by the
enum: a long form for a simulation result's ``message`` (:func:`run_message`) and a short form
for an episode's ``info["status"]`` (:func:`episode_reason`).

The bounds are those of :class:`telecrane.scenario.DivergenceBounds`; the kernels take its
``packed`` layout ``[theta_max, psi_min, psi_max, s_min, q_min, q_max]``.
"""

from __future__ import annotations

import enum
import math
from typing import NamedTuple, Protocol

import numba
import numpy as np

from telecrane.crane.model import STATE_NAMES

__all__ = ["Divergence", "check_bounds", "check_bounds_nb", "episode_reason", "run_message"]


class Divergence(enum.IntEnum):
    """Reason code of a run or an episode that stopped (``OK``: it did not).

    The values are fixed: compiled kernels return them and saved results were written with
    them. 1-5 and 8 are state checks (:func:`check_bounds_nb`); 6 and 7 are the simulator's own.
    """

    OK = 0
    """Inside every bound."""
    NONFINITE_STATE = 1
    """An entry of the state is NaN or infinite."""
    ROPE_LENGTH = 2
    """Rope length ``s <= s_min``."""
    SWING = 3
    """Swing ``|theta| > theta_max``."""
    LUFF_LOW = 4
    """Luff angle ``psi < psi_min``."""
    LUFF_HIGH = 5
    """Luff angle ``psi > psi_max``."""
    NONFINITE_U = 6
    """The controller returned a non-finite input."""
    MODEL_REJECTED = 7
    """The NumPy plant model raised :class:`telecrane.errors.ModelError` on a stage state."""
    EXTENSION = 8
    """Boom extension ``q`` outside ``[q_min, q_max]``."""


class _Bounds(Protocol):
    """What the messages read of a bounds object (:class:`~telecrane.scenario.DivergenceBounds`)."""

    theta_max: float
    psi_min: float
    psi_max: float
    s_min: float
    q_min: float
    q_max: float


class _Text(NamedTuple):
    run: str
    """Long form, after ``"diverged at t = ... s: "`` in a result's message."""
    episode: str
    """Short form, after ``"diverged: "`` in an episode's status."""


_LUFF_RUN = (
    "luff psi = {psi:.6g} rad ({psi_deg:.4g} deg) outside [{b.psi_min:.6g}, {b.psi_max:.6g}] rad"
)

#: The words of every reason, keyed by the enum (fields: the state's entries by name, their
#: degrees, ``nonfinite``, ``b`` the bounds, ``u`` and ``extra``).
_TEXT: dict[Divergence, _Text] = {
    Divergence.NONFINITE_STATE: _Text(
        "non-finite state ({nonfinite})", "non-finite state ({nonfinite_names})"
    ),
    Divergence.ROPE_LENGTH: _Text(
        "rope length s = {s:.6g} m <= {b.s_min:g} m (the rope went through zero)",
        "rope length s = {s:.6g} m <= {b.s_min:g} m",
    ),
    Divergence.SWING: _Text(
        "swing theta = {theta:.6g} rad ({theta_deg:.4g} deg) beyond the bound |theta| <= "
        "{b.theta_max:.6g} rad",
        "swing |theta| = {abs_theta_deg:.4g} deg > {theta_max_deg:.4g} deg",
    ),
    Divergence.LUFF_LOW: _Text(_LUFF_RUN, "luff psi = {psi_deg:.4g} deg < {psi_min_deg:.4g} deg"),
    Divergence.LUFF_HIGH: _Text(_LUFF_RUN, "luff psi = {psi_deg:.4g} deg > {psi_max_deg:.4g} deg"),
    Divergence.EXTENSION: _Text(
        "boom extension q = {q:.6g} m outside [{b.q_min:.6g}, {b.q_max:.6g}] m",
        "boom extension q = {q:.6g} m outside [{b.q_min:g}, {b.q_max:g}] m",
    ),
    Divergence.NONFINITE_U: _Text(
        "the controller returned a non-finite input u = {u}",
        "the input u = {u} is non-finite",
    ),
    Divergence.MODEL_REJECTED: _Text(
        "the plant model rejected a state ({extra})", "the plant model rejected a state ({extra})"
    ),
}


def _fields(x: np.ndarray, bounds: _Bounds, u: object, extra: str) -> dict[str, object]:
    """The named values the templates of :data:`_TEXT` may use."""
    bad = [i for i in range(10) if not math.isfinite(x[i])]
    return {
        **{name: x[i] for i, name in enumerate(STATE_NAMES[:5])},
        "psi_deg": math.degrees(x[1]),
        "theta_deg": math.degrees(x[4]),
        "abs_theta_deg": abs(math.degrees(x[4])),
        "nonfinite": ", ".join(f"{STATE_NAMES[i]} = {x[i]!r}" for i in bad),
        "nonfinite_names": ", ".join(STATE_NAMES[i] for i in bad) or "division by zero",
        "b": bounds,
        "theta_max_deg": math.degrees(bounds.theta_max),
        "psi_min_deg": math.degrees(bounds.psi_min),
        "psi_max_deg": math.degrees(bounds.psi_max),
        "u": u,
        "extra": extra,
    }


def run_message(
    code: int, t: float, x: np.ndarray, bounds: _Bounds, u: object = None, extra: str = ""
) -> str:
    """A result's message for reason ``code`` at time ``t`` [s] and state ``x`` (10,).

    ``"ok"`` for :attr:`Divergence.OK`; else ``"diverged at t = ... s: "`` and the reason with
    the offending value and its bound. ``u`` is shown for ``NONFINITE_U``, ``extra`` (the
    model's error) for ``MODEL_REJECTED``.
    """
    code = Divergence(code)
    if code is Divergence.OK:
        return "ok"
    text = _TEXT[code].run.format(**_fields(x, bounds, u, extra))
    return f"diverged at t = {t:.6g} s: {text}"


def episode_reason(code: int, x: np.ndarray, bounds: _Bounds) -> str:
    """The short reason of an episode's end (after ``"diverged: "``), bounds in degrees."""
    return _TEXT[Divergence(code)].episode.format(**_fields(x, bounds, None, ""))


@numba.njit(cache=True)
def check_bounds_nb(x, bounds):
    """The :class:`Divergence` code of a state ``x`` (10,) against packed ``bounds`` (6,).

    ``bounds = [theta_max, psi_min, psi_max, s_min, q_min, q_max]``
    (:attr:`telecrane.scenario.DivergenceBounds.packed`). The first failing check wins, in the
    order non-finite, rope, swing, luff low, luff high, extension.
    """
    for i in range(10):
        if not math.isfinite(x[i]):
            return Divergence.NONFINITE_STATE
    if not x[3] > bounds[3]:
        return Divergence.ROPE_LENGTH
    if abs(x[4]) > bounds[0]:
        return Divergence.SWING
    if x[1] < bounds[1]:
        return Divergence.LUFF_LOW
    if x[1] > bounds[2]:
        return Divergence.LUFF_HIGH
    if x[2] < bounds[4] or x[2] > bounds[5]:
        return Divergence.EXTENSION
    return Divergence.OK


def check_bounds(x: np.ndarray, b: _Bounds) -> Divergence:
    """:func:`check_bounds_nb` on a bounds object, in NumPy (the reference engines' check)."""
    if not np.all(np.isfinite(x)):
        return Divergence.NONFINITE_STATE
    if not x[3] > b.s_min:
        return Divergence.ROPE_LENGTH
    if abs(x[4]) > b.theta_max:
        return Divergence.SWING
    if x[1] < b.psi_min:
        return Divergence.LUFF_LOW
    if x[1] > b.psi_max:
        return Divergence.LUFF_HIGH
    if x[2] < b.q_min or x[2] > b.q_max:
        return Divergence.EXTENSION
    return Divergence.OK
