"""The C text of the fractional-order core shared by NFOC and the FOC oracle (``tc_fo_params``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from telecrane.errors import ConfigError
from telecrane.export.ctext import c_array, c_inline, stream_block, stream_mem_size
from telecrane.export.laws import LawContext, Member

#: Largest state the generator writes (bytes, in double precision). The exact history keeps
#: every sample (n_max x channels reals per operator): a 45 s run at 1 ms needs megabytes.
MAX_STATE_BYTES = 1 << 20


def same_stream(a: Any, b: Any) -> bool:
    """The two StreamParams tuples hold identical numbers (the C tables are the run's)."""
    for x, y in zip(a, b, strict=True):
        if isinstance(x, np.ndarray):
            if not np.array_equal(x, y):
                return False
        elif x != y:
            return False
    return True


def fo_streams(ctx: LawContext, need_integral: bool) -> tuple[Any, Any, Any]:
    """The (D^alpha, outer, I^{2-alpha}) Stream objects of the law, checked against ``ctx``."""
    from telecrane.controllers.nfoc import _n_max, _streams
    from telecrane.controllers.nfoc_robust import NFOCRobustConfig, robust_streams

    cfg = ctx.scenario.controller
    da, outer, integ = _streams(cfg, float(ctx.scenario.Ts), _n_max(ctx.setup.n), need_integral)
    if isinstance(cfg, NFOCRobustConfig):
        da, outer, _ = robust_streams(cfg, float(ctx.scenario.Ts), ctx.setup.n)
    pairs = [(da.params, ctx.params.da_p), (outer.params, ctx.params.outer_p)]
    if need_integral:
        pairs.append((integ.params, ctx.params.int_p))
    if not all(same_stream(a, b) for a, b in pairs):
        raise ConfigError(
            "export c: the rebuilt fractional operators differ from the compiled controller's; "
            "this is a bug of the C export."
        )
    return da, outer.stream, integ


def check_size(name: str, members: tuple[Member, ...], history: str) -> None:
    """Refuse a state above :data:`MAX_STATE_BYTES` with a message saying what to change."""
    n_bytes = 8 * sum(max(m.count, 1) for m in members)
    if n_bytes > MAX_STATE_BYTES:
        hint = (
            "use history='fast' (sum-of-exponentials, O(1) memory) or a shorter t_end"
            if history == "exact"
            else "shorten t_end or raise Ts"
        )
        raise ConfigError(
            f"export c: the {name} state would take {n_bytes / 2**20:.1f} MiB (history="
            f"{history!r}), more than the {MAX_STATE_BYTES / 2**20:.0f} MiB an embedded target "
            f"can hold; {hint}."
        )


def fo_block(ctx: LawContext, model_table: str) -> tuple[str, str, tuple[Member, ...], list[str]]:
    """Tables, the ``tc_fo_params`` initializer, state members and provenance of the core."""
    P = ctx.params
    da, outer, _ = fo_streams(ctx, False)
    t_da, i_da, h_da = stream_block("tc_da", da)
    t_out, i_out, h_out = stream_block("tc_outer", outer)
    flags = [int(v) for v in P.flags]
    init = (
        "{\n"
        f"    /* .p = */ {model_table},\n"
        f"    /* .qd = */ {c_inline(P.qd)},\n"
        f"    /* .lam = */ {c_inline(P.lam)},\n"
        f"    /* .rho = */ {c_inline(P.rho)},\n"
        f"    /* .eta = */ {c_inline(P.eta)},\n"
        f"    /* .boundary = */ {c_inline(P.boundary)},\n"
        f"    /* .sw_code = */ {flags[3]}, /* .alpha_one = */ {flags[0]}, "
        f"/* .split = */ {flags[4]}, /* .rates = */ {flags[5] if len(flags) > 5 else 0},\n"
        f"    /* .inv_ts = */ {c_inline([P.inv_ts])[1:-1]},\n"
        f"    /* .da = */ {i_da},\n"
        f"    /* .outer = */ {i_out}\n"
        "}"
    )
    members = (
        Member("da_mem", stream_mem_size(da)),
        Member("outer_mem", stream_mem_size(outer)),
        Member("outer_prev", 3),
    )
    prov = [f"D^alpha: {h_da}", f"outer D^(2(1-alpha)): {h_out}"]
    return f"{t_da}\n{t_out}", init, members, prov


def model_table(name: str, packed: Any, what: str) -> str:
    """The packed crane parameters as a table."""
    return c_array(name, packed, f"packed crane parameters of the {what} (CraneModel.packed)")


FO_MEM = "{s->da_mem, s->outer_mem, s->outer_prev}"
"""C initializer of a ``tc_fo_mem`` view of the generated state ``s``."""
