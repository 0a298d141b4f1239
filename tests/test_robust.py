"""The lumped mismatch H (telecrane.mismatch) and the bounds and switching gains built on it
(telecrane.robust), each against an independent path."""

from __future__ import annotations

import tomllib
from importlib import resources

import numpy as np
import pytest

from telecrane.crane import CraneModel
from telecrane.errors import ConfigError
from telecrane.mismatch import lumped_mismatch, mismatch_along
from telecrane.robust import mismatch_bound, ranges_from_sweep, switching_gains
from telecrane.scenario import paper_scenario
from telecrane.simulation import simulate

ISSUE_RANGES = {
    **{k: (-0.1, 0.1) for k in ("kp", "kl", "ke")},
    "mp": (-0.5, 1.0),
    **{k: (-0.3, 0.3) for k in ("bp", "bl", "be")},
}


@pytest.fixture(scope="module")
def short_runs():
    """Two 6 s runs of nfoc-robust: nominal plant without disturbance, and case 1 of 4.3."""
    nominal = simulate(paper_scenario("nfoc-robust", alpha=1.0, t_end=6.0))
    case1 = simulate(
        paper_scenario(
            "nfoc-robust", alpha=1.0, t_end=6.0,
            uncertainty={"mp": 1.0, "bp": -0.2, "bl": 0.1, "be": -0.1},
        )
    )  # fmt: skip
    return nominal, case1


def test_mismatch_vanishes_for_the_nominal_plant(short_runs):
    nominal, _ = short_runs
    H = lumped_mismatch(nominal)
    u_scale = np.abs(nominal.u).max(axis=0)
    assert np.abs(H).max(axis=0).max() <= 1e-9 * u_scale.max()


def test_parameter_mismatch_is_L_true_minus_L_nom(short_runs):
    """Without wind, faults or inertia change, (*) reduces to L_true - L_nom (spec 1.3)."""
    from telecrane.scenario import Scenario

    _, r = short_runs
    H = lumped_mismatch(r)
    scn = Scenario.from_dict(r.scenario)
    true, nom = CraneModel(params=scn.plant), CraneModel(params=scn.nominal)
    for k in range(0, r.n, 397):
        q, dq = r.x[k, :5], r.x[k, 5:]
        expect = np.asarray(true.reduced(q, dq).L_nom) - np.asarray(nom.reduced(q, dq).L_nom)
        assert np.allclose(H[k], expect, rtol=1e-9, atol=1e-6 * np.abs(expect).max())


def test_mismatch_equals_the_foc_oracles_exact_term():
    """The FOC oracle reports, in its Lhat slots, the exact -(Weq + f_fault) it cancels; on the
    nominal plant that is H (an independent computation inside the oracle)."""
    r = simulate(paper_scenario("foc", alpha=1.0, disturbance="wind+faults", t_end=34.0))
    H = lumped_mismatch(r)
    active = np.abs(H).max(axis=1) > 0
    assert active.sum() > 1000  # wind and faults act in this window
    err = np.abs(r.Lhat - H).max(axis=0)
    assert np.all(err <= 1e-8 * np.abs(H).max(axis=0) + 1e-9), err


def test_mismatch_along_checks_shapes():
    scn = paper_scenario("nfoc")
    with pytest.raises(ValueError, match=r"x \(n, 10\)"):
        mismatch_along(scn, np.zeros(3), np.zeros((3, 9)), np.zeros((3, 3)))


@pytest.fixture(scope="module")
def bound():
    scn = paper_scenario("nfoc-robust", alpha=1.0, disturbance="wind+faults")
    return mismatch_bound(
        scn, {**ISSUE_RANGES, "qw_max": 1000.0, "fault_factor_max": 10.0}, n_states=48
    )


def test_bound_covers_the_mismatch_seen_in_a_run(short_runs, bound):
    """|Meq^-1 H| along case 1 of 4.3 (inside the ranges) stays below the bound."""
    _, r = short_runs
    H = lumped_mismatch(r)
    model = CraneModel()
    d = np.array(
        [np.linalg.solve(np.asarray(model.reduced(x[:5], x[5:]).Meq), h) for x, h in zip(r.x, H)]
    )
    assert np.all(np.abs(d).max(axis=0) <= bound.d_max), (np.abs(d).max(axis=0), bound.d_max)


def test_bound_grows_with_the_ranges(bound):
    scn = paper_scenario("nfoc-robust", alpha=1.0)
    narrow = mismatch_bound(scn, {"kl": (-0.01, 0.01), "mp": (-0.1, 0.1)}, n_states=48)
    assert np.all(narrow.d_max <= bound.d_max) and np.all(narrow.d_max > 0)
    none = mismatch_bound(scn, {}, n_states=16)
    assert np.all(none.d_max <= 1e-9 * bound.d_max)
    assert narrow.n_corners == 4 and bound.n_corners == 2**7


def test_switching_gains_with_and_without_the_estimator(bound):
    g = switching_gains(bound, margin=1.5, boundary=(0.01,) * 3)
    assert np.allclose(g.eta_without, 1.5 * bound.d_max)
    assert np.allclose(g.residual_max, 2 * bound.d_rate_max / np.array([60.0, 60.0, 150.0]))
    # the estimator lowers the switching gain the sliding condition needs by more than 10x
    assert np.all(g.eta_without >= 10 * g.eta_with), g.eta_without / g.eta_with
    assert np.allclose(g.ess_bound, 0.01 / np.array([0.9, 0.35, 0.6]))
    with pytest.raises(ConfigError, match="margin"):
        switching_gains(bound, margin=0.5)
    with pytest.raises(ConfigError, match="observer_bandwidth"):
        switching_gains(bound, observer_bandwidth=(1.0, 0.0, 1.0))


def test_ranges_from_a_shipped_sweep():
    text = resources.files("telecrane.scenarios").joinpath("sweeps/paper_robustness.toml")
    spec = tomllib.loads(text.read_text(encoding="utf-8"))
    r = ranges_from_sweep(spec["params"])
    assert r["mp"] == (-0.5, 1.0) and r["bl"] == (-0.2, 0.1)
    assert r["qw_max"] == 1000.0 and r["fault_factor_max"] == 10.0
    assert "t_on" not in r and not any(k.startswith("sensor") for k in r)


def test_results_record_the_mismatch_and_plot_it(short_runs, tmp_path):
    """simulate() fills result.H (what Lhat estimates); it survives save/load and plots."""
    from telecrane import plotting
    from telecrane.results import SimulationResult

    _, r = short_runs
    assert r.H.shape == r.Lhat.shape and np.all(np.isfinite(r.H))
    assert np.array_equal(r.H, lumped_mismatch(r))
    back = SimulationResult.load(r.save(tmp_path / "run"))
    assert np.array_equal(back.H, r.H)
    assert back.units["H_q"] == "N" and back.units["H_psi"] == "N m"
    fig = plotting.figure_lhat({"case 1": r}, show_mismatch=True)
    assert all(len(ax.lines) == 2 for ax in fig.axes)
    assert all(len(ax.lines) == 1 for ax in plotting.figure_lhat({"case 1": r}).axes)


def test_mismatch_can_be_skipped_without_changing_the_run():
    """simulate(mismatch=False) (what run_case uses) leaves H NaN and everything else equal."""
    scn = paper_scenario("nfoc-robust", alpha=1.0, t_end=1.0)
    full, bare = simulate(scn), simulate(scn, mismatch=False)
    assert np.all(np.isnan(bare.H)) and np.all(np.isfinite(full.H))
    assert np.array_equal(full.x, bare.x) and np.array_equal(full.Lhat, bare.Lhat)
