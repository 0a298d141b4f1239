"""Fractional calculus for telecrane (knows nothing of cranes).

Operators (*what*): :class:`CaputoDerivative`, :class:`RiemannLiouvilleDerivative`,
:class:`FractionalIntegral`. Whole-signal methods (*how*): :class:`GrunwaldLetnikov`,
:class:`L1`, :class:`ProductTrapezoidal` through :func:`evaluate`. Streaming evaluation with
exact or fast (sum-of-exponentials) history: :func:`stream`, :func:`stream_step_nb`.
:func:`mittag_leffler` and the fractional ODE solver :func:`solve_fode`. See
``docs/fractional.md``.
"""

from __future__ import annotations

from telecrane.fractional.operators import (
    CaputoDerivative,
    FractionalIntegral,
    FractionalOperator,
    RiemannLiouvilleDerivative,
)
from telecrane.fractional.soe import SOE, soe_power_kernel
from telecrane.fractional.stream import (
    Stream,
    StreamParams,
    StreamState,
    stream,
    stream_step_nb,
)

__all__ = [
    "SOE",
    "CaputoDerivative",
    "FractionalIntegral",
    "FractionalOperator",
    "RiemannLiouvilleDerivative",
    "Stream",
    "StreamParams",
    "StreamState",
    "soe_power_kernel",
    "stream",
    "stream_step_nb",
]

from telecrane.fractional.fode import FODESolution, solve_fode
from telecrane.fractional.methods import (
    L1,
    GrunwaldLetnikov,
    Method,
    ProductTrapezoidal,
    evaluate,
)
from telecrane.fractional.mittag_leffler import mittag_leffler

__all__ += [
    "L1",
    "FODESolution",
    "GrunwaldLetnikov",
    "Method",
    "ProductTrapezoidal",
    "evaluate",
    "mittag_leffler",
    "solve_fode",
]
