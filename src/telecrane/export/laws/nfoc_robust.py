"""C emitter of ``nfoc-robust``: ``csrc/tc_nfoc_robust.c`` with the run's tables."""

from __future__ import annotations

import numpy as np

from telecrane.export.ctext import c_array, c_inline
from telecrane.export.laws import LawCode, LawContext, Member, register_law
from telecrane.export.laws._fo import FO_MEM, check_size, fo_block, model_table


def emit(ctx: LawContext) -> LawCode:
    """The nfoc-robust law's C code for the scenario of ``ctx``."""
    P = ctx.params
    cfg = ctx.scenario.controller
    fo_tables, fo_init, fo_members, prov = fo_block(ctx, "tc_model_p")
    flags = [int(v) for v in P.flags]
    n_g = int(cfg.n_nodes) if cfg.use_estimator else 0
    rows = max(n_g, 1)
    tables = "\n".join(
        [
            model_table("tc_model_p", P.p, "nominal model"),
            fo_tables,
            c_array("tc_centres", P.centres[:rows], "basis centres (n_g x 2), normalised"),
            c_array("tc_inv2b2", P.inv2b2[:rows], "1/(2 b^2): 0 bias node, < 0 rate node"),
            c_array("tc_gains", P.gains[:rows], "adaptation gain of each node / the bias's"),
            c_array("tc_theta0", P.theta0[:rows], "Theta_0 (n_g x 3), the leakage target"),
        ]
    )
    init = (
        "{\n"
        f"    /* .fo = */ {fo_init},\n"
        f"    /* .ts = */ {c_inline([P.ts])[1:-1]},\n"
        f"    /* .env_c = */ {c_inline(P.env_c)}, /* .env_h = */ {c_inline(P.env_h)},\n"
        f"    /* .n_g = */ {n_g},\n"
        "    /* .centres = */ tc_centres, /* .inv2b2 = */ tc_inv2b2, /* .gains = */ tc_gains,\n"
        f"    /* .l1 = */ {c_inline(P.l1)}, /* .gamma = */ {c_inline(P.gamma)},\n"
        "    /* .theta0 = */ tc_theta0,\n"
        f"    /* .theta_max = */ {c_inline(P.theta_max)},\n"
        f"    /* .leakage = */ {c_inline([P.leakage])[1:-1]},\n"
        f"    /* .use_model = */ {flags[1]}, /* .use_estimator = */ {flags[2]}\n"
        "}"
    )
    members = (
        *fo_members,
        Member("theta", 3 * rows, init="tc_theta0" if np.any(P.theta0) else "zero"),
        Member("dqa_prev", 3),
        Member("eps", 3),
        Member("wprev", 3),
    )
    check_size("nfoc-robust", members, cfg.history)
    step = (
        f"const tc_nfoc_robust_mem m = {{{FO_MEM}, s->theta, s->dqa_prev, s->eps, s->wprev}};\n"
        "(void)tr;\n"
        "rc = tc_law_nfoc_robust_step(P, &m, k, xr, ur, ir);"
    )
    omega = np.sqrt(P.gamma)
    return LawCode(
        sources=("tc_nfoc_robust.h", "tc_nfoc_robust.c"),
        include="tc_nfoc_robust.h",
        tables=tables,
        params_type="tc_nfoc_robust_params",
        params_init=init,
        members=members,
        step=step,
        n_max=0 if flags[0] else int(P.da_p.n_max),
        provenance=(
            *prov,
            f"estimator: {n_g} nodes, observer bandwidth {omega.tolist()} rad/s, "
            f"D^alpha from {'rates' if len(flags) > 5 and flags[5] else 'positions'}",
        ),
    )


register_law("nfoc-robust", emit)
