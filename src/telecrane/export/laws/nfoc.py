"""C emitter of the NFOC (43), (46)-(48): ``csrc/tc_nfoc.c`` with the run's tables."""

from __future__ import annotations

from telecrane.export.ctext import c_array, c_inline, stream_block, stream_mem_size
from telecrane.export.laws import LawCode, LawContext, Member, register_law
from telecrane.export.laws._fo import FO_MEM, check_size, fo_block, fo_streams, model_table


def _n_max(P, flags: list[int]) -> int:
    """Samples the law may take: the streams' n_max (alpha = 1: only the integral's, if used)."""
    if not flags[0]:
        return int(P.da_p.n_max)
    return int(P.int_p.n_max) if flags[2] else 0


def emit(ctx: LawContext) -> LawCode:
    """The NFOC's C code for the scenario of ``ctx`` (nominal model, Table 2 gains)."""
    P = ctx.params
    cfg = ctx.scenario.controller
    fo_tables, fo_init, fo_members, prov = fo_block(ctx, "tc_model_p")
    _, _, integ = fo_streams(ctx, bool(cfg.use_estimator))
    t_int, i_int, h_int = stream_block("tc_integ", integ)
    flags = [int(v) for v in P.flags]
    tables = "\n".join(
        [
            model_table("tc_model_p", P.p, "nominal model"),
            fo_tables,
            t_int,
            c_array("tc_W0", P.W0, "W_hat(0) (5x3)"),
        ]
    )
    init = (
        "{\n"
        f"    /* .fo = */ {fo_init},\n"
        f"    /* .beta = */ {c_inline(P.beta)},\n"
        f"    /* .centres = */ {c_inline(P.centres)},\n"
        f"    /* .inv2b2 = */ {c_inline(P.inv2b2)},\n"
        f"    /* .W0 = */ {c_inline(P.W0)},\n"
        f"    /* .use_model = */ {flags[1]}, /* .use_estimator = */ {flags[2]},\n"
        f"    /* .integ = */ {i_int}\n"
        "}"
    )
    members = (
        *fo_members,
        Member("W", 15, init="tc_W0"),
        Member("int_mem", stream_mem_size(integ)),
    )
    check_size("nfoc", members, cfg.history)

    step = (
        f"const tc_nfoc_mem m = {{{FO_MEM}, s->W, s->int_mem}};\n"
        "(void)tr;\n"
        "rc = tc_law_nfoc_step(P, &m, k, xr, ur, ir);"
    )
    return LawCode(
        sources=("tc_nfoc.h", "tc_nfoc.c"),
        include="tc_nfoc.h",
        tables=tables,
        params_type="tc_nfoc_params",
        params_init=init,
        members=members,
        step=step,
        n_max=_n_max(P, flags),
        provenance=(*prov, f"I^(2-alpha): {h_int}"),
    )


register_law("nfoc", emit)
