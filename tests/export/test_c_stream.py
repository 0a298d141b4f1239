"""The C streaming operators (``csrc/tc_stream.c`` + the generated tables) against
:meth:`telecrane.fractional.stream.Stream.run`, for every operator kind and both histories."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from telecrane.export.build import build_shared, csrc_dir
from telecrane.export.ctext import stream_block, stream_mem_size
from telecrane.fractional import (
    CaputoDerivative,
    FractionalIntegral,
    RiemannLiouvilleDerivative,
    stream,
)

from .c_helpers import DP, ptr, require_cc

OPS = [
    CaputoDerivative(0.3),
    CaputoDerivative(0.9),
    CaputoDerivative(1.0),
    RiemannLiouvilleDerivative(0.0),
    RiemannLiouvilleDerivative(0.2),
    RiemannLiouvilleDerivative(0.75),
    FractionalIntegral(0.5),
    FractionalIntegral(1.0),
    FractionalIntegral(1.1),
    FractionalIntegral(1.95),
]
N, C = 600, 3
CASES = [(op, history) for op in OPS for history in ("fast", "exact")]

_WRAPPER = """#include "tc_stream.h"
{tables}
static const tc_stream ops[{n_ops}] = {{
{inits}
}};
long mem_size(int which);
int run(int which, const double *f, long n, double *out, double *mem);
long mem_size(int which) {{ return tc_stream_mem_size(&ops[which]); }}
int run(int which, const double *f, long n, double *out, double *mem)
{{
    long k;
    for (k = 0; k < n; ++k) {{
        if (tc_stream_step(&ops[which], k, mem, f + {c} * k, out + {c} * k) != 0) {{
            return 1;
        }}
    }}
    return 0;
}}
"""


@pytest.fixture(scope="module")
def wrapped(tmp_path_factory):
    """One library holding every case's tables (one compilation for the module)."""
    require_cc()
    tmp = tmp_path_factory.mktemp("streams")
    streams = [stream(op, 1e-3, C, N, history=h) for op, h in CASES]
    blocks = [stream_block(f"t{i}", s) for i, s in enumerate(streams)]
    src = tmp / "wrap.c"
    src.write_text(
        _WRAPPER.format(
            tables="\n".join(b[0] for b in blocks),
            n_ops=len(blocks),
            inits=",\n".join(f"    {b[1]}" for b in blocks),
            c=C,
        )
    )
    lib = ctypes.CDLL(str(build_shared([src, csrc_dir() / "tc_stream.c"], tmp / "w.so")))
    lib.run.argtypes = [ctypes.c_int, DP, ctypes.c_long, DP, DP]
    lib.mem_size.restype = ctypes.c_long
    return lib, streams


def _assert_c_equals_python(lib, case, s, f):
    """The C stream over ``f`` from a zero state equals ``Stream.run`` to 1e-12 relative."""
    ref = s.run(f)
    out = np.empty_like(f)
    mem = np.zeros(stream_mem_size(s))
    assert lib.run(case, ptr(f), f.shape[0], ptr(out), ptr(mem)) == 0
    scale = np.max(np.abs(ref))
    assert scale > 0
    err = np.max(np.abs(out - ref)) / scale
    assert err <= 1e-12, f"{CASES[case]}: largest relative difference {err:.3e}"


@pytest.mark.parametrize("case", range(len(CASES)), ids=[f"{o!r}-{h}" for o, h in CASES])
def test_c_stream_matches_python(wrapped, case):
    lib, streams = wrapped
    s = streams[case]
    assert lib.mem_size(case) == stream_mem_size(s)
    t = np.arange(N) * 1e-3
    f = np.ascontiguousarray(np.stack([np.sin(7 * t) + 0.3, np.exp(-t) * t, 2.0 - t**2], axis=1))
    _assert_c_equals_python(lib, case, s, f)
    # one sample more than n_max is refused
    f2 = np.ascontiguousarray(np.vstack([f, f[-1:]]))
    mem = np.zeros(stream_mem_size(s))
    assert lib.run(case, ptr(f2), N + 1, ptr(np.empty_like(f2)), ptr(mem)) == 1


@pytest.mark.parametrize("case", [i for i, (_, h) in enumerate(CASES) if h == "fast"])
def test_c_stream_flushes_its_sums_as_python_does(wrapped, case):
    """Samples near the flush threshold (1e-200): the sums fall below it and are zeroed every
    FLUSH_EVERY samples in both; a C without that flush would differ by ~1e-5 relative."""
    lib, streams = wrapped
    s = streams[case]
    f = np.zeros((N, C))
    f[:30] = 1e-195 * np.array([1.0, -2.0, 3.0])
    _assert_c_equals_python(lib, case, s, np.ascontiguousarray(f))
