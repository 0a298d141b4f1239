"""C emitter of the extended sliding-mode controller (60)-(61)."""

from __future__ import annotations

from telecrane.export.ctext import c_inline
from telecrane.export.laws import LawCode, LawContext, register_law
from telecrane.export.laws._fo import model_table


def emit(ctx: LawContext) -> LawCode:
    """The SMC's C code: ``csrc/tc_smc.c`` with the nominal model and the gains."""
    P = ctx.params
    init = (
        "{\n"
        "    /* .p = */ tc_model_p,\n"
        f"    /* .qd = */ {c_inline(P.qd)},\n"
        f"    /* .lam = */ {c_inline(P.lam)},\n"
        f"    /* .rho = */ {c_inline(P.rho)},\n"
        f"    /* .K = */ {c_inline(P.K)},\n"
        f"    /* .boundary = */ {c_inline(P.boundary)},\n"
        f"    /* .sw_code = */ {int(P.flags[0])}\n"
        "}"
    )
    return LawCode(
        sources=("tc_smc.h", "tc_smc.c"),
        include="tc_smc.h",
        tables=model_table("tc_model_p", P.p, "nominal model"),
        params_type="tc_smc_params",
        params_init=init,
        members=(),
        step="(void)k;\n(void)tr;\n(void)s;\ntc_law_smc_step(P, xr, ur, ir);\nrc = 0;",
    )


register_law("smc", emit)
