"""Actuator limits: saturation and rate limits, as an optional wrapper around any controller.

A real crane's drum motor and cylinders have bounded force and bounded slew rate; the paper's
controllers ignore both. :class:`ActuatorLimits` describes them and :func:`with_limits` (or
``limits.wrap(ctrl)``) returns a controller whose output at sample k is::

    u_k = clip( clip(u_raw_k, u_{k-1} - du_max Ts, u_{k-1} + du_max Ts), u_min, u_max )

(rate limit first, then saturation; at k = 0 there is no previous output, so only the
saturation applies unless ``u_init`` is given). ``u_raw`` is the wrapped controller's output;
the wrapped controller is not told about the limitation (no anti-windup), and its ``info``
passes through unchanged. One source: the NumPy path runs the compiled limited step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike

from telecrane.controllers.base import CompiledController, ContinuousForm, Controller, _copy_tuple
from telecrane.errors import ConfigError

if TYPE_CHECKING:
    from telecrane.crane.model import CraneModel


def _opt3(
    cls: str, name: str, value: object, *, positive: bool
) -> tuple[float, float, float] | None:
    if value is None:
        return None
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or np.any(np.isnan(arr)):
        raise ConfigError(
            f"{cls}.{name}: expected None, a scalar or 3 values [Mh (N m), Fl (N), Fe (N)], got "
            f"{value!r}."
        )
    if positive and not np.all(arr > 0):
        raise ConfigError(f"{cls}.{name}: expected values > 0 (inf = no limit), got {arr}.")
    return tuple(float(v) for v in arr)  # type: ignore[return-value]


@dataclass(frozen=True)
class ActuatorLimits:
    """Saturation and rate limits of the three actuators ``[Mh, Fl, Fe]``.

    Examples
    --------
    >>> lim = ActuatorLimits(u_max=(2e5, 1e6, 1e5), du_max=(1e6, 5e6, 1e6))
    """

    u_max: float | tuple[float, ...] | None = None
    """Upper bounds of [Mh, Fl, Fe] (N m, N, N); None or inf = unbounded."""
    du_max: float | tuple[float, ...] | None = None
    """Rate limits |du/dt| of [Mh, Fl, Fe] (N m/s, N/s, N/s), > 0; None = no rate limit."""
    u_min: float | tuple[float, ...] | None = None
    """Lower bounds (N m, N, N); None = -u_max (symmetric)."""
    u_init: float | tuple[float, ...] | None = None
    """Output before the first sample, for the rate limit at k = 0; None = no limit at k = 0."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        object.__setattr__(self, "u_max", _opt3(cls, "u_max", self.u_max, positive=True))
        object.__setattr__(self, "du_max", _opt3(cls, "du_max", self.du_max, positive=True))
        object.__setattr__(self, "u_min", _opt3(cls, "u_min", self.u_min, positive=False))
        object.__setattr__(self, "u_init", _opt3(cls, "u_init", self.u_init, positive=False))
        if self.u_init is not None and not all(math.isfinite(v) for v in self.u_init):
            raise ConfigError(f"{cls}.u_init: expected finite values, got {self.u_init}.")
        lo, hi = self.bounds
        if not np.all(lo < hi):
            raise ConfigError(f"{cls}: expected u_min < u_max, got u_min={lo}, u_max={hi}.")

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower (3,), upper (3,)) saturation bounds; +-inf where unbounded."""
        hi = np.full(3, np.inf) if self.u_max is None else np.array(self.u_max)
        lo = -hi if self.u_min is None else np.array(self.u_min)
        return lo, hi

    def rate_steps(self, Ts: float) -> np.ndarray:
        """``du_max * Ts`` (3,): the largest change per sample; inf where unlimited."""
        if self.du_max is None:
            return np.full(3, np.inf)
        return np.array(self.du_max) * float(Ts)

    def apply(self, u_raw: ArrayLike, u_prev: ArrayLike | None, Ts: float) -> np.ndarray:
        """Limit one sample: ``u_prev = None`` means no previous output.

        Runs :func:`apply_limits_nb`, the kernel of the compiled path.
        """
        lo, hi = self.bounds
        params = LimitedParams(None, lo, hi, self.rate_steps(Ts))
        has = np.array([0 if u_prev is None else 1], dtype=np.int64)
        prev = np.zeros(3) if u_prev is None else np.array(u_prev, dtype=float)
        u = np.array(u_raw, dtype=float)
        apply_limits_nb(params, LimitedCompiledState(None, prev, has), u)
        return u

    def wrap(self, controller: Controller) -> LimitedController:
        """Return ``controller`` with these limits applied to its output."""
        return LimitedController(controller, self)


def with_limits(controller: Controller, limits: ActuatorLimits | None) -> Controller:
    """``controller`` wrapped by ``limits`` (returned unchanged when ``limits`` is None)."""
    if limits is None:
        return controller
    if not isinstance(limits, ActuatorLimits):
        raise ConfigError(f"with_limits: expected ActuatorLimits or None, got {limits!r}.")
    return LimitedController(controller, limits)


class LimitedParams(NamedTuple):
    """Numba-compatible parameters of the limited step (:func:`limited_step_for`)."""

    inner_params: Any
    lo: np.ndarray
    hi: np.ndarray
    du: np.ndarray  # (3,) du_max * Ts (inf = no rate limit)


class LimitedCompiledState(NamedTuple):
    """Numba-compatible state of the limited step (:func:`limited_step_for`)."""

    inner: Any
    u_prev: np.ndarray  # (3,)
    has_prev: np.ndarray  # int64 (1,)

    def copy(self) -> LimitedCompiledState:
        return _copy_tuple(self)


class LimitedController(Controller):
    """A controller whose output is limited by :class:`ActuatorLimits` (same contract).

    ``init``/``step`` (NumPy engine) run the compiled limited step on a copy of the state
    (:class:`Controller`), so the limits, like the laws, are written once.
    """

    def __init__(self, controller: Controller, limits: ActuatorLimits) -> None:
        if isinstance(controller, LimitedController):
            raise ConfigError("LimitedController: the controller is already limited.")
        self.controller = controller
        self.limits = limits
        self.config = controller.config
        self.name = controller.name

    def __repr__(self) -> str:
        return f"LimitedController({self.controller!r}, {self.limits!r})"

    def with_config(self, **changes: object) -> LimitedController:
        """The same limits around the wrapped controller with some config fields replaced."""
        return LimitedController(self.controller.with_config(**changes), self.limits)

    def compile(
        self, model: CraneModel, ref: ArrayLike, x0: ArrayLike, Ts: float, n_steps: int
    ) -> CompiledController:
        """The wrapped compiled step followed by :func:`apply_limits_nb`."""
        cc = self.controller.compile(model, ref, x0, Ts, n_steps)
        lo, hi = self.limits.bounds
        params = LimitedParams(cc.params, lo, hi, self.limits.rate_steps(Ts))
        u0 = np.full(3, np.nan) if self.limits.u_init is None else np.array(self.limits.u_init)
        has = np.array([0 if np.any(np.isnan(u0)) else 1], dtype=np.int64)
        state = LimitedCompiledState(cc.state, np.nan_to_num(u0), has)
        return CompiledController(limited_step_for(cc.step_fn), params, state)

    def continuous_form(self, model: Any, ref: Any, x0: Any) -> ContinuousForm:
        """Saturation only (a rate limit has no memoryless continuous form)."""
        if self.limits.du_max is not None:
            raise ConfigError(
                "LimitedController.continuous_form: rate limits need the sampled-data mode; "
                "use du_max=None in the continuous mode."
            )
        form = self.controller.continuous_form(model, ref, x0)
        lo, hi = self.limits.bounds

        def u_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
            return np.clip(form.u_fn(t, x, z), lo, hi)

        return ContinuousForm(form.z0, u_fn, form.dz_fn)


@numba.njit(cache=True)
def apply_limits_nb(params, state, u_out) -> None:
    """Rate limit around the previous output, then saturation; updates ``state.u_prev``."""
    has = state.has_prev[0] == 1
    for i in range(3):
        u = u_out[i]
        if has:
            up = state.u_prev[i] + params.du[i]
            dn = state.u_prev[i] - params.du[i]
            if u > up:
                u = up
            elif u < dn:
                u = dn
        if u > params.hi[i]:
            u = params.hi[i]
        elif u < params.lo[i]:
            u = params.lo[i]
        u_out[i] = u
        state.u_prev[i] = u
    state.has_prev[0] = 1


_LIMITED_STEPS: dict[Any, Any] = {}


def limited_step_for(inner_fn: Any) -> Any:
    """The compiled limited step around the compiled step ``inner_fn`` (built once per inner).

    The inner step is a compile-time constant of a closure (a direct call numba can inline);
    passing it as a tuple field instead measured about twice the cost per sample. Closures are
    not cached on disk by numba, so this costs one compilation per process and inner step
    where it is called from Python; the simulator's loop uses a cached module-level twin
    (:func:`telecrane.simulation.loop_cache.compiled_loop`).
    """
    fn = _LIMITED_STEPS.get(inner_fn)
    if fn is None:

        @numba.njit
        def limited_step_nb(params, state, k, t, x, u_out, info_out):
            inner_fn(params.inner_params, state.inner, k, t, x, u_out, info_out)
            apply_limits_nb(params, state, u_out)

        # the simulator's loop cache writes this step at module level (cached on disk) when
        # the inner step has a module-level name (telecrane.simulation.loop_cache)
        limited_step_nb.telecrane_limited_inner = inner_fn
        fn = _LIMITED_STEPS[inner_fn] = limited_step_nb
    return fn
