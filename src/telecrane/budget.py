"""How big a run is before it runs: memory and time estimates, and the limit on memory.

:func:`estimate_run` adds up what :func:`telecrane.simulation.simulate` allocates for a scenario
(the stored result arrays, their copies while saving, the sensor-noise draw and the fractional
controllers' weights and histories) and gives a rough wall-time estimate; :func:`check_run`
refuses, before anything is allocated, a run whose memory exceeds the limit, with one line that
gives the estimate and the ways out (keep every N-th sample, a shorter horizon, a higher limit).

The limit is :data:`DEFAULT_MAX_MEMORY` (2 GiB) unless raised by the ``max_memory`` argument
of :func:`telecrane.simulation.simulate` (``telecrane simulate --max-memory``) or the environment
variable ``TELECRANE_MAX_MEMORY`` (bytes, or a size such as ``8GiB``, ``500MB``).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from typing import Any

from telecrane.errors import ConfigError

__all__ = [
    "DEFAULT_MAX_MEMORY",
    "ENV_MAX_MEMORY",
    "RunEstimate",
    "RunTooLargeError",
    "check_run",
    "estimate_run",
    "format_bytes",
    "parse_size",
]

#: Default memory limit of one run [bytes] (2 GiB).
DEFAULT_MAX_MEMORY = 2 * 1024**3
#: Environment variable that raises (or lowers) the limit.
ENV_MAX_MEMORY = "TELECRANE_MAX_MEMORY"

#: Stored channels per sample: t, the 10 states, the 3 inputs, e (3) and Lhat (3).
STORED_CHANNELS = 23
#: Extra copies of the stored table while a result is built and saved (the e/Lhat split, the
#: contiguous columns handed to Parquet). Measured (tracemalloc, a 600 s run at 1 ms, 96 MB of
#: arrays): the run peaks at 1.3x the arrays, its save at 2.2x; 3x leaves a margin.
SAVE_COPIES = 2
#: Per-sample arrays of a fractional controller (alpha < 1): convolution weights and
#: end-point corrections of its three streams (D^alpha, outer operator, I^(2-alpha)).
FRACTIONAL_WEIGHTS = 6
#: Per-sample history of the exact (O(n^2)) history: 5 + 3 + 15 stream channels.
EXACT_HISTORY = 23
#: Rough compiled-engine cost [s] of one control step and of one RK4 substep (2-core machine,
#: NFOC alpha = 0.9, fast history: 45 s at 1 ms in about 0.4 s).
_STEP_S, _SUBSTEP_S = 6e-6, 3e-6
#: The NumPy engine is about 55x slower (docs/simulation.md).
_NUMPY_FACTOR = 55.0
#: Cost [s] of one (sample, past sample, channel) term of the exact history's convolution.
_EXACT_TERM_S = 1e-9

_UNITS = {"": 1, "b": 1, "k": 1e3, "m": 1e6, "g": 1e9, "t": 1e12}


@dataclass(frozen=True)
class RunEstimate:
    """What a run will allocate and roughly how long it will take.

    Attributes
    ----------
    n_samples : int
        Control samples of the run, ``round(t_end / Ts) + 1``.
    n_stored : int
        Samples kept in the result, ``ceil(n_samples / store_every)``.
    stored_bytes : int
        The result arrays, ``n_stored x 23 channels x 8 bytes``, times ``1 + SAVE_COPIES``.
    fixed_bytes : int
        What does not shrink with ``store_every``: the sensor-noise draw
        (``n_samples x 10 x 8`` bytes, when noise is on) and a fractional controller's weights
        and histories (``n_samples x 6`` or ``x 29`` channels with the exact history).
    seconds : float
        Rough wall time of the loop on one core (order of magnitude only).
    """

    n_samples: int
    n_stored: int
    stored_bytes: int
    fixed_bytes: int
    seconds: float

    @property
    def total_bytes(self) -> int:
        """Peak memory of the run and its save [bytes]."""
        return self.stored_bytes + self.fixed_bytes


def format_bytes(n: float) -> str:
    """A size in binary units (``7.28 TiB``, ``512 MiB``, ``800 B``)."""
    for unit, scale in (("TiB", 1024**4), ("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n:.0f} B"


def _format_seconds(s: float) -> str:
    for unit, scale in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if s >= scale:
            return f"{s / scale:.3g} {unit}"
    return f"{s:.2g} s"


def parse_size(value: Any, where: str = "max_memory") -> int:
    """Bytes from an int/float or a string such as ``"8GiB"``, ``"500MB"``, ``"2e9"``.

    ``k, M, G, T`` are decimal (1000), ``Ki, Mi, Gi, Ti`` binary (1024); a trailing ``B`` is
    optional. Raises :class:`ConfigError` naming ``where`` for anything else or a size <= 0.
    """
    if isinstance(value, bool):
        value = str(value)
    if isinstance(value, int | float):
        size = float(value)
    else:
        text = str(value).strip().lower().replace(" ", "")
        m = re.fullmatch(r"([0-9]*\.?[0-9]+(?:e[+-]?[0-9]+)?)([kmgt]?)(i?)b?", text)
        if m is None:
            raise ConfigError(
                f"{where}: expected a size in bytes such as 8GiB, 500MB or 2e9, got {value!r}."
            )
        base = 1024 ** " kmgt".index(m.group(2) or " ") if m.group(3) else _UNITS[m.group(2)]
        size = float(m.group(1)) * base
    if not (math.isfinite(size) and size > 0):
        raise ConfigError(f"{where}: expected a size > 0 bytes, got {value!r}.")
    return int(size)


def _fixed_channels(scn: Any) -> int:
    channels = 10 if bool((scn.sensor_noise.std > 0).any()) else 0
    cfg = scn.controller
    if getattr(cfg, "alpha", 1.0) != 1.0:
        channels += FRACTIONAL_WEIGHTS
        if getattr(cfg, "history", "fast") == "exact":
            channels += EXACT_HISTORY
    return channels


def estimate_run(scn: Any, engine: str | None = None) -> RunEstimate:
    """Memory and time of ``simulate(scn, engine)``, computed without allocating anything.

    Parameters
    ----------
    scn : Scenario
        The run.
    engine : {"compiled", "numpy"} or None
        The engine (None: the compiled one for the sampled mode).

    Returns
    -------
    RunEstimate
    """
    n = scn.n_steps
    n_stored = -(-n // scn.store_every)
    stored = n_stored * STORED_CHANNELS * 8 * (1 + SAVE_COPIES)
    fixed = n * _fixed_channels(scn) * 8
    seconds = n * (_STEP_S + scn.substeps * _SUBSTEP_S)
    if engine == "numpy" or scn.mode == "continuous":
        seconds *= _NUMPY_FACTOR
    cfg = scn.controller
    if getattr(cfg, "alpha", 1.0) != 1.0 and getattr(cfg, "history", "fast") == "exact":
        seconds += 0.5 * n * n * EXACT_HISTORY * _EXACT_TERM_S
    return RunEstimate(n, n_stored, stored, fixed, seconds)


def _limit(max_memory: Any) -> tuple[int, str]:
    if max_memory is not None:
        return parse_size(max_memory, "max_memory"), "max_memory"
    env = os.environ.get(ENV_MAX_MEMORY)
    if env:
        return parse_size(env, ENV_MAX_MEMORY), ENV_MAX_MEMORY
    return DEFAULT_MAX_MEMORY, "default"


class RunTooLargeError(ConfigError):
    """A run would allocate more memory than the limit (see :func:`check_run`)."""


def check_run(scn: Any, engine: str | None = None, max_memory: Any = None) -> RunEstimate:
    """Refuse a run whose estimated memory exceeds the limit; return its estimate otherwise.

    Parameters
    ----------
    scn : Scenario
        The run.
    engine : str or None
        As in :func:`estimate_run`.
    max_memory : int, float, str or None
        The limit in bytes (or a size string, :func:`parse_size`); None: the environment
        variable ``TELECRANE_MAX_MEMORY``, else :data:`DEFAULT_MAX_MEMORY`.

    Raises
    ------
    RunTooLargeError
        One line with the estimate, the limit and the fixes.
    """
    est = estimate_run(scn, engine)
    limit, source = _limit(max_memory)
    if est.total_bytes <= limit:
        return est
    fixes = []
    room = limit - est.fixed_bytes
    per_row = STORED_CHANNELS * 8 * (1 + SAVE_COPIES)
    if room > per_row:
        every = max(2, math.ceil(est.n_samples / (room // per_row)))
        if every < est.n_samples:
            fixes.append(f"keep every N-th sample with --store-every N (N >= {every} fits)")
    fixes.append("shorten the horizon (t_end) or lengthen Ts")
    fixes.append(
        f"raise the limit (--max-memory, or {ENV_MAX_MEMORY}=16GiB; now "
        f"{format_bytes(limit)}{', the default' if source == 'default' else ''})"
    )
    raise RunTooLargeError(
        f"run too large: {scn.name!r} needs about {format_bytes(est.total_bytes)} of memory "
        f"({est.n_stored:.4g} stored samples x {STORED_CHANNELS} channels x 8 bytes, "
        f"{format_bytes(est.fixed_bytes)} that --store-every does not reduce) and about "
        f"{_format_seconds(est.seconds)} of compute; " + "; ".join(fixes) + "."
    )
