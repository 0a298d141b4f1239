"""C emitter of the FOC oracle (24): the TRUE plant, wind and faults of the scenario baked in."""

from __future__ import annotations

from telecrane.export.ctext import c_array
from telecrane.export.laws import LawCode, LawContext, register_law
from telecrane.export.laws._fo import FO_MEM, check_size, fo_block, model_table


def emit(ctx: LawContext) -> LawCode:
    """The oracle's C code: ``csrc/tc_foc.c`` with the scenario's truth as tables."""
    P = ctx.params
    fo_tables, fo_init, members, prov = fo_block(ctx, "tc_model_p")
    tables = "\n".join(
        [
            model_table("tc_model_p", P.p, "TRUE plant (the oracle knows it)"),
            c_array("tc_pw", P.pw, "true wind pulse (WindPulse.packed: wB, wC, wp, t_on, t_off)"),
            c_array("tc_pf", P.pf, "true actuator faults (ActuatorFaults.packed)"),
            fo_tables,
        ]
    )
    init = f"{{\n    /* .fo = */ {fo_init},\n    /* .pw = */ tc_pw,\n    /* .pf = */ tc_pf\n}}"
    check_size("foc", members, ctx.scenario.controller.history)
    flags = [int(v) for v in P.flags]
    return LawCode(
        sources=("tc_foc.h", "tc_foc.c", "tc_plant.h", "tc_plant.c"),
        include="tc_foc.h",
        tables=tables,
        params_type="tc_foc_params",
        params_init=init,
        members=members,
        step=f"const tc_fo_mem m = {FO_MEM};\nrc = tc_law_foc_step(P, &m, k, tr, xr, ur, ir);",
        n_max=0 if flags[0] else int(P.da_p.n_max),
        provenance=tuple(prov),
    )


register_law("foc", emit)
