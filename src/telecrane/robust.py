"""Uncertainty bounds and the switching gains they imply (``docs/controllers.md``).

With the nominal-model law ``Ua = Jua^-1 [L_nom + Lhat - Meq w]`` every actuated channel
obeys (alpha = 1)::

    e' = -lam e - eta sw(e) + (dhat - d),   d = Meq^-1 H                       (S)

with the lumped mismatch ``H`` of :mod:`telecrane.mismatch`. The sliding condition
``e e' < -lam e^2`` outside the boundary layer holds when ``eta_i >= sup |dhat_i - d_i|``:

- without an estimator (``dhat = 0``) that is ``eta_i >= d_max_i = sup |(Meq^-1 H)_i|`` over
  the operating envelope and the parameter ranges;
- with the observer-driven estimator of ``nfoc-robust`` (bandwidth ``omega``, critically damped
  bias node) the residual of a mismatch that drifts at the rate ``d'`` is
  ``|dhat - d| <= 2 |d'|_max / omega`` (the lag of a critically damped second-order tracker
  behind a ramp), so ``eta_i >= 2 d'_max_i / omega_i``. Steps (a gust or a fault switching on)
  are not covered by a rate bound: they cost a transient of e of about ``2 Delta d / omega``
  that the estimator removes within a few ``1/omega``.

Inside a boundary layer of width ``phi`` (``sat``) the sliding variable ends within
``|e_i| <= phi_i`` (eta above the bound), hence ``|ea_i| <= phi_i / lam_i`` at alpha = 1 when
the rho-coupling is zero; with the estimator the residual of a constant mismatch tends to zero
and so do e and ea. :func:`mismatch_bound` computes the bounds by evaluating ``H`` at the
corners of the parameter box over a Latin-hypercube sample of the operating envelope (states
and rates), with the wind at its largest intensity and the faults at their largest size, added
by the triangle inequality (a conservative bound).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from telecrane.errors import ConfigError
from telecrane.paper.setup import TABLE2

if TYPE_CHECKING:
    from telecrane.scenario import Scenario

__all__ = [
    "Envelope",
    "MismatchBound",
    "SwitchingGains",
    "mismatch_bound",
    "ranges_from_sweep",
    "switching_gains",
]


@dataclass(frozen=True)
class Envelope:
    """The operating envelope the bound is taken over (SI units, rad).

    Positions between the start and the target widened by ``pad`` of their span; the swing
    within ``+-theta``; every rate within ``+-rates``.
    """

    pad: float = 0.25
    """Relative widening of the [start, target] span of psi, q, s (-)."""
    theta: float = 0.1
    """Largest swing |theta| considered (rad)."""
    rates: tuple[float, ...] = (4.0, 0.15, 0.3, 1.0, 0.3)
    """Largest |rate| of [phi, psi, q, s, theta] (rad/s, rad/s, m/s, m/s, rad/s)."""
    accelerations: tuple[float, ...] = (4.0, 0.1, 0.3, 1.0, 0.5)
    """Largest |acceleration| of [phi, psi, q, s, theta] along a controlled motion
    (rad/s^2, m/s^2), for the drift rate of the mismatch."""

    def sample(self, x0: np.ndarray, ref: np.ndarray, n: int, seed: int) -> np.ndarray:
        """``n`` states (n, 10) of a Latin-hypercube sample of the envelope."""
        from scipy.stats import qmc

        lo = np.empty(10)
        hi = np.empty(10)
        lo[0], hi[0] = min(x0[0], ref[0]), max(x0[0], ref[0])
        for i in (1, 2, 3):
            a, b = sorted((float(x0[i]), float(ref[i])))
            pad = self.pad * max(b - a, 1e-3)
            lo[i], hi[i] = a - pad, b + pad
        lo[3] = max(lo[3], 0.5)
        lo[4], hi[4] = -self.theta, self.theta
        r = np.asarray(self.rates, dtype=float)
        lo[5:], hi[5:] = -r, r
        u = qmc.LatinHypercube(d=10, seed=seed).random(n)
        return lo + u * (hi - lo)

    def motion(self, X: np.ndarray, seed: int) -> np.ndarray:
        """Time derivatives (n, 10) of a controlled motion through the states X: the rates of
        X and accelerations drawn uniformly within +-``accelerations``."""
        rng = np.random.default_rng(seed + 1)
        a = np.asarray(self.accelerations, dtype=float)
        return np.hstack([X[:, 5:], rng.uniform(-1.0, 1.0, (X.shape[0], 5)) * a])


@dataclass(frozen=True)
class MismatchBound:
    """Bounds on the lumped mismatch over an envelope and parameter ranges (per channel)."""

    H_max: np.ndarray
    """sup |H_i| [N m, N m, N]: parameters + wind + faults."""
    d_max: np.ndarray
    """sup |(Meq^-1 H)_i| [rad/s^2, rad/s^2, m/s^2]: what eta needs without an estimator."""
    d_rate_max: np.ndarray
    """sup |d/dt (Meq^-1 H)_i| along controlled motions in the envelope, from the parameter
    part (gust and fault switching steps excluded) [rad/s^3, rad/s^3, m/s^3]."""
    parts: Mapping[str, np.ndarray]
    """d_max of each contribution: "params", "wind", "faults"."""
    n_states: int
    """Envelope states evaluated."""
    n_corners: int
    """Corners of the parameter box evaluated."""


@dataclass(frozen=True)
class SwitchingGains:
    """Switching gains from a :class:`MismatchBound` (units of e per s^alpha)."""

    eta_without: np.ndarray
    """eta the sliding condition needs without an estimator: margin * d_max."""
    eta_with: np.ndarray
    """eta it needs with the estimator of bandwidth omega: margin * 2 d_rate_max / omega."""
    residual_max: np.ndarray
    """The estimator's residual bound 2 d_rate_max / omega (rad/s^2, rad/s^2, m/s^2)."""
    ess_bound: np.ndarray | None
    """|ea_i| <= phi_i / lam_i inside a boundary layer phi (rad, rad, m); None for sign."""


def ranges_from_sweep(params: Mapping[str, Any]) -> dict[str, Any]:
    """Parameter ranges of a sweep's ``[params]`` table for :func:`mismatch_bound`.

    Relative ``plant.<name>`` ranges become ``{name: (low, high)}``; ``wind.qw`` gives
    ``"qw_max"``; a ``faults.delta.<i>`` factor gives ``"fault_factor_max"`` (the largest
    factor over the three actuators). Other entries (onsets, noise) do not change the bound.
    """
    out: dict[str, Any] = {}
    factor = 1.0
    for path, spec in params.items():
        if not isinstance(spec, Mapping) or "low" not in spec or "high" not in spec:
            continue
        low, high = float(spec["low"]), float(spec["high"])
        scale = spec.get("scale", "absolute")
        if path.startswith("plant.") and scale == "relative":
            out[path.split(".", 1)[1]] = (low, high)
        elif path == "wind.qw":
            out["qw_max"] = max(low, high)
        elif path.startswith("faults.delta") and scale == "factor":
            factor = max(factor, low, high)
    if factor != 1.0:
        out["fault_factor_max"] = factor
    return out


def _corners(ranges: Mapping[str, tuple[float, float]]) -> list[dict[str, float]]:
    names = sorted(ranges)
    if len(names) > 10:
        raise ConfigError(
            f"mismatch_bound: {len(names)} uncertain parameters give 2^{len(names)} corners; "
            f"at most 10 are supported."
        )
    return [
        dict(zip(names, c, strict=True)) for c in itertools.product(*(ranges[n] for n in names))
    ]


def _acc_mismatch(scn: Scenario, t: float, X: np.ndarray, U: np.ndarray) -> np.ndarray:
    """Meq^-1 H (n, 3) at states X under inputs U at time t."""
    from telecrane.crane.model import CraneModel
    from telecrane.mismatch import mismatch_along

    H = mismatch_along(scn, np.full(X.shape[0], t), X, U)
    nominal = CraneModel(params=scn.nominal, options=scn.model_options)
    out = np.empty_like(H)
    for k in range(X.shape[0]):
        out[k] = np.linalg.solve(np.asarray(nominal.reduced(X[k, :5], X[k, 5:]).Meq), H[k])
    return out


def _holding(scn: Scenario, X: np.ndarray) -> np.ndarray:
    """Inputs that cancel the nominal lumped term at each state (n, 3)."""
    from telecrane.crane.model import CraneModel

    nominal = CraneModel(params=scn.nominal, options=scn.model_options)
    U = np.empty((X.shape[0], 3))
    for k in range(X.shape[0]):
        red = nominal.reduced(X[k, :5], X[k, 5:])
        U[k] = np.asarray(red.L_nom) / np.asarray(red.Jua)
    return U


def mismatch_bound(
    scn: Scenario,
    ranges: Mapping[str, Any],
    envelope: Envelope | None = None,
    n_states: int = 256,
    seed: int = 0,
) -> MismatchBound:
    """Bound the lumped mismatch ``H`` of a scenario over an envelope and parameter ranges.

    Parameters
    ----------
    scn : telecrane.scenario.Scenario
        The nominal scenario (its ``nominal`` model, start, target, wind and faults).
    ranges : mapping
        ``{CraneParams field: (low, high)}`` relative changes of the true plant (e.g.
        ``{"kl": (-0.1, 0.1), "mp": (-0.5, 1.0)}``), optionally ``"qw_max"`` (N/m^2, the
        largest wind intensity) and ``"fault_factor_max"`` (the largest fault size as a factor
        of the scenario's); :func:`ranges_from_sweep` builds it from a sweep's ``[params]``.
    envelope : Envelope, optional
        The operating envelope (default :class:`Envelope`).
    n_states : int
        Latin-hypercube states of the envelope evaluated at every corner.
    seed : int
        Seed of the Latin hypercube.

    Returns
    -------
    MismatchBound
    """
    from telecrane.disturbances import ParameterUncertainty

    env = envelope or Envelope()
    ranges = dict(ranges)
    qw_max = ranges.pop("qw_max", None)
    factor = float(ranges.pop("fault_factor_max", 1.0))
    for name, rng in ranges.items():
        if not (isinstance(rng, tuple | list) and len(rng) == 2):
            raise ConfigError(
                f"mismatch_bound: range of {name!r} must be (low, high) relative changes, "
                f"got {rng!r}."
            )
    base = replace(scn, wind=None, faults=None, uncertainty={}, plant=scn.nominal)
    x0, ref = scn.resolved_x0(), scn.resolved_ref()
    X = env.sample(x0, ref, n_states, seed)
    Xd = env.motion(X, seed)
    U = _holding(base, X)
    d_par = np.zeros(3)
    d_rate = np.zeros(3)
    corners = _corners(ranges) if ranges else [{}]
    h = 1e-4
    for c in corners:
        true = ParameterUncertainty(c).apply(scn.nominal)
        sc = replace(base, plant=true, uncertainty=dict(c))
        d0 = _acc_mismatch(sc, 0.0, X, U)
        d_par = np.maximum(d_par, np.abs(d0).max(axis=0))
        # rate of change along a controlled motion through the envelope (steps excluded)
        dp = _acc_mismatch(sc, 0.0, X + h * Xd, U)
        dm = _acc_mismatch(sc, 0.0, X - h * Xd, U)
        d_rate = np.maximum(d_rate, (np.abs(dp - dm) / (2 * h)).max(axis=0))
    d_wind = np.zeros(3)
    if scn.wind is not None or qw_max is not None:
        from telecrane.disturbances import WindPulse

        wind = scn.wind or WindPulse()
        if qw_max is not None:
            wind = replace(wind, qw=float(qw_max))
        sw = replace(base, wind=wind)
        tw = 0.5 * (wind.t_on + wind.t_off)
        d_wind = np.abs(_acc_mismatch(sw, tw, X, U)).max(axis=0)
    d_fault = np.zeros(3)
    if scn.faults is not None:
        f = scn.faults
        faults = replace(f, delta=tuple(factor * v for v in f.delta))
        sf = replace(base, faults=faults)
        tf = max(f.t_on) + 10.0
        if hasattr(f, "t_off"):
            tf = min(tf, min(f.t_off) - 1e-6) if np.all(np.isfinite(f.t_off)) else tf
        d_fault = np.abs(_acc_mismatch(sf, tf, X, U)).max(axis=0)
    d_max = d_par + d_wind + d_fault
    nominal_meq = _meq_max(scn, X)
    return MismatchBound(
        H_max=nominal_meq * d_max,
        d_max=d_max,
        d_rate_max=d_rate,
        parts={"params": d_par, "wind": d_wind, "faults": d_fault},
        n_states=int(X.shape[0]),
        n_corners=len(corners),
    )


def _meq_max(scn: Scenario, X: np.ndarray) -> np.ndarray:
    from telecrane.crane.model import CraneModel

    nominal = CraneModel(params=scn.nominal, options=scn.model_options)
    m = np.zeros(3)
    for k in range(X.shape[0]):
        m = np.maximum(m, np.abs(np.asarray(nominal.reduced(X[k, :5], X[k, 5:]).Meq)).sum(axis=1))
    return m


def switching_gains(
    bound: MismatchBound,
    observer_bandwidth: float | tuple[float, ...] = (60.0, 60.0, 150.0),
    margin: float = 1.5,
    boundary: float | tuple[float, ...] | None = None,
    lam: tuple[float, ...] = TABLE2["nfoc"]["lam"],
) -> SwitchingGains:
    """Switching gains the sliding condition of (S) needs, with and without the estimator.

    Parameters
    ----------
    bound : MismatchBound
        From :func:`mismatch_bound`.
    observer_bandwidth : array_like (3,)
        omega of the estimator (rad/s).
    margin : float
        Safety factor > 1 on each bound.
    boundary : array_like (3,), optional
        Boundary-layer widths phi (units of e) for the stated steady-state bound.
    lam : array_like (3,)
        Sliding-surface gains lambda.
    """
    if not (isinstance(margin, int | float) and math.isfinite(margin) and margin >= 1.0):
        raise ConfigError(f"switching_gains: margin must be a number >= 1, got {margin!r}.")
    omega = np.asarray(observer_bandwidth, dtype=float)
    if omega.shape != (3,) or not np.all(omega > 0):
        raise ConfigError(
            f"switching_gains: observer_bandwidth must be 3 positive values (rad/s), got "
            f"{observer_bandwidth!r}."
        )
    residual = 2.0 * bound.d_rate_max / omega
    ess = None
    if boundary is not None:
        ess = np.asarray(boundary, dtype=float) / np.asarray(lam, dtype=float)
    return SwitchingGains(
        eta_without=margin * bound.d_max,
        eta_with=margin * residual,
        residual_max=residual,
        ess_bound=ess,
    )
