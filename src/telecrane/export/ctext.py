"""C99 text of numbers, tables and streaming operators for the generated controllers.

Every number is written with Python's shortest round-trip ``repr`` (17 significant digits at
most), which a correctly rounding C compiler reads back to the identical double; infinities
become ``HUGE_VAL`` (a constant expression of ``<math.h>``); NaN is refused.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from telecrane.errors import ConfigError
from telecrane.fractional.operators import (
    CaputoDerivative,
    FractionalIntegral,
    RiemannLiouvilleDerivative,
)
from telecrane.fractional.weights import _binom_coeffs

__all__ = [
    "PT_SERIES_TERMS",
    "c_array",
    "c_inline",
    "c_int_array",
    "c_list",
    "c_real",
    "stream_block",
    "stream_mem_size",
]

#: Terms of the binomial series of the product-trapezoidal start weight (tc_stream.h).
PT_SERIES_TERMS = 64
#: Most channels of one C stream (TC_STREAM_MAX_CHANNELS of tc_stream.h).
MAX_CHANNELS = 16
_PER_LINE = 4


def c_real(v: float) -> str:
    """A C double literal of ``v`` that reads back to the same double (inf: ``HUGE_VAL``)."""
    x = float(v)
    if math.isnan(x):
        raise ConfigError("export c: a table value is NaN; expected finite numbers or +-inf.")
    if math.isinf(x):
        return "HUGE_VAL" if x > 0 else "-HUGE_VAL"
    text = repr(x)
    if "e" not in text and "." not in text:
        text += ".0"
    return text


def c_list(values: Iterable[float], indent: str = "    ") -> str:
    """Comma-separated C literals, ``_PER_LINE`` a line, for an initializer's braces."""
    vals = [c_real(v) for v in np.asarray(list(values), dtype=float).ravel()]
    lines = [
        indent + ", ".join(vals[i : i + _PER_LINE]) + "," for i in range(0, len(vals), _PER_LINE)
    ]
    return "\n".join(lines)


def c_array(name: str, values: Any, comment: str = "") -> str:
    """``static const tc_real name[N] = {...};`` (N >= 1: an empty table gets one zero)."""
    vals = np.asarray(values, dtype=float).ravel()
    if vals.size == 0:
        vals = np.zeros(1)
    head = f"/* {comment} */\n" if comment else ""
    return f"{head}static const tc_real {name}[{vals.size}] = {{\n{c_list(vals)}\n}};\n"


def c_int_array(values: Sequence[int]) -> str:
    """An inline brace list of integers."""
    return "{" + ", ".join(str(int(v)) for v in values) + "}"


def c_inline(values: Any) -> str:
    """An inline brace list of reals (for short vectors inside a struct initializer)."""
    return "{" + ", ".join(c_real(v) for v in np.asarray(values, dtype=float).ravel()) + "}"


def stream_mem_size(stream: Any) -> int:
    """Reals of the C state block of a :class:`telecrane.fractional.stream.Stream`.

    ``c (2 + n_buf) + cs n_exp (1 + moment)``: f0, fprev, the ring (fast: ``lag`` rows) or the
    whole history (exact: ``n_max`` rows), and the exponential sums U (and V) in rows of
    ``cs`` = c rounded up to even (tc_stream.c sweeps blocks of 4 and 2 channels).
    """
    p = stream.params
    c = int(p.n_channels)
    n_buf = p.n_max if p.history == 0 else p.lag
    n_exp = int(p.decay.shape[0])
    cs = (c + 1) // 2 * 2
    return int(c * (2 + n_buf) + cs * n_exp * (1 + p.moment))


def _start_rule(stream: Any) -> tuple[str, float, np.ndarray | None]:
    """(TC_START_* name, order, binomial table) of the stream's start weights e_k."""
    op = stream.op
    if isinstance(op, FractionalIntegral):
        p = op.mu + 1.0
        return "TC_START_PT", p, _binom_coeffs(p, PT_SERIES_TERMS)
    if isinstance(op, RiemannLiouvilleDerivative):
        return "TC_START_RL", float(op.nu), None
    if isinstance(op, CaputoDerivative):
        return "TC_START_NONE", 0.0, None
    raise ConfigError(f"export c: no C form of the operator {op!r}.")


def _check_start(stream: Any, rule: str, order: float, binom: np.ndarray | None) -> None:
    """The C rule of e_k reproduces the stream's own table (checked at a few k, 1e-13)."""
    extra = np.asarray(stream.params.extra)
    if stream.params.kind == 3:  # identity: e_k unused
        return
    ks = sorted({k for k in (0, 1, 2, 3, 4, 5, 17, extra.size - 1) if 0 <= k < extra.size})
    for k in ks:
        if rule == "TC_START_RL":
            e = 1.0 if k == 0 else (1.0 - order) * float(k) ** -order
        elif rule == "TC_START_PT":
            assert binom is not None
            if k == 0:
                e = 0.0
            elif k < 4:
                e = (k - 1.0) ** order - (k - order) * float(k) ** (order - 1.0)
            else:
                x, s = -1.0 / k, 0.0
                for j in range(PT_SERIES_TERMS - 1, 1, -1):
                    s = s * x + binom[j]
                e = float(k) ** order * (s * x * x)
        else:
            e = 0.0
        if not math.isclose(e, float(extra[k]), rel_tol=1e-13, abs_tol=1e-300):
            raise ConfigError(
                f"export c: the start weight e_{k} of {stream.op!r} is {extra[k]!r} in "
                f"telecrane but {e!r} by the C rule; this is a bug of the C export."
            )


def stream_block(prefix: str, stream: Any) -> tuple[str, str, str]:
    """C text of one streaming operator: ``(tables, initializer, provenance comment)``.

    ``tables`` declares ``<prefix>_omega``, ``_decay``, ``_decay_m1``, ``_decay_lag``, ``_w0``,
    ``_w1`` (and ``_binom`` for the fractional integral); ``initializer`` is the ``tc_stream``
    brace initializer referring to them.
    """
    p = stream.params
    if p.n_channels > MAX_CHANNELS:
        raise ConfigError(
            f"export c: a stream of {p.n_channels} channels; the C streams take at most "
            f"{MAX_CHANNELS} (TC_STREAM_MAX_CHANNELS of tc_stream.h)."
        )
    if p.moment and p.lag != 2:  # tc_stream.c writes L dl g as (dl g) + (dl g)
        raise ConfigError(
            f"export c: a first-moment stream with lag {p.lag}; tc_stream.c takes lag 2 (the "
            "product-trapezoidal rule); this is a bug of the C export."
        )
    rule, order, binom = _start_rule(stream)
    _check_start(stream, rule, order, binom)
    n_exp = int(p.decay.shape[0])
    how = (
        f"{stream.op!r}, history={stream.history}, tol={stream.tol:g}, h={stream.h!r} s, "
        f"n_max={p.n_max}, n_exp={n_exp}, measured SOE error={stream.soe_error:.3g}"
    )
    parts = [c_array(f"{prefix}_omega", p.omega, f"convolution weights omega_m ({how})")]
    if n_exp:
        parts.append(c_array(f"{prefix}_decay", p.decay, "exp(-sigma_i)"))
        dm1 = np.expm1(np.log(p.decay))  # exp(-sigma) - 1 with sigma's digits (float build)
        parts.append(c_array(f"{prefix}_decay_m1", dm1, "exp(-sigma_i) - 1"))
        parts.append(c_array(f"{prefix}_decay_lag", p.decay_lag, "exp(-sigma_i L)"))
        parts.append(c_array(f"{prefix}_w0", p.w0, "SOE weights on U"))
        parts.append(c_array(f"{prefix}_w1", p.w1, "SOE weights on V (first moment)"))
    if binom is not None:
        parts.append(c_array(f"{prefix}_binom", binom, f"binomial coefficients C({order!r}, j)"))
    null = "(const tc_real *)0"
    init = (
        "{\n"
        f"        /* .kind = */ {int(p.kind)}, /* .history = */ {int(p.history)},\n"
        f"        /* .n_channels = */ {int(p.n_channels)}, /* .n_max = */ {int(p.n_max)}L,\n"
        f"        /* .lag = */ {int(p.lag)}, /* .scale = */ {c_real(p.scale)},\n"
        f"        /* .omega = */ {prefix}_omega,\n"
        f"        /* .start = */ {rule}, /* .order = */ {c_real(order)},\n"
        f"        /* .binom = */ {prefix + '_binom' if binom is not None else null},\n"
        f"        /* .n_exp = */ {n_exp},\n"
        f"        /* .decay = */ {prefix + '_decay' if n_exp else null},\n"
        f"        /* .decay_m1 = */ {prefix + '_decay_m1' if n_exp else null},\n"
        f"        /* .decay_lag = */ {prefix + '_decay_lag' if n_exp else null},\n"
        f"        /* .w0 = */ {prefix + '_w0' if n_exp else null},\n"
        f"        /* .w1 = */ {prefix + '_w1' if n_exp else null},\n"
        f"        /* .moment = */ {int(p.moment)}\n"
        "    }"
    )
    return "\n".join(parts), init, how
