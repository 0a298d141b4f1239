"""Scenario files shipped with telecrane (TOML), loaded with :func:`telecrane.config.load_scenario`.

``paper.toml``
    The Section 4.1 scenario of the paper: NFOC at alpha = 0.9 with wind and faults.
``paper_smc.toml``, ``paper_pid.toml``
    The same scenario under the extended SMC (60) and the stabilised PID (ours).
``paper_sensitivity.toml``
    Section 4.3, case 1 (mp +100 %, bp -20 %, bl +10 %, be -10 %) at alpha = 0.95.
``paper_literal.toml``
    The paper's literal readings where they can all be combined (printed b2, phi_d = 2a/Rh,
    literal fault Delta), NFOC at alpha = 1.
"""
