"""Shared interface and validation helpers of the controllers.

Every controller of :mod:`telecrane.controllers` derives from the abstract :class:`Controller`
and follows one contract (``docs/controllers.md``, ``docs/architecture.md``):

``cc = ctrl.compile(model, ref, x0, Ts, n_steps)``
    The one source of the law: a :class:`CompiledController` whose
    ``cc.step_fn(cc.params, cc.state, k, t, x, u_out, info_out)`` is an ``@numba.njit`` kernel
    that writes ``u_out`` (3,) and ``info_out`` (6,) and mutates ``cc.state`` in place (copy it
    with ``cc.copy()`` to restart a run from a sample). A run has ``n_steps`` control samples of
    period ``Ts`` (s) towards the target ``ref`` (5,), from ``x0`` (10,), with the *nominal*
    :class:`telecrane.crane.CraneModel` ``model``.
``state = ctrl.init(model, ref, x0, Ts, n_steps)``, ``state, u, info = ctrl.step(state, k, t, x)``
    The NumPy-engine path. ``init`` is ``compile``; ``step`` is pure (the input state is never
    modified): it copies the state and runs the same kernel (:func:`kernel_step`). ``k`` is the
    sample index (``t = k Ts``) and must follow the previous one (the fractional histories take
    one sample per call); ``u = [Mh, Fl, Fe]`` (N m, N, N); ``info`` has the layout
    :data:`INFO_FIELDS`.
``form = ctrl.continuous_form(model, ref, x0)``
    For the simulator's continuous mode (integer order only): ``u = form.u_fn(t, x, z)``,
    ``dz = form.dz_fn(t, x, z)``, the controller's internal states ``z`` integrated with the
    plant; evaluated by a compiled kernel that shares the sampled step's pieces
    (:func:`kernel_form`).

The sign function used everywhere is ``sgn 0 = 0`` (as :func:`numpy.sign`) unless a smooth
switching function is selected (:mod:`telecrane.controllers.switching`).
"""

from __future__ import annotations

import abc
import dataclasses
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from telecrane.crane.model import check_rope_length
from telecrane.errors import ConfigError, ModelError
from telecrane.validation import is_number, short

if TYPE_CHECKING:
    from telecrane.crane.model import CraneModel


def _numbers_only(cls: str, name: str, value: object, what: str) -> None:
    """Refuse strings and booleans where numbers belong (no silent coercion)."""
    flat = value.ravel().tolist() if isinstance(value, np.ndarray) else None
    if flat is None:
        stack, flat = [value], []
        while stack:
            v = stack.pop()
            if isinstance(v, list | tuple):
                stack.extend(v)
            else:
                flat.append(v)
    if isinstance(value, np.ndarray) and value.dtype.kind in "fiu":
        return
    bad = [v for v in flat if not is_number(v)]
    if bad:
        raise ConfigError(
            f"{cls}.{name}: expected {what} of numbers, got {short(value)} (with "
            f'{short(bad[0])}); write numbers without quotes (0.95, not "0.95"; not true/false).'
        )


#: Layout of the ``info`` vector every controller writes beside ``u``: the sliding variable
#: ``e`` of the actuated channels (eq. (25); the SMC's ``s`` of eq. (61); for the PIDs the
#: actuated position errors ``ea``) and the estimator output ``Lhat`` (eq. (46); zero for
#: controllers without an estimator).
INFO_FIELDS: tuple[str, ...] = ("e_phi", "e_psi", "e_q", "Lhat_phi", "Lhat_psi", "Lhat_q")


class CompiledController(NamedTuple):
    """A controller ready for a fused numba loop.

    Attributes
    ----------
    step_fn
        ``@numba.njit`` function ``step_fn(params, state, k, t, x, u_out, info_out) -> None``.
    params
        Read-only, numba-compatible parameters (NamedTuple of float64/int64 arrays and floats).
    state
        Mutable, numba-compatible state (NamedTuple of arrays); mutated in place by ``step_fn``.
    """

    step_fn: Any
    params: Any
    state: Any

    def copy(self) -> CompiledController:
        """Return a controller whose state is an independent copy (params are shared)."""
        return CompiledController(self.step_fn, self.params, _copy_tuple(self.state))


class ContinuousForm(NamedTuple):
    """The controller as a continuous-time system for the simulator's continuous mode.

    Attributes
    ----------
    z0
        Initial internal state (1-D float64, possibly empty).
    u_fn
        ``u_fn(t, x, z) -> u`` (3,): the control law evaluated at a plant state.
    dz_fn
        ``dz_fn(t, x, z) -> dz`` (same shape as ``z0``): the internal states' derivative.
    """

    z0: np.ndarray
    u_fn: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    dz_fn: Callable[[float, np.ndarray, np.ndarray], np.ndarray]


def _copy_tuple(obj: Any) -> Any:
    """Deep-copy a (nested) NamedTuple of arrays; other leaves are shared."""
    if isinstance(obj, np.ndarray):
        return obj.copy()
    if isinstance(obj, tuple) and hasattr(obj, "_fields"):
        return type(obj)(*(_copy_tuple(v) for v in obj))
    if isinstance(obj, tuple):
        return tuple(_copy_tuple(v) for v in obj)
    return obj


# ---------------------------------------------------------------------------------------------
# validation helpers (used by the config dataclasses' __post_init__)
# ---------------------------------------------------------------------------------------------


def as_vector(
    cls: str, name: str, value: object, n: int, *, positive: bool = False, nonnegative: bool = False
) -> tuple[float, ...]:
    """Return ``value`` as a tuple of ``n`` finite floats or raise :class:`ConfigError`.

    A scalar is not broadcast: gains are per channel and a wrong count is an error.
    A diagonal matrix of shape (n, n) is accepted and its diagonal taken (Table 2 writes
    ``diag(...)``); an off-diagonal entry is an error.
    """
    if not isinstance(value, str):
        _numbers_only(cls, name, value, f"{n} values")
    arr = np.asarray(value, dtype=float) if not isinstance(value, str) else None
    if arr is not None and arr.shape == (n, n):
        off = arr - np.diag(np.diag(arr))
        if np.any(off != 0.0):
            raise ConfigError(
                f"{cls}.{name}: expected a diagonal {n}x{n} matrix or {n} values, got a matrix "
                f"with off-diagonal entries {arr.tolist()}; pass the {n} diagonal gains."
            )
        arr = np.diag(arr).copy()
    if arr is None or arr.shape != (n,):
        shape = None if arr is None else arr.shape
        raise ConfigError(
            f"{cls}.{name}: expected {n} values (one per channel), got {short(value)} "
            f"(shape {shape}); pass a sequence of {n} floats."
        )
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{cls}.{name}: expected finite values, got {arr.tolist()}.")
    if positive and not np.all(arr > 0):
        raise ConfigError(
            f"{cls}.{name}: expected positive values, got {arr.tolist()}; every gain of "
            f"{name} must be > 0."
        )
    if nonnegative and not np.all(arr >= 0):
        raise ConfigError(f"{cls}.{name}: expected non-negative values, got {arr.tolist()}.")
    return tuple(float(v) for v in arr)


def as_matrix(
    cls: str, name: str, value: object, shape: tuple[int, int], *, nonnegative: bool = False
) -> tuple[tuple[float, ...], ...]:
    """Return ``value`` as a nested tuple of the given shape or raise :class:`ConfigError`."""
    _numbers_only(cls, name, value, f"a {shape[0]}x{shape[1]} matrix")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != shape:
        got = None if arr is None else arr.shape
        raise ConfigError(
            f"{cls}.{name}: expected a {shape[0]}x{shape[1]} matrix, got {short(value)} "
            f"(shape {got}); pass a nested sequence of {shape[0]} rows of {shape[1]} floats."
        )
    if not np.all(np.isfinite(arr)):
        raise ConfigError(f"{cls}.{name}: expected finite values, got {arr.tolist()}.")
    if nonnegative and not np.all(arr >= 0):
        raise ConfigError(f"{cls}.{name}: expected non-negative entries, got {arr.tolist()}.")
    return tuple(tuple(float(v) for v in row) for row in arr)


def check_alpha(cls: str, alpha: object) -> float:
    """Validate the fractional order ``0 < alpha <= 1`` (a number: no string, no boolean)."""
    if not is_number(alpha):
        raise ConfigError(
            f"{cls}.alpha: expected a float with 0 < alpha <= 1, got {short(alpha)}; write "
            f'numbers without quotes (0.95, not "0.95"; not true/false).'
        )
    a = float(alpha)
    if not (math.isfinite(a) and 0.0 < a <= 1.0):
        raise ConfigError(
            f"{cls}.alpha: expected 0 < alpha <= 1 (the fractional order of eq. (25)), got "
            f"{alpha!r}; the paper uses 0.9, 0.95 and 1."
        )
    return a


def check_choice(cls: str, name: str, value: object, choices: tuple[str, ...]) -> str:
    """Validate a string option against its valid values."""
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(f"{cls}.{name}: expected one of {list(choices)}, got {value!r}.")
    return value


def check_bool(cls: str, name: str, value: object) -> bool:
    """Validate a boolean flag (``numpy.bool_`` accepted)."""
    if not isinstance(value, bool | np.bool_):
        raise ConfigError(f"{cls}.{name}: expected True or False, got {value!r}.")
    return bool(value)


def check_positive_float(cls: str, name: str, value: object) -> float:
    """Validate a finite float > 0 (a number: no string, no boolean)."""
    if not is_number(value):
        raise ConfigError(f"{cls}.{name}: expected a positive float, got {short(value)}.")
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ConfigError(f"{cls}.{name}: expected a finite value > 0, got {value!r}.")
    return v


def set_field(obj: object, name: str, value: object) -> None:
    """Assign a normalised value to a frozen dataclass field (inside ``__post_init__``)."""
    object.__setattr__(obj, name, value)


def validate_run(ref: ArrayLike, x0: ArrayLike, Ts: object = None, n_steps: object = None) -> tuple:
    """Validate the arguments of ``init`` / ``compile`` and return them as arrays/numbers."""
    ref_a = np.asarray(ref, dtype=float)
    if ref_a.shape != (5,) or not np.all(np.isfinite(ref_a)):
        raise ConfigError(
            f"ref: expected 5 finite target values [phi, psi, q, s, theta] (rad, rad, m, m, "
            f"rad), got {ref!r}; use telecrane.crane.operating_point.target(params)."
        )
    x0_a = np.asarray(x0, dtype=float)
    if x0_a.shape != (10,) or not np.all(np.isfinite(x0_a)):
        raise ConfigError(
            f"x0: expected 10 finite state values [q (5), dq (5)], got shape {x0_a.shape}; "
            f"use telecrane.crane.operating_point.initial_state(params)."
        )
    out: list[np.ndarray | float | int] = [ref_a, x0_a]
    if Ts is not None:
        try:
            ts = float(Ts)
        except (TypeError, ValueError):
            ts = float("nan")
        if not (math.isfinite(ts) and ts > 0):
            raise ConfigError(f"Ts: expected a controller period > 0 s, got {Ts!r} (e.g. 1e-3).")
        out.append(ts)
    if n_steps is not None:
        if isinstance(n_steps, bool) or not isinstance(n_steps, int | np.integer) or n_steps < 1:
            raise ConfigError(
                f"n_steps: expected a positive integer (number of control samples of the run), "
                f"got {n_steps!r}; e.g. round(t_end / Ts) + 1."
            )
        out.append(int(n_steps))
    return tuple(out)


def check_model(model: object, role: str = "model") -> CraneModel:
    """The controllers need a :class:`telecrane.crane.CraneModel` (``reduced`` and ``packed``)."""
    if not (hasattr(model, "reduced") and hasattr(model, "packed")):
        raise ConfigError(
            f"{role}: expected a telecrane.crane.CraneModel (the controller's nominal model), got "
            f"{type(model).__name__}; build one with CraneModel(CraneParams(...))."
        )
    return model


def validate_x(x: ArrayLike) -> np.ndarray:
    """Validate a plant state given to ``step``."""
    xa = np.asarray(x, dtype=float)
    if xa.shape != (10,):
        raise ConfigError(f"x: expected a state of shape (10,), got shape {xa.shape}.")
    if not np.all(np.isfinite(xa)):
        bad = [i for i in range(10) if not np.isfinite(xa[i])]
        raise ModelError(
            f"x: expected a finite plant state, got non-finite entries at indices {bad} "
            f"({xa.tolist()}); a controller cannot act on a diverged state."
        )
    check_rope_length(float(xa[3]), "x[:5]")  # the nominal model is singular at s = 0
    return xa


def check_k(expected: int, k: object) -> None:
    """The fractional histories take one sample per call: ``k`` must be the next index."""
    if int(k) != expected:
        raise ConfigError(
            f"step: expected sample index k = {expected} (the next sample of this state), got "
            f"{k!r}; call step once per sample in order, or restart from a copied state."
        )


def config_to_dict(cfg: Any) -> dict[str, Any]:
    """Plain (JSON/TOML-able) dict of a controller config, with its registry ``name``."""
    d: dict[str, Any] = {"name": cfg.name}
    for f in dataclasses.fields(cfg):
        v = getattr(cfg, f.name)
        if isinstance(v, tuple):
            v = [list(r) if isinstance(r, tuple) else r for r in v]
        d[f.name] = v
    return d


def _sample_index(state: object) -> int | None:
    """The next sample index ``k`` of a compiled state (through wrappers' ``inner``), or None."""
    while state is not None and not hasattr(state, "k"):
        state = getattr(state, "inner", None)
    if state is None:
        return None
    return int(np.asarray(state.k).ravel()[0])


def kernel_step(
    cc: CompiledController, k: int, t: float, x: ArrayLike
) -> tuple[CompiledController, np.ndarray, np.ndarray]:
    """One sample of a compiled controller without touching ``cc``: copy it, run its kernel.

    The NumPy-engine ``step`` of every controller of this package: the law is written once, in
    the compiled ``step_fn`` (the pattern of :meth:`telecrane.fractional.Stream.step`).
    Returns ``(new compiled controller, u (3,), info (6,))``.
    """
    expected = _sample_index(cc.state)
    if expected is not None:
        check_k(expected, k)
    xa = np.ascontiguousarray(validate_x(x))
    new = cc.copy()
    u = np.zeros(3)
    info = np.zeros(6)
    new.step_fn(new.params, new.state, int(k), float(t), xa, u, info)
    return new, u, info


class Controller(abc.ABC):
    """Abstract base class: a controller is its (frozen) configuration plus the contract.

    A subclass sets ``config_class`` (a frozen dataclass whose class attribute ``name`` is the
    registry name) and ``name``, and implements :meth:`compile`. The NumPy-engine methods
    :meth:`init` and :meth:`step` are provided: they run the compiled kernel on a copy of the
    state, so each law is written once. :meth:`continuous_form` exists for the laws that have
    an integer-order continuous-time form (the default raises). See the module docstring for
    the signatures, and ``docs/controllers.md`` for a user-defined controller registered with
    :func:`telecrane.controllers.register_controller`.
    """

    config_class: type = object
    name: str = ""

    def __init__(self, config: object | None = None) -> None:
        if config is None:
            config = self.config_class()
        if not isinstance(config, self.config_class):
            raise ConfigError(
                f"{type(self).__name__}: expected a {self.config_class.__name__}, got "
                f"{type(config).__name__}; build it with make_controller(name, **overrides)."
            )
        self.config = config

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.config!r})"

    def with_config(self, **changes: object) -> Controller:
        """A controller of the same kind with some config fields replaced."""
        return type(self)(dataclasses.replace(self.config, **changes))

    @abc.abstractmethod
    def compile(
        self, model: CraneModel, ref: ArrayLike, x0: ArrayLike, Ts: float, n_steps: int
    ) -> CompiledController:
        """The :class:`CompiledController` of a run of ``n_steps`` samples of period ``Ts``."""

    def init(
        self, model: CraneModel, ref: ArrayLike, x0: ArrayLike, Ts: float, n_steps: int
    ) -> CompiledController:
        """Initial state of the NumPy path: the compiled controller (:meth:`compile`)."""
        return self.compile(model, ref, x0, Ts, n_steps)

    def step(
        self, state: CompiledController, k: int, t: float, x: ArrayLike
    ) -> tuple[CompiledController, np.ndarray, np.ndarray]:
        """Advance one sample: ``(new_state, u (3,), info (6,))``; the input state is unchanged
        (:func:`kernel_step`)."""
        return kernel_step(state, k, t, x)

    def continuous_form(self, model: CraneModel, ref: ArrayLike, x0: ArrayLike) -> ContinuousForm:
        """The law as a continuous-time system (integer order only); none by default."""
        raise ConfigError(f"{type(self).__name__} has no continuous form.")

    def to_nlsys(
        self,
        model: CraneModel,
        ref: ArrayLike,
        x0: ArrayLike,
        name: str = "controller",
        **kwargs: Any,
    ) -> Any:
        """The integer-order law as a ``control.NonlinearIOSystem`` (inputs: the plant states,
        outputs: ``Mh, Fl, Fe``); see :func:`telecrane.pycontrol.closed_loop` for the loop
        with the plant. Raises ConfigError where :meth:`continuous_form` does (alpha < 1)."""
        from telecrane.controllers._nlsys import controller_nlsys

        return controller_nlsys(self, model, ref, x0, name=name, **kwargs)


def kernel_form(
    kernel: Callable[..., None],
    cc: CompiledController,
    z0: np.ndarray,
) -> ContinuousForm:
    """A :class:`ContinuousForm` whose ``u_fn`` and ``dz_fn`` evaluate one compiled kernel.

    ``kernel(params, state, t, x, z, u_out, dz_out)`` writes the input and the internal
    states' derivative at ``(t, x, z)``; ``cc`` supplies its parameters and scratch state
    (the same NamedTuples as the sampled step, so the continuous and sampled forms share
    every line of the law).
    """
    nz = int(z0.size)

    def _eval(t: float, x: ArrayLike, z: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        xa = np.ascontiguousarray(validate_x(x))
        za = np.ascontiguousarray(z, dtype=float).reshape(nz)
        u = np.zeros(3)
        dz = np.zeros(nz)
        kernel(cc.params, cc.state, float(t), xa, za, u, dz)
        return u, dz

    def u_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        return _eval(t, x, z)[0]

    def dz_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        return _eval(t, x, z)[1]

    return ContinuousForm(np.array(z0, dtype=float), u_fn, dz_fn)
