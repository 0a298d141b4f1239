"""C emitter of both PIDs: (59) as printed and the LQR-tuned stabilised PID (gains baked in)."""

from __future__ import annotations

from telecrane.export.ctext import c_array, c_inline, c_real
from telecrane.export.laws import LawCode, LawContext, Member, register_law
from telecrane.export.laws._fo import model_table


def emit(ctx: LawContext) -> LawCode:
    """The PID's C code: ``csrc/tc_pid.c`` with the gain matrix Kx of the compiled controller."""
    P = ctx.params
    n_int = int(ctx.state.integral.shape[0])
    how = (
        "LQR gain of the reduced linearisation at the target (StabilisedPID.gains)"
        if ctx.scenario.controller.name == "pid-stabilised"
        else "[Kp, 0, Kd, 0, Ki] of Table 2"
    )
    tables = "\n".join(
        [
            model_table("tc_model_p", P.p, "nominal model"),
            c_array("tc_Kx", P.Kx, f"Kx (3 x {10 + n_int}): {how}"),
        ]
    )
    init = (
        "{\n"
        "    /* .p = */ tc_model_p,\n"
        f"    /* .qd = */ {c_inline(P.qd)},\n"
        "    /* .Kx = */ tc_Kx,\n"
        f"    /* .Ts = */ {c_real(P.Ts)},\n"
        f"    /* .int_lo = */ {int(P.int_lo)}, /* .n_int = */ {n_int}\n"
        "}"
    )
    return LawCode(
        sources=("tc_pid.h", "tc_pid.c"),
        include="tc_pid.h",
        tables=tables,
        params_type="tc_pid_params",
        params_init=init,
        members=(Member("integral", n_int), Member("prev", n_int)),
        step=(
            "const tc_pid_mem m = {s->integral, s->prev};\n"
            "(void)tr;\n"
            "tc_law_pid_step(P, &m, k, xr, ur, ir);\n"
            "rc = 0;"
        ),
        provenance=(f"Kx: {how}",),
    )


register_law("pid", emit)
register_law("pid-stabilised", emit)
