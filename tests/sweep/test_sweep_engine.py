"""Execution engines (serial, process pool, Dask), the result table and its analysis, with the
pure stand-in runner of sweep_standin.py."""

from __future__ import annotations

import copy
import math
import os

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from telecrane.errors import ConfigError
from telecrane.sweep import analysis, build_tasks, load_table, parse_spec, run_sweep

from . import sweep_standin
from .sweep_helpers import comparable, standin_doc, standin_spec


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return run_sweep(standin_spec(20), out, executor="serial")


def test_table_is_tidy_and_matches_direct_calls(serial_run):
    df = serial_run.table
    assert len(df) == 40 and serial_run.n_total == 40 and serial_run.n_run == 40
    assert not df.duplicated(["draw", "controller"]).any()
    assert list(df["controller"][:4]) == ["a", "b", "a", "b"]
    assert serial_run.metrics == ["Mp_psi", "ts_psi", "ess_q", "Aw_q"]
    assert serial_run.inputs == ["plant.mp", "plant.bp", "wind.qw", "t_end"]
    # Cross-path: every ok row's metrics equal a direct call of the runner on its task.
    for task in build_tasks(standin_spec(20)):
        row = df[df["run_id"] == task.run_id].iloc[0]
        direct = sweep_standin.run_case(copy.deepcopy(task.config), task.seed)
        assert row["status"] == direct["status"]
        for m in serial_run.metrics:
            if direct["status"] == "ok":
                assert row[m] == direct[m], (task.run_id, m, row[m], direct[m])
            else:
                assert math.isnan(row[m])
    on_disk = load_table(serial_run.out)
    pd.testing.assert_frame_equal(on_disk, df)


def test_diverged_runs_are_kept_with_their_status(serial_run):
    df = serial_run.table
    div = df[df["status"] == "diverged"]
    assert len(div) > 0, "the stand-in spec is meant to make controller b diverge sometimes"
    assert (div["controller"] == "b").all()
    assert (div["t_fail"] == 1.0).all()
    assert div["message"].str.contains("negative damping").all()
    fr = analysis.failure_rates(df).set_index("controller")
    assert fr.loc["b", "failures"] == len(div) and fr.loc["a", "failures"] == 0
    assert fr.loc["b", "n_diverged"] == len(div)


def test_a_raising_run_is_recorded_as_error(tmp_path):
    doc = standin_doc(4)
    doc["params"]["wind.qw"] = {"dist": "choice", "values": [-1.0, 1.0]}
    res = run_sweep(parse_spec(doc), tmp_path, executor="serial", reports=False)
    err = res.table[res.table["status"] == "error"]
    assert len(res.table) == 8 and len(err) == 4
    assert (err["wind.qw"] == -1.0).all()
    assert err["message"].str.contains("RuntimeError: stand-in failure").all()


def test_process_pool_and_dask_give_identical_tables(serial_run, tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = standin_spec(20)
    pool = run_sweep(spec, tmp_path / "pool", executor="process", workers=2, reports=False)
    pd.testing.assert_frame_equal(comparable(pool.table), comparable(serial_run.table))
    # A real LocalCluster with 2 worker processes (about 2 s to start with the stand-in runner;
    # the real-simulator version in test_sweep_real.py uses threads to skip the compilation).
    with (
        # dashboard_address ":0": a free port (the scheduler's HTTP server warns, an error
        # here, when the default 8787 is taken by another cluster on the machine)
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        pids = set(client.run(os.getpid).values())
        dask = run_sweep(spec, tmp_path / "dask", scheduler=client, chunk_size=3, reports=False)
        dask_addr = run_sweep(
            spec, tmp_path / "dask_addr", scheduler=cluster.scheduler_address, reports=False
        )
    assert len(pids) == 2 and os.getpid() not in pids  # two separate worker processes
    pd.testing.assert_frame_equal(comparable(dask.table), comparable(serial_run.table))
    pd.testing.assert_frame_equal(comparable(dask_addr.table), comparable(serial_run.table))


def test_metric_selection_and_unknown_metric(tmp_path):
    res = run_sweep(
        standin_spec(3, metrics=["ess_q", "Mp_psi"]),
        tmp_path / "sel",
        executor="serial",
        reports=False,
    )
    assert res.metrics == ["ess_q", "Mp_psi"]
    assert "ts_psi" not in res.table.columns and "ess_q" in res.table.columns
    with pytest.raises(ConfigError, match=r"\['overshoot'\] are not outputs") as info:
        run_sweep(
            standin_spec(3, metrics=["overshoot"]),
            tmp_path / "bad",
            executor="serial",
            reports=False,
        )
    assert "Mp_psi" in str(info.value)


def test_sensitivity_summary_and_paired_comparison_cross_checked(serial_run):
    df, inputs, metrics = serial_run.table, serial_run.inputs, serial_run.metrics
    sens = analysis.sensitivity(df, inputs, metrics)
    assert len(sens) == 2 * len(inputs) * (1 + len(metrics))
    # The failure indicator: controller b diverges exactly when bp <= 200 (its damping
    # bp - 200 (k - 1) <= 0 with k = 2), so failures fall with bp; a never fails (NaN).
    fail = sens.query("metric == 'failed' and input == 'plant.bp'").set_index("controller")
    assert fail.loc["b", "rho"] < -0.7 and fail.loc["b", "S1"] > 0.5
    assert math.isnan(fail.loc["a", "rho"])
    others = sens.query("metric == 'failed' and controller == 'b' and input != 'plant.bp'")
    assert (others["rho"].abs() < fail.loc["b", "rho"] * -1).all()
    ok_a = df[(df["controller"] == "a") & (df["status"] == "ok")]
    direct = stats.spearmanr(ok_a["plant.bp"], ok_a["Mp_psi"]).statistic
    row = sens.query("controller == 'a' and metric == 'Mp_psi' and input == 'plant.bp'")
    assert row["rho"].item() == pytest.approx(direct, abs=1e-14)
    # In the stand-in, overshoot falls with damping bp (zeta grows with bp): a strong negative
    # rank correlation, and the wind metric Aw_q grows with qw (monotone: rho = 1 exactly).
    assert row["rho"].item() < -0.8
    aw = sens.query("controller == 'a' and metric == 'Aw_q' and input == 'wind.qw'")
    assert aw["rho"].item() == pytest.approx(1.0, abs=1e-12)
    summ = analysis.summary(df, metrics).set_index(["controller", "metric"])
    assert summ.loc[("a", "ts_psi"), "max"] == ok_a["ts_psi"].max()
    assert summ.loc[("a", "ts_psi"), "n"] == len(ok_a)
    worst = analysis.worst_cases(df, metrics, inputs, k=3)
    top = worst.query("controller == 'a' and metric == 'ts_psi'")
    assert list(top["value"]) == sorted(ok_a["ts_psi"], reverse=True)[:3]
    paired = analysis.paired_comparison(df, metrics).set_index("metric")
    # controller b has twice the gain: its wind deviation Aw_q = 0.01 qw / k is exactly half.
    assert paired.loc["Aw_q", "frac_better"] == 1.0
    n_b_fail = int((df[df["controller"] == "b"]["status"] != "ok").sum())
    assert paired.loc["Aw_q", "only_other_failed"] == n_b_fail
    assert paired.loc["Aw_q", "n_pairs"] == 20 - n_b_fail


def test_wilson_interval_known_values():
    # Reference values of the 95 % Wilson score interval (Wilson 1927; z = 1.95996).
    lo, hi = analysis.wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.27753, abs=1e-5)
    lo, hi = analysis.wilson_interval(5, 10)
    assert (lo, hi) == (pytest.approx(0.23659, abs=1e-5), pytest.approx(0.76341, abs=1e-5))
    assert all(math.isnan(v) for v in analysis.wilson_interval(0, 0))


def test_reports_are_written(serial_run):
    out = serial_run.out
    for name in ("summary.csv", "failure_rate.csv", "sensitivity.csv", "worst_cases.csv"):
        assert (out / name).stat().st_size > 0
    for fig in ("distributions", "worst_cases", "failure_rate", "sensitivity"):
        path = out / "figures" / f"sweep_{fig}.png"
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    draws = pd.read_parquet(out / "draws.parquet")
    assert list(draws["draw"]) == list(range(20))
    np.testing.assert_array_equal(draws["seed"], standin_spec(20).draw_seeds())


def test_first_order_index_against_closed_forms():
    # Ishigami function (a = 7, b = 0.1), X_i ~ U(-pi, pi): S1 = 0.3139, S2 = 0.4424, S3 = 0
    # (Saltelli et al. 2008, Global Sensitivity Analysis, sec. 4.3); linear y = x1 + 2 x2 with
    # uniform inputs: S1 = 1/5, S2 = 4/5. Tolerance 0.03 (n = 4000 draws, 63 groups).
    from scipy.stats import qmc

    u = qmc.LatinHypercube(3, rng=np.random.default_rng(3)).random(4000)
    x = -np.pi + 2 * np.pi * u
    y = np.sin(x[:, 0]) + 7 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])
    est = [analysis.first_order_index(x[:, j], y) for j in range(3)]
    ref = [0.3139, 0.4424, 0.0]
    err = np.abs(np.array(est) - ref)
    assert err.max() < 0.03, f"Ishigami S1 {est} vs {ref}: largest difference {err.max():.4f}"
    lin = u[:, 0] + 2 * u[:, 1]
    est = [analysis.first_order_index(u[:, j], lin) for j in range(3)]
    err = np.abs(np.array(est) - [0.2, 0.8, 0.0])
    assert err.max() < 0.03, f"linear S1 {est}: largest difference {err.max():.4f}"
    # Spearman misses the non-monotone x2 effect of Ishigami (sin^2 is even); S1 does not.
    assert abs(stats.spearmanr(x[:, 1], y).statistic) < 0.05


def test_draws_hold_the_drawn_numbers_and_results_the_scaled_values(serial_run):
    # docs/sweeps.md: same column names, different meaning (relative draw vs absolute value).
    draws = pd.read_parquet(serial_run.out / "draws.parquet").set_index("draw")
    df = serial_run.table
    nominal = sweep_standin.BASE["plant"]["mp"]  # plant.mp: scale = "relative"
    expect = nominal * (1.0 + draws.loc[df["draw"], "plant.mp"].to_numpy())
    diff = np.abs(df["plant.mp"].to_numpy() - expect)
    assert diff.max() <= 1e-12 * nominal, f"largest difference {diff.max():.3e}"
    assert draws["plant.mp"].between(-0.5, 1.0).all()  # the relative change itself
    # plant.bp is absolute: both tables hold the same number
    np.testing.assert_array_equal(
        df["plant.bp"].to_numpy(), draws.loc[df["draw"], "plant.bp"].to_numpy()
    )


def test_executor_options_that_would_be_ignored_are_errors(tmp_path):
    with pytest.raises(ConfigError, match="workers=2 with executor='serial'"):
        run_sweep(standin_spec(2), tmp_path / "s", executor="serial", workers=2)
    with pytest.raises(ConfigError, match="executor='dask'"):
        run_sweep(standin_spec(2), tmp_path / "d", scheduler="tcp://127.0.0.1:1", workers=2)
    with pytest.raises(ConfigError, match="executor='serial'"):
        run_sweep(standin_spec(2), tmp_path / "x", executor="serial", scheduler="tcp://x:1")
    assert not any(tmp_path.iterdir()), "nothing may be written before the options are checked"


def _figure_table() -> pd.DataFrame:
    # controller "b" has 0 ok runs; "a" has three
    rows = [
        {"controller": c, "draw": d, "status": "ok" if c == "a" else "diverged"}
        | {"ess_psi": (0.1 * (d + 1) if c == "a" else math.nan), "ts_q": 2.0 + d, "foo_q": 1.0}
        for d in range(3)
        for c in ("a", "b")
    ]
    return pd.DataFrame(rows)


def test_figures_label_metric_axes_with_units_and_mark_empty_groups(monkeypatch, tmp_path):
    figs = []
    monkeypatch.setattr(analysis, "_save", lambda fig, path: figs.append(fig) or path)
    df = _figure_table()
    metrics = ["ess_psi", "ts_q", "foo_q"]
    analysis.plot_distributions(df, metrics, tmp_path / "d.png")
    analysis.plot_worst_cases(df, metrics, tmp_path / "w.png")
    dist, worst = figs
    want = ["ess_psi [deg]", "ts_q [s]", "foo_q"]  # foo_q: not a telecrane metric, no unit
    try:
        assert [ax.get_ylabel() for ax in dist.axes[:3]] == want
        assert [ax.get_xlabel() for ax in worst.axes[:3]] == [f"v: {w}" for w in want]
        for fig in (dist, worst):
            for ax in fig.axes[:3]:
                texts = [t.get_text() for t in ax.texts]
                assert any("0 ok runs" in t for t in texts), (fig, ax.get_title(), texts)
        legend = [t.get_text() for t in worst.axes[0].get_legend().get_texts()]
        assert legend == ["a", "b: 0 ok runs"]
    finally:
        import matplotlib.pyplot as plt

        for fig in figs:
            plt.close(fig)


def test_metric_units_follow_telecrane_metrics():
    from telecrane.metrics import _unit

    assert analysis.metric_unit("ess_psi") == "deg" == _unit("psi", "ess")
    assert analysis.metric_unit("Mp_theta") == "deg" and analysis.metric_unit("Mp_q") == "%"
    assert analysis.metric_unit("IAE_s") == "m s" and analysis.metric_unit("ts_theta") == "s"
    assert analysis.metric_unit("iae_s") is None  # the lower-case alias is gone (metrics.py)
    assert analysis.metric_unit("peak_Mh") == "N m"
    assert analysis.metric_unit("chattering_Fl") == "N/s"
    assert analysis.metric_unit("Aw_q") == "m" and analysis.metric_unit("Af_psi") == "deg"
    assert analysis.metric_unit("foo_q") is None and analysis.metric_label("x") == "x"
