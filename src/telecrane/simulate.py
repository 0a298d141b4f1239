"""Closed-loop simulation: the one place plant, controller and disturbances meet.

Schemes (spec section 3, "Numerics")
------------------------------------
``mode="sampled"`` (default): a digital controller. At every sample ``t_k = k Ts`` the
controller reads the measured state ``y_k = x(t_k) + n_k`` (sensor noise, if any) and computes
``u_k``; ``u_k`` is held (zero-order hold) on ``[t_k, t_k + Ts)`` while the plant is integrated
by the classical RK4 method with ``substeps`` steps of ``h = Ts / substeps``. The controller's
internal states (weights, integrals, fractional histories) advance once per sample. The fault
force depends on ``u`` and on the state, so it is evaluated at every RK4 stage with the held
``u``; the wind pulse likewise at the stage times. The plant converges to the exact ZOH
trajectory with order 4 in ``h``; the sampled loop differs from the continuous one by O(Ts).

``mode="continuous"`` (integer-order controllers only, for cross-checks): the control law is
evaluated at every RK4 stage and the controller's own states ``z`` are integrated with the
plant as one ODE ``d[x, z]/dt = [f(t, x, u(t, x, z)), dz(t, x, z)]`` (the controller's
``continuous_form``). NumPy only. The sliding variables and ``Lhat`` are not recorded in this
mode (NaN): the continuous form exposes only ``u`` and ``dz``.

Wind, faults and parameter changes act on the plant (``Scenario.plant``) only; the controller
is given the nominal model (``Scenario.nominal``).

Engines
-------
``engine="numpy"``: a plain Python loop over ``controller.step`` and the model's NumPy methods;
the readable reference. ``engine="compiled"`` (default for the sampled mode): ONE ``@numba.njit``
loop that calls the controller's compiled step ``cc.step_fn`` (a jitted function passed as an
argument) and the disturbed plant's RK4 step :func:`telecrane.plant.rk4_step_nb` (the crane
kernels with the wind and fault kernels evaluated at every stage). Both engines do the same
arithmetic in the same order; a test shows they agree to 1e-9.

Numba cannot cache a function one of whose arguments is another jitted function (the
argument's type names that function object, which is new in every process). So for each
controller step function a tiny module that imports it *by name* and wraps the loop body is
generated in a cache folder (``$TELECRANE_CACHE_DIR``, else ``~/.cache/telecrane/loops``) and
compiled with ``cache=True``; its file carries a fingerprint of the package's sources, so any
change of telecrane rebuilds it. Without a writable folder the loop falls back to passing
``step_fn`` as an argument (compiled once per process, about 3 s).

Divergence
----------
A run stops with ``status="diverged"`` at the first sample whose true state is non-finite, has
a rope length ``s <= bounds.s_min``, a swing ``|theta| > bounds.theta_max``, a luff angle
outside ``[bounds.psi_min, bounds.psi_max]``, an extension outside ``[bounds.q_min,
bounds.q_max]``, or whose input ``u`` is non-finite; the result
keeps every sample before it and its message names the time, the state and its value.

Determinism: the same scenario gives bit-identical results (the only random input, sensor
noise, is drawn from ``numpy.random.default_rng(Scenario.seed)``).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib
import importlib.util
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, NamedTuple

import numba
import numpy as np

from telecrane.budget import check_run
from telecrane.crane.model import CraneModel
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.errors import ConfigError, ModelError
from telecrane.plant import (
    EXTENSION,
    NONFINITE,
    OK,
    PSI_HIGH,
    PSI_LOW,
    ROPE,
    THETA,
    check_bounds_nb,
    rk4_step_nb,
)
from telecrane.results import SimulationResult
from telecrane.scenario import Scenario

__all__ = ["ENGINES", "build_controller", "run_case", "simulate"]

#: Engines of :func:`simulate`.
ENGINES = ("compiled", "numpy")

# divergence codes (shared by both engines; 0-5 are those of telecrane.plant.check_bounds_nb)
_OK, _NONFINITE_X, _ROPE, _THETA = OK, NONFINITE, ROPE, THETA
_PSI_LOW, _PSI_HIGH, _EXTENSION = PSI_LOW, PSI_HIGH, EXTENSION
_NONFINITE_U = 6
_MODEL_REJECTED = 7


# ----------------------------------------------------------------------------- set-up
class _Setup(NamedTuple):
    scn: Scenario
    plant: CraneModel
    nominal: CraneModel
    ctrl: Any
    x0: np.ndarray
    ref: np.ndarray
    n: int
    wind: WindPulse
    faults: ActuatorFaults
    noise: np.ndarray  # (n, 10) or (1, 10) zeros when inactive
    use_noise: bool


def build_controller(
    cfg: Any, plant: CraneModel | None = None, wind: Any = None, faults: Any = None,
    limits: Any = None,
) -> Any:  # fmt: skip
    """The controller object (``init/step/compile/continuous_form``) that a config describes.

    The oracle ``foc`` is given the true plant and disturbances (``with_truth``); every other
    controller knows only the nominal model it is handed in ``init``/``compile``. ``limits``
    (an ``ActuatorLimits``) wraps the controller's output (``with_limits``).
    """
    from telecrane.controllers import controller_from_config, with_limits

    ctrl = controller_from_config(cfg)
    if hasattr(ctrl, "with_truth"):
        ctrl = ctrl.with_truth(plant=plant, wind=wind, faults=faults)
    return with_limits(ctrl, limits)


def _setup(scn: Scenario) -> _Setup:
    plant = CraneModel(params=scn.plant, options=scn.model_options)
    nominal = CraneModel(params=scn.nominal, options=scn.model_options)
    x0 = scn.resolved_x0()
    ref = scn.resolved_ref()
    plant._check_x(x0)  # clear ModelError for a bad initial state
    n = scn.n_steps
    wind = scn.wind if scn.wind is not None else WindPulse.none()
    faults = (scn.faults if scn.faults is not None else ActuatorFaults.none()).for_model(plant)
    ctrl = build_controller(scn.controller, plant, wind, faults, scn.limits)
    std = scn.sensor_noise.std
    if np.any(std > 0):
        rng = np.random.default_rng(scn.seed)
        noise = rng.standard_normal((n, 10)) * std
        use_noise = True
    else:
        noise = np.zeros((1, 10))
        use_noise = False
    return _Setup(scn, plant, nominal, ctrl, x0, ref, n, wind, faults, noise, use_noise)


def _message(code: int, t: float, x: np.ndarray, u: np.ndarray | None, bounds, extra="") -> str:
    names = ("phi", "psi", "q", "s", "theta", "phi_dot", "psi_dot", "q_dot", "s_dot", "theta_dot")
    if code == _NONFINITE_X:
        bad = [f"{names[i]} = {x[i]!r}" for i in range(10) if not math.isfinite(x[i])]
        return f"diverged at t = {t:.6g} s: non-finite state ({', '.join(bad)})"
    if code == _ROPE:
        return (
            f"diverged at t = {t:.6g} s: rope length s = {x[3]:.6g} m <= {bounds.s_min:g} m "
            "(the rope went through zero)"
        )
    if code == _THETA:
        return (
            f"diverged at t = {t:.6g} s: swing theta = {x[4]:.6g} rad "
            f"({math.degrees(x[4]):.4g} deg) beyond the bound |theta| <= "
            f"{bounds.theta_max:.6g} rad"
        )
    if code in (_PSI_LOW, _PSI_HIGH):
        return (
            f"diverged at t = {t:.6g} s: luff psi = {x[1]:.6g} rad ({math.degrees(x[1]):.4g} "
            f"deg) outside [{bounds.psi_min:.6g}, {bounds.psi_max:.6g}] rad"
        )
    if code == _EXTENSION:
        return (
            f"diverged at t = {t:.6g} s: boom extension q = {x[2]:.6g} m outside "
            f"[{bounds.q_min:.6g}, {bounds.q_max:.6g}] m"
        )
    if code == _NONFINITE_U:
        return f"diverged at t = {t:.6g} s: the controller returned a non-finite input u = {u}"
    if code == _MODEL_REJECTED:
        return f"diverged at t = {t:.6g} s: the plant model rejected a state ({extra})"
    return "ok"


def _check_np(x: np.ndarray, b) -> int:
    if not np.all(np.isfinite(x)):
        return _NONFINITE_X
    if not x[3] > b.s_min:
        return _ROPE
    if abs(x[4]) > b.theta_max:
        return _THETA
    if x[1] < b.psi_min:
        return _PSI_LOW
    if x[1] > b.psi_max:
        return _PSI_HIGH
    if x[2] < b.q_min or x[2] > b.q_max:
        return _EXTENSION
    return _OK


# ----------------------------------------------------------------------------- NumPy engine
def _f_np(model: CraneModel, wind: WindPulse, faults: ActuatorFaults, t: float, x, u):
    """dx/dt of the disturbed plant under the input u (NumPy reference path)."""
    q, dq = x[:5], x[5:]
    Q = model.generalized_force(q, dq, u, wind=wind.forces(t), fault=faults.force(t, q, dq, u))
    out = np.empty(10)
    out[:5] = dq
    out[5:] = model.accelerations(q, dq, Q)
    return out


def _rk4_np(f, t: float, x: np.ndarray, h: float) -> np.ndarray:
    """One classical RK4 step (the same operation order as the compiled kernel)."""
    hh = 0.5 * h
    k1 = f(t, x)
    k2 = f(t + hh, x + hh * k1)
    k3 = f(t + hh, x + hh * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def _n_stored(n: int, store_every: int) -> int:
    """Rows kept of ``n`` samples when every ``store_every``-th is stored (k = 0, N, 2N, ...)."""
    return -(-n // store_every)


def _trim(a: np.ndarray, keep: int) -> np.ndarray:
    """The first ``keep`` rows of ``a`` (no copy when that is all of it)."""
    return a if a.shape[0] == keep else a[:keep].copy()


def _alloc(n: int, store_every: int = 1):
    """Output arrays (t, x, u, info) for the stored samples of an ``n``-sample run."""
    m = _n_stored(n, store_every)
    return (
        np.zeros(m),
        np.zeros((m, 10)),
        np.zeros((m, 3)),
        np.full((m, 6), np.nan),
    )


def _run_sampled_numpy(st: _Setup):
    scn = st.scn
    Ts, m = scn.Ts, scn.substeps
    h = Ts / m
    b = scn.bounds
    se = scn.store_every
    t_out, x_out, u_out, info_out = _alloc(st.n, se)
    state = st.ctrl.init(st.nominal, st.ref, st.x0, Ts, st.n)
    x = st.x0.copy()
    code, k_fail, extra = _OK, st.n, ""
    t_loop = time.perf_counter()
    for k in range(st.n):
        t = k * Ts
        code = _check_np(x, b)
        if code:
            k_fail = k
            break
        y = x + st.noise[k] if st.use_noise else x
        state, u, info = st.ctrl.step(state, k, t, y)
        u = np.asarray(u, dtype=float)
        if not np.all(np.isfinite(u)):
            code, k_fail = _NONFINITE_U, k
            break
        if k % se == 0:
            r = k // se
            t_out[r], x_out[r], u_out[r], info_out[r] = t, x, u, info
        if k == st.n - 1:
            break

        def f(tt, xx, u=u):
            return _f_np(st.plant, st.wind, st.faults, tt, xx, u)

        try:
            for j in range(m):
                x = _rk4_np(f, t + j * h, x, h)
        except ModelError as exc:
            code, k_fail, extra = _MODEL_REJECTED, k + 1, str(exc)
            break
    loop = time.perf_counter() - t_loop
    return t_out, x_out, u_out, info_out, code, k_fail, x, extra, loop


# ----------------------------------------------------------------------------- compiled engine
@numba.njit(inline="always")
def _sampled_loop_body(
    step_fn, cparams, cstate, p, pw, pf, x0, Ts, substeps, n, noise, use_noise, bounds,
    t_out, x_out, u_out, info_out, x_last, store_every,
):  # fmt: skip
    """The fused sampled-data loop; returns (code, k_fail). Outputs are written in place.

    Sample ``k`` is stored in row ``k // store_every`` when ``k % store_every == 0`` (the
    outputs have ``ceil(n / store_every)`` rows); the arithmetic does not depend on it.
    Inlined into the cached per-controller loops of :func:`_compiled_loop` (and into the
    uncached fallback :func:`_sampled_loop_nb`).
    """
    x = x0.copy()
    y = np.empty(10)
    u = np.zeros(3)
    info = np.zeros(6)
    work = np.empty((8, 10))  # telecrane.plant.WORK_SHAPE
    h = Ts / substeps
    code = 0
    k_fail = n
    for k in range(n):
        t = k * Ts
        code = check_bounds_nb(x, bounds)
        if code != 0:
            k_fail = k
            break
        if use_noise:
            for i in range(10):
                y[i] = x[i] + noise[k, i]
        else:
            for i in range(10):
                y[i] = x[i]
        step_fn(cparams, cstate, k, t, y, u, info)
        if not (math.isfinite(u[0]) and math.isfinite(u[1]) and math.isfinite(u[2])):
            code = 6
            k_fail = k
            break
        if k % store_every == 0:
            r = k // store_every
            t_out[r] = t
            for i in range(10):
                x_out[r, i] = x[i]
            for i in range(3):
                u_out[r, i] = u[i]
            for i in range(6):
                info_out[r, i] = info[i]
        if k == n - 1:
            break
        for j in range(substeps):
            rk4_step_nb(p, pw, pf, t + j * h, x, u, h, work)
    for i in range(10):
        x_last[i] = x[i]
    return code, k_fail


# Not cache=True: a jitted-function argument makes the signature process-specific (its type
# names the function object), so numba would write a new cache entry on every run instead of
# reusing one. This is the fallback for step functions that are not module-level names.
@numba.njit(nogil=True)
def _sampled_loop_nb(
    step_fn, cparams, cstate, p, pw, pf, x0, Ts, substeps, n, noise, use_noise, bounds,
    t_out, x_out, u_out, info_out, x_last, store_every,
):  # fmt: skip
    """The fused loop with the controller's step function as an argument (uncached)."""
    return _sampled_loop_body(
        step_fn, cparams, cstate, p, pw, pf, x0, Ts, substeps, n, noise, use_noise, bounds,
        t_out, x_out, u_out, info_out, x_last, store_every,
    )  # fmt: skip


# Both loops release the GIL (nogil=True): each call owns its arrays, so several runs can go on
# at once in threads of one process (measured on the 2-core machine: two concurrent 45 s runs
# take 0.62 s each against 0.34 s alone, so threads give about 1.24x; a process pool 1.45x).
_LOOP_TEMPLATE = '''"""Generated by telecrane.simulate: the fused loop for {module}.{name}.

Do not edit (rewritten when the telecrane sources change).

telecrane source fingerprint: {fingerprint}
"""
import numba

from telecrane.simulate import _sampled_loop_body
from {module} import {name} as step_fn


@numba.njit(cache=True, nogil=True)
def loop(
    cparams, cstate, p, pw, pf, x0, Ts, substeps, n, noise, use_noise, bounds,
    t_out, x_out, u_out, info_out, x_last, store_every,
):
    return _sampled_loop_body(
        step_fn, cparams, cstate, p, pw, pf, x0, Ts, substeps, n, noise, use_noise, bounds,
        t_out, x_out, u_out, info_out, x_last, store_every,
    )
'''

_LOOPS: dict[tuple[str, str], Any] = {}


@functools.lru_cache(maxsize=1)
def _source_fingerprint() -> str:
    """Hash of every telecrane source file: a generated loop is rebuilt when any changes.

    Numba's cache tracks only the file of the cached function, not the functions it calls;
    putting this fingerprint into the generated file makes any change of the package (the
    controller's step, the plant kernels, this module) invalidate the cached loop.
    """
    import telecrane

    root = Path(telecrane.__file__).parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


#: Generated loops not used for this long are pruned (another installed version of telecrane
#: may share the folder: its loops are kept while it is in use) [s].
_PRUNE_AGE = 30 * 86400.0


def _private_dir(c: Path) -> bool:
    """Create ``c`` as a 0700 folder, or accept it if it is ours and not writable by others."""
    try:
        c.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = c.stat()
    except OSError:
        return False
    own = not hasattr(os, "getuid") or st.st_uid == os.getuid()
    return own and not (st.st_mode & 0o022)


def _writable(c: Path) -> bool:
    try:
        probe = c / f".probe-{os.getpid()}"
        probe.write_text("")
        probe.unlink()
        return True
    except OSError:
        return False


def _loop_dir() -> tuple[Path | None, bool]:
    """The folder of the generated loops and whether it is writable.

    ``$TELECRANE_CACHE_DIR``, else ``$XDG_CACHE_HOME/telecrane/loops`` (``~/.cache/...``),
    else a per-user 0700 folder ``telecrane-loops-<uid>`` in the system temp folder (never a
    shared one: numba's cache holds pickles, which another local user could plant there). An
    existing read-only folder is still used for reading (a valid loop in it is loaded, not
    recompiled). ``(None, False)`` when there is none.
    """
    env = os.environ.get("TELECRANE_CACHE_DIR")
    if env:
        candidates = [(Path(env), False)]
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        home = Path(xdg) if xdg else Path.home() / ".cache"
        uid = os.getuid() if hasattr(os, "getuid") else "user"
        tmp = Path(tempfile.gettempdir()) / f"telecrane-loops-{uid}"
        candidates = [(home / "telecrane" / "loops", False), (tmp, True)]
    readable = None
    for c, private in candidates:
        if private and not _private_dir(c):
            continue
        if not private:
            try:
                c.mkdir(parents=True, exist_ok=True)
            except OSError:
                pass
        if not c.is_dir():
            continue
        if _writable(c):
            return c, True
        readable = readable or c
    return readable, False


_WARNED: set[str] = set()


def _warn_cache(reason: str) -> None:
    """Warn once per process that the loop cache is not used (each run then compiles)."""
    if reason in _WARNED:
        return
    _WARNED.add(reason)
    import warnings

    warnings.warn(
        f"telecrane: the compiled-loop cache is skipped ({reason}); every process compiles "
        "the simulation loop again (2-3 s). Set TELECRANE_CACHE_DIR to a writable folder of "
        "your own to keep it.",
        RuntimeWarning,
        stacklevel=3,
    )


def _prune(directory: Path, prefix: str, keep: str) -> None:
    """Remove generated loops of other source fingerprints unused for :data:`_PRUNE_AGE`.

    Another installed version of telecrane (another fingerprint) sharing the folder keeps its
    loop while it is used, so two versions do not evict each other's cache.
    """
    now = time.time()
    for old in directory.glob(f"{prefix}*.py"):
        if old.stem == keep:
            continue
        try:
            if now - old.stat().st_mtime < _PRUNE_AGE:
                continue
            old.unlink()
            for cached in (directory / "__pycache__").glob(f"{old.stem}.*"):
                cached.unlink()
        except OSError:
            pass


def _compiled_loop(step_fn: Any):
    """A cached fused loop specialised to ``step_fn``, or None (use the uncached fallback).

    Numba caches a jitted function that calls another by its *global name*, so for a
    module-level step function a tiny module importing it by name is generated (under
    ``$TELECRANE_CACHE_DIR``, else ``~/.cache/telecrane/loops``) and its loop compiled with
    ``cache=True``: later processes load it in a fraction of a second instead of compiling the
    fused loop again (about 2-3 s).
    """
    py = getattr(step_fn, "py_func", None)
    module = getattr(py, "__module__", None)
    name = getattr(py, "__name__", None)
    if module is None or name is None or "<" in name:
        return None
    key = (module, name)
    if key in _LOOPS:
        return _LOOPS[key]
    try:
        mod_obj = importlib.import_module(module)
    except ImportError:
        return None
    if getattr(mod_obj, name, None) is not step_fn:
        return None
    directory, writable = _loop_dir()
    if directory is None:
        _warn_cache("no cache folder could be created")
        return None
    fp = _source_fingerprint()
    text = _LOOP_TEMPLATE.format(module=module, name=name, fingerprint=fp)
    fname = f"loop_{module.replace('.', '_')}__{name}_{fp}.py"
    path = directory / fname
    try:
        valid = path.exists() and path.read_text() == text
        if not valid and not writable:
            _warn_cache(f"{directory} is read-only and holds no loop of this version")
            return None
        if not valid:
            tmp = directory / f".{fname}.{os.getpid()}.tmp"
            tmp.write_text(text)
            os.replace(tmp, path)
        if writable:
            os.utime(path)  # in use: other versions' pruning keeps it
            _prune(directory, f"loop_{module.replace('.', '_')}__{name}_", path.stem)
        mod_name = f"_telecrane_loop_{module.replace('.', '_')}__{name}_{fp}"
        spec = importlib.util.spec_from_file_location(mod_name, path)
        if spec is None or spec.loader is None:
            return None
        gen = importlib.util.module_from_spec(spec)
        sys.modules[mod_name] = gen
        spec.loader.exec_module(gen)
    except (OSError, RuntimeError) as exc:  # RuntimeError: numba finds no cache locator
        _warn_cache(f"{directory}: {type(exc).__name__}: {exc}")
        return None
    _LOOPS[key] = gen.loop
    return gen.loop


def _tiny_args(cc, args):
    """The loop's arguments for a 1-sample run on a copy of the controller state."""
    a = list(args)
    a[1] = cc.copy().state
    a[8] = 1
    a[12], a[13], a[14], a[15] = (
        np.zeros(1), np.zeros((1, 10)), np.zeros((1, 3)), np.zeros((1, 6)),
    )  # fmt: skip
    a[16] = np.empty(10)
    return tuple(a)


def _warm(loop, cc, args) -> None:
    """Trigger the loop's JIT compilation or cache load outside the timed region."""
    if not getattr(loop, "signatures", None):
        loop(*_tiny_args(cc, args))


def _run_sampled_compiled(st: _Setup):
    scn = st.scn
    cc = st.ctrl.compile(st.nominal, st.ref, st.x0, scn.Ts, st.n)
    t_out, x_out, u_out, info_out = _alloc(st.n, scn.store_every)
    x_last = np.empty(10)
    loop = _compiled_loop(cc.step_fn)
    args = (
        cc.params,
        cc.state,
        st.plant.packed,
        st.wind.packed,
        st.faults.packed,
        st.x0.copy(),
        float(scn.Ts),
        int(scn.substeps),
        int(st.n),
        st.noise,
        bool(st.use_noise),
        scn.bounds.packed,
        t_out,
        x_out,
        u_out,
        info_out,
        x_last,
        int(scn.store_every),
    )
    if loop is None:
        _sampled_loop_nb(cc.step_fn, *_tiny_args(cc, args))  # JIT outside the timed loop
        t_loop = time.perf_counter()
        code, k_fail = _sampled_loop_nb(cc.step_fn, *args)
    else:
        _warm(loop, cc, args)
        t_loop = time.perf_counter()
        code, k_fail = loop(*args)
    elapsed = time.perf_counter() - t_loop
    return t_out, x_out, u_out, info_out, int(code), int(k_fail), x_last, "", elapsed


# ----------------------------------------------------------------------------- continuous mode
def _run_continuous(st: _Setup):
    scn = st.scn
    form = st.ctrl.continuous_form(st.nominal, st.ref, st.x0)
    Ts, m = scn.Ts, scn.substeps
    h = Ts / m
    b = scn.bounds
    nz = int(np.asarray(form.z0).size)
    se = scn.store_every
    t_out, x_out, u_out, info_out = _alloc(st.n, se)
    X = np.concatenate([st.x0, np.asarray(form.z0, dtype=float).ravel()])
    code, k_fail, extra = _OK, st.n, ""
    noise = st.noise
    t_loop = time.perf_counter()

    for k in range(st.n):
        t = k * Ts
        x = X[:10]
        code = _check_np(x, b)
        if code:
            k_fail = k
            break
        dn = noise[k] if st.use_noise else 0.0
        u = np.asarray(form.u_fn(t, x + dn, X[10:]), dtype=float)
        if not np.all(np.isfinite(u)):
            code, k_fail = _NONFINITE_U, k
            break
        if k % se == 0:
            r = k // se
            t_out[r], x_out[r], u_out[r] = t, x, u
        if k == st.n - 1:
            break

        def F(tt, XX, dn=dn):
            xx, zz = XX[:10], XX[10:]
            y = xx + dn
            uu = np.asarray(form.u_fn(tt, y, zz), dtype=float)
            out = np.empty(10 + nz)
            out[:10] = _f_np(st.plant, st.wind, st.faults, tt, xx, uu)
            if nz:
                out[10:] = form.dz_fn(tt, y, zz)
            return out

        try:
            for j in range(m):
                X = _rk4_np(F, t + j * h, X, h)
        except ModelError as exc:
            code, k_fail, extra = _MODEL_REJECTED, k + 1, str(exc)
            break
    loop = time.perf_counter() - t_loop
    return t_out, x_out, u_out, info_out, code, k_fail, X[:10].copy(), extra, loop


# ----------------------------------------------------------------------------- public API
def simulate(
    scn: Scenario,
    engine: str | None = None,
    *,
    max_memory: int | str | None = None,
    mismatch: bool = True,
) -> SimulationResult:
    """Run one closed-loop scenario and return its labelled result.

    Parameters
    ----------
    scn : Scenario
        The fully resolved run (:func:`telecrane.scenario.paper_scenario` builds the paper's).
    engine : {"compiled", "numpy"} or None
        ``"compiled"``: the fused numba loop (sampled mode only). ``"numpy"``: the readable
        reference loop. None (default): ``"compiled"`` for ``mode="sampled"``, ``"numpy"`` for
        ``mode="continuous"`` (the only engine of that mode).
    max_memory : int, str or None
        Refuse the run (:class:`telecrane.budget.RunTooLargeError`, before anything is
        allocated) when its estimated memory exceeds this many bytes (or a size such as
        ``"8GiB"``). None: ``$TELECRANE_MAX_MEMORY``, else 2 GiB. ``scn.store_every`` keeps every
        N-th sample only, for long runs.
    mismatch : bool
        Fill ``result.H``, the lumped mismatch that ``Lhat`` estimates
        (:mod:`telecrane.mismatch`, one compiled pass over the samples, about 7 % of a run);
        False leaves it NaN, for callers that keep only metrics (:func:`run_case`).

    Returns
    -------
    SimulationResult
        ``status="diverged"`` (not an exception) if a divergence check tripped; the samples
        before it are kept and ``message`` names the time and the state.
    """
    if not isinstance(scn, Scenario):
        raise ConfigError(
            f"simulate: expected a telecrane.scenario.Scenario, got {type(scn).__name__}; build "
            "one with paper_scenario(...) or Scenario.from_dict(...)."
        )
    if engine is None:
        engine = "compiled" if scn.mode == "sampled" else "numpy"
    if engine not in ENGINES:
        raise ConfigError(f"simulate: engine expected one of {list(ENGINES)}, got {engine!r}.")
    if scn.mode == "continuous" and engine == "compiled":
        raise ConfigError(
            "simulate: the continuous mode runs on the NumPy engine only (the controllers' "
            "continuous forms are NumPy functions); pass engine='numpy' or engine=None."
        )
    check_run(scn, engine, max_memory)
    st = _setup(scn)
    t0 = time.perf_counter()
    if scn.mode == "continuous":
        out = _run_continuous(st)
    elif engine == "numpy":
        out = _run_sampled_numpy(st)
    else:
        out = _run_sampled_compiled(st)
    total = time.perf_counter() - t0
    t_out, x_out, u_out, info_out, code, k_fail, x_fail, extra, wall = out
    if code == _OK:
        status, message, t_fail = "ok", f"reached t_end = {scn.t_end:g} s", math.nan
        keep = _n_stored(st.n, scn.store_every)
    else:
        t_fail = k_fail * scn.Ts
        keep = _n_stored(k_fail, scn.store_every)
        u_bad = None
        if code == _NONFINITE_U:
            u_bad = "non-finite"
        status = "diverged"
        message = _message(code, t_fail, np.asarray(x_fail), u_bad, scn.bounds, extra)
    t_k, x_k, u_k = _trim(t_out, keep), _trim(x_out, keep), _trim(u_out, keep)
    H = None  # NaN in the result
    if mismatch and t_k.shape[0]:
        from telecrane.mismatch import mismatch_along

        H = mismatch_along(scn, t_k, x_k, u_k)
    return SimulationResult(
        t=t_k,
        x=x_k,
        u=u_k,
        ref=st.ref,
        e=info_out[:keep, :3].copy(),
        Lhat=info_out[:keep, 3:].copy(),
        H=H,
        status=status,
        message=message,
        t_fail=t_fail,
        scenario=scn.to_dict(),
        engine=engine,
        mode=scn.mode,
        wall_time=wall,
        setup_time=total - wall,
    )


def run_case(config: dict, seed: int) -> dict:
    """Run one scenario given as a dict and return a flat dict of its metrics. Pure.

    Builds the scenario with :meth:`Scenario.from_dict` (strict), sets its sensor-noise seed,
    runs it on the compiled engine (NumPy for the continuous mode) and returns
    :func:`telecrane.metrics.summary` (``Mp_psi``, ``ts_q``, ``ess_s``, ``iae_theta``, ...; NaN
    for a diverged run) plus ``status``, ``message``, ``t_fail`` (NaN when ok), ``wall_time``
    (seconds of the whole ``simulate`` call, set-up and any JIT/cache load included) and
    ``seed``. The sweep helper maps this function over draws.
    """
    from telecrane.metrics import summary

    scn = Scenario.from_dict(config)
    scn = dataclasses.replace(scn, seed=int(seed))
    t0 = time.perf_counter()
    res = simulate(scn, mismatch=False)  # only metrics are returned
    wall = time.perf_counter() - t0
    out: dict[str, Any] = dict(summary(res))
    out["status"] = res.status
    out["message"] = res.message
    out["t_fail"] = float(res.t_fail)
    out["wall_time"] = wall
    out["seed"] = int(seed)
    return out
