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

from importlib import resources as _resources


def shipped(kind: str = "") -> list[str]:
    """Names (file stems) of the shipped TOML files of one kind, sorted.

    ``kind`` is ``""`` for scenarios (this folder), or a subfolder: ``"sweeps"``, ``"tuning"``,
    ``"compare"``, ``"tuned"``. Light (no numerical imports), for ``--help`` texts and shell
    completion; a missing subfolder gives ``[]``.
    """
    root = _resources.files(__name__)
    if kind:
        root = root.joinpath(kind)
    try:
        return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))
    except (FileNotFoundError, NotADirectoryError):
        return []
