"""Closed-form predictions that the report checks the runs against.

* :func:`closed_form_channel`: an NFOC channel under exact model cancellation. Each sliding
  variable then obeys ``D^alpha e + lam e = -eta sgn(e)`` (docs/model.md#item-20), solved by
  a Mittag-Leffler function; the tracking error obeys a linear fractional equation driven by
  ``e``, solved by implicit Grünwald-Letnikov with Richardson extrapolation.
* :func:`static_offset_prediction`: the final offset a model mismatch leaves (Section 4.3),
  including the fractional memory factor ``Gamma(1 - nu) T^nu``.
* :func:`wind_prediction`: the quasi-static wind deviation of the actuated outputs (Aw).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from telecrane.paper import TABLE2

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.results import SimulationResult

__all__ = ["closed_form_channel", "scenario_dict", "static_offset_prediction", "wind_prediction"]

_DEG = 180.0 / math.pi
#: The NFOC's Table 2 gains, the fallback of a saved scenario without them.
_NFOC = TABLE2["nfoc"]


def scenario_dict(res: SimulationResult | None) -> dict:
    """The resolved scenario saved with a run (empty if there is none)."""
    return res.scenario if isinstance(getattr(res, "scenario", None), dict) else {}


def _ml(z: np.ndarray, a: float) -> np.ndarray:
    """Mittag-Leffler E_a(z) (telecrane.fractional when available, else pymittagleffler)."""
    fn = None
    try:
        from telecrane import fractional

        fn = getattr(fractional, "mittag_leffler", None)
        if fn is not None and not callable(fn):  # the submodule, not the function
            fn = getattr(fn, "mittag_leffler", None)
    except ImportError:  # pragma: no cover - part of the package
        fn = None
    if fn is None or not callable(fn):
        from pymittagleffler import mittag_leffler as fn
    return np.real(np.asarray(fn(np.asarray(z, dtype=float), a, 1.0), dtype=complex))


def _gl_linear(alpha: float, lam: float, y0: float, f: np.ndarray, h: float) -> np.ndarray:
    """Solve Caputo D^alpha y + lam y = f(t), y(0) = y0, by implicit Grünwald-Letnikov.

    First order in h; alpha = 1 is backward Euler. ``f`` is sampled at ``t_k = k h``. The
    O(n^2) history sum runs in a compiled kernel (:func:`_gl_linear_nb`); this function is
    the readable entry point.
    """
    n = f.size
    w = np.empty(n)
    w[0] = 1.0
    for j in range(1, n):
        w[j] = w[j - 1] * (1.0 - (alpha + 1.0) / j)
    z = np.zeros(n)
    _gl_linear_nb(
        w,
        np.ascontiguousarray(f, dtype=np.float64),
        float(lam),
        float(y0),
        float(h) ** -float(alpha),
        z,
    )
    return z + y0


def _gl_linear_nb(
    w: np.ndarray, f: np.ndarray, lam: float, y0: float, ha: float, z: np.ndarray
) -> None:
    """The history sum of :func:`_gl_linear` into ``z`` (replaced by the compiled kernel)."""
    n = f.size
    for k in range(1, n):
        hist = 0.0
        for j in range(1, k + 1):
            hist += w[j] * z[k - j]
        z[k] = (f[k] - lam * y0 - ha * hist) / (ha + lam)


_gl_linear_py = _gl_linear_nb
try:
    import numba as _numba

    _gl_linear_nb = _numba.njit(cache=True)(_gl_linear_py)
except ImportError:  # pragma: no cover - numba is a dependency
    pass


def closed_form_channel(
    alpha: float, lam: float, eta: float, ea0: float, e0: float, t_end: float, h: float = 5e-3
) -> dict[str, np.ndarray]:
    """Closed-form prediction of one actuated channel under exact model cancellation.

    The sliding variable obeys ``D^alpha e + lam e = -eta sgn(e)`` (docs/model.md#item-20); while
    ``e`` keeps its sign ``e(t) = e0 E_a(-lam t^a) + (eta/lam)(E_a(-lam t^a) - 1) sgn(e0)``,
    and it is taken as 0 (the sliding regime) from its first zero on. The tracking error then
    follows ``D^alpha ea + lam ea = e(t) - rho eu`` with ``rho eu`` neglected (exactly zero for
    the extension channel, which has no rho coupling); it is solved by implicit
    Grünwald-Letnikov at steps ``h`` and ``h/2`` and Richardson-extrapolated (first-order
    scheme), the two estimates' difference is returned as the error estimate.

    Returns
    -------
    dict with ``t``, ``e`` and ``ea`` (arrays on the grid of step ``h/2``), ``ea_err`` (the
    Richardson error estimate at the last sample) and ``t_reach`` (first zero of ``e``, s).
    """
    out = {}
    sols = []
    for hh in (h, h / 2):
        t = np.arange(0.0, t_end + 0.5 * hh, hh)
        E = _ml(-lam * t**alpha, alpha)
        sg = math.copysign(1.0, e0) if e0 != 0 else 0.0
        e = e0 * E + (eta / lam) * (E - 1.0) * sg
        crossed = np.flatnonzero(np.sign(e) != sg)
        t_reach = float(t[crossed[0]]) if crossed.size else math.inf
        if crossed.size:
            e[crossed[0] :] = 0.0
        sols.append((t, e, _gl_linear(alpha, lam, ea0, e, hh), t_reach))
    (t1, _, ea1, _), (t2, e2, ea2, t_reach) = sols
    ea_coarse_on_fine = np.interp(t2, t1, ea1)
    ea = 2.0 * ea2 - ea_coarse_on_fine
    out.update(t=t2, e=e2, ea=ea, ea_err=abs(ea2[-1] - ea1[-1]), t_reach=t_reach)
    return out


def static_offset_prediction(
    res: SimulationResult, ref: SimulationResult | None = None
) -> dict[str, float]:
    """Predicted final tracking error of a run whose true plant differs from the nominal model.

    At rest, the law (43) with the nominal term L_nom balances the true plant only up to the
    mismatch ``dL = L_true - L_nom`` (both evaluated at the run's final state with zero rates).
    The switching term ``Meq eta sgn(e)`` absorbs up to ``Meq_i eta_i`` of it (sliding holds);
    the excess ``x_i = dL_i - clip(dL_i, -Meq_i eta_i, Meq_i eta_i)`` must be carried by the
    linear terms, ``Meq_i lam_i^2 ea_i = -x_i``, at alpha = 1. At alpha < 1 the outer
    Riemann-Liouville derivative of order ``nu = 2(1 - alpha)`` does not pass a constant
    (``D^nu c = c t^-nu / Gamma(1 - nu)``), so the same balance needs
    ``ea_i(T) = -x_i Gamma(1 - nu) T^nu / (Meq_i lam_i^2)``: the offset grows like ``T^nu``.
    (``rho eu`` is neglected; it is zero for the extension channel.)

    Returns, for psi (deg) and q (m): the predicted change of the final error, the measured
    change against ``ref`` (the same run with the nominal plant, if given), ``dL`` and the
    switching capacity ``Meq eta``; an empty dict if the models cannot be built.
    """
    try:
        from telecrane.crane import CraneModel, CraneParams, ModelOptions
    except ImportError:  # pragma: no cover
        return {}
    scn = scenario_dict(res)
    try:
        opts = ModelOptions(**scn.get("model_options", {}))
        true_m = CraneModel(params=CraneParams(**scn["plant"]), options=opts)
        nom_m = CraneModel(params=CraneParams(**scn["nominal"]), options=opts)
    except (KeyError, TypeError, ValueError):
        return {}
    q_end = res.x[-1, :5]
    dq = np.zeros(5)
    rt, rn = true_m.reduced(q_end, dq), nom_m.reduced(q_end, dq)
    dL = np.asarray(rt.L_nom) - np.asarray(rn.L_nom)
    c = scn.get("controller", {})
    lam = np.asarray(c.get("lam", _NFOC["lam"]), dtype=float)
    eta = np.asarray(c.get("eta", _NFOC["eta"]), dtype=float)
    alpha = float(c.get("alpha", 1.0) or 1.0)
    Meq = np.diag(np.asarray(rn.Meq))
    cap = Meq * eta
    excess = dL - np.clip(dL, -cap, cap)
    nu = 2.0 * (1.0 - alpha)
    T = float(res.t[-1])
    gain = math.gamma(1.0 - nu) * T**nu if nu > 0 else 1.0
    ea = -excess * gain / (Meq * lam**2)
    out = {"memory_gain": gain}
    for i, name, k in ((1, "psi", _DEG), (2, "q", 1.0)):
        meas = float(res.x[-1, i] - res.ref[i])
        if ref is not None and ref.n:
            meas -= float(ref.x[-1, i] - ref.ref[i])
        out[f"pred_change_{name}"] = float(ea[i]) * k
        out[f"meas_change_{name}"] = meas * k
        out[f"dL_{name}"] = float(dL[i])
        out[f"switch_capacity_{name}"] = float(cap[i])
    return out


def wind_prediction(res: SimulationResult, aw_theta_deg: float = math.nan) -> dict[str, float]:
    """Quasi-static estimate of the wind deviation of the actuated outputs (Aw).

    The wind enters the reduced dynamics as ``Weq(q, w)`` (eq. 14), unknown to the
    controller. Evaluated at the target with the pulse's amplitudes: the switching term
    absorbs up to ``Meq_i eta_i`` (NFOC) or ``K_i Jua_i`` (SMC); the excess, if the pulse
    lasted long enough, would displace channel i by ``excess_i / (Meq_i lam_i^2)``
    (alpha = 1). The luff channel also answers to the swing through rho: in sliding,
    ``lam ea_psi + rho_22 e_theta ~ 0`` quasi-statically, so a swing deviation ``Aw_theta``
    shifts the luff by about ``rho_22 / lam_2 Aw_theta``.
    Returns ``Weq``, the capacities and both estimates; empty if the model cannot be built.
    """
    try:
        from telecrane.crane import CraneModel, CraneParams, ModelOptions
        from telecrane.disturbances import WindPulse
    except ImportError:  # pragma: no cover
        return {}
    scn = scenario_dict(res)
    w = scn.get("wind")
    if not isinstance(w, dict):
        return {}
    try:
        opts = ModelOptions(**scn.get("model_options", {}))
        nom = CraneModel(params=CraneParams(**scn["nominal"]), options=opts)
        pulse = WindPulse(**{k: tuple(v) if isinstance(v, list) else v for k, v in w.items()})
    except (KeyError, TypeError, ValueError):
        return {}
    q_t = np.asarray(res.ref, dtype=float)
    weq = np.asarray(nom.weq(q_t, pulse.forces(0.5 * (pulse.t_on + pulse.t_off))))
    Meq = np.diag(np.asarray(nom.reduced(q_t, np.zeros(5)).Meq))
    c = scn.get("controller", {})
    lam = np.asarray(c["lam"], dtype=float)
    rho = np.asarray(c["rho"], dtype=float)
    if "K" in c:  # SMC: K sgn(s) acts on Ua directly; Jua = diag(1, cos psi, 1) maps it to Q
        cap = np.asarray(c["K"], dtype=float) * np.array([1.0, math.cos(q_t[1]), 1.0])
    elif "eta" in c:  # NFOC: Meq eta sgn(e) inside the bracket of (43)
        cap = Meq * np.asarray(c["eta"], dtype=float)
    else:
        return {}
    excess = np.maximum(np.abs(weq) - cap, 0.0)
    static = excess / (Meq * lam**2)
    amps = np.asarray(pulse.forces(0.5 * (pulse.t_on + pulse.t_off)), dtype=float)
    L_hold = np.asarray(nom.reduced(q_t, np.zeros(5)).L_nom)
    return {
        "wB": float(amps[0]),
        "wC": float(amps[1]),
        "wp": float(amps[2]),
        "hold_psi": float(L_hold[1]),
        "hold_q": float(L_hold[2]),
        "Weq_psi": float(weq[1]),
        "Weq_q": float(weq[2]),
        "cap_psi": float(cap[1]),
        "cap_q": float(cap[2]),
        "static_psi_deg": float(static[1]) * _DEG,
        "static_q_m": float(static[2]),
        "coupling_psi_deg": float(rho[1, 1] / lam[1]) * aw_theta_deg,
    }
