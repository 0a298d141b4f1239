"""Run size: the decimated store (store_every), the memory/time estimate and its refusal, bounds.

The decimated run is checked against the full run of the same scenario, sample for sample and
bit for bit, on both engines and the continuous mode, for a run that ends and one that diverges.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from telecrane import budget
from telecrane.budget import RunTooLargeError, check_run, estimate_run, parse_size
from telecrane.errors import ConfigError
from telecrane.scenario import DivergenceBounds, Scenario, SensorNoise, paper_scenario
from telecrane.simulation import simulate

FIELDS = ("t", "x", "u", "e", "Lhat")


def _assert_every_nth(full, dec, n):
    for name in FIELDS:
        a, b = getattr(full, name)[::n], getattr(dec, name)
        assert a.shape == b.shape, (name, a.shape, b.shape)
        assert np.array_equal(a, b, equal_nan=True), (name, np.nanmax(np.abs(a - b)))
    assert dec.status == full.status
    assert dec.t_fail == full.t_fail or (math.isnan(dec.t_fail) and math.isnan(full.t_fail))


@pytest.mark.parametrize("n", [1, 7, 100])
def test_compiled_decimated_run_is_every_nth_sample_of_the_full_run(n):
    # sensor noise on: the noise row index is the sample's, not the stored row's
    noise = SensorNoise(std_psi=1e-4, std_q=1e-4)
    scn = paper_scenario(
        "nfoc", alpha=0.9, disturbance="wind+faults", t_end=1.0, sensor_noise=noise, seed=3
    )
    full = simulate(scn)
    dec = simulate(dataclasses.replace(scn, store_every=n))
    assert full.ok and dec.n == -(-full.n // n)
    _assert_every_nth(full, dec, n)
    assert dec.scenario["store_every"] == n


@pytest.mark.parametrize(
    ("controller", "mode", "engine"),
    [("smc", "sampled", "numpy"), ("smc", "continuous", "numpy"), ("smc", "sampled", "compiled")],
)
def test_decimated_diverged_run_keeps_the_samples_before_the_failure(controller, mode, engine):
    # the luff passes 0.53 rad on its way from 30 to 60 deg: a divergence at t = 0.46 s
    bounds = DivergenceBounds(psi_max=0.53)
    scn = paper_scenario(controller, t_end=1.0, mode=mode, bounds=bounds, Ts=5e-3)
    full = simulate(scn, engine=engine)
    assert full.status == "diverged" and 0 < full.t_fail < 1.0, full.message
    for n in (3, 50):
        dec = simulate(dataclasses.replace(scn, store_every=n), engine=engine)
        _assert_every_nth(full, dec, n)
        assert dec.message == full.message


def test_store_every_is_validated_and_round_trips():
    scn = paper_scenario("smc", t_end=1.0, store_every=10)
    back = Scenario.from_dict(scn.to_dict())
    assert back == scn and back.store_every == 10
    for bad in (0, -1, 1.5, True, "2", 1001):
        with pytest.raises(ConfigError, match="store_every"):
            dataclasses.replace(scn, store_every=bad)


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [
        ("Ts", 1e-9, "1e-06 s <= Ts <= 1 s"),
        ("Ts", 5.0, "1e-06 s <= Ts <= 1 s"),
        ("substeps", 10**9, "at most 10000"),
    ],
)
def test_absurd_periods_and_substeps_are_refused_at_load(field, value, needle):
    d = paper_scenario("smc").to_dict()
    d[field] = value
    if field == "Ts":
        d["t_end"] = 10.0
    with pytest.raises(ConfigError, match=needle):
        Scenario.from_dict(d)


def test_estimate_counts_samples_channels_and_bytes():
    scn = paper_scenario("smc", t_end=10.0)  # 10001 samples, integer order, no noise
    est = estimate_run(scn)
    assert est.n_samples == 10001 and est.n_stored == 10001
    assert est.stored_bytes == 10001 * 23 * 8 * (1 + budget.SAVE_COPIES)
    assert est.fixed_bytes == 0
    dec = estimate_run(dataclasses.replace(scn, store_every=10))
    assert dec.n_stored == 1001 and dec.stored_bytes * 10 < est.stored_bytes * 1.01
    frac = estimate_run(paper_scenario("nfoc", alpha=0.9, t_end=10.0, history="exact"))
    assert frac.fixed_bytes == 10001 * (budget.FRACTIONAL_WEIGHTS + budget.EXACT_HISTORY) * 8
    noisy = estimate_run(dataclasses.replace(scn, sensor_noise=SensorNoise(std_psi=1e-3)))
    assert noisy.fixed_bytes == 10001 * 10 * 8
    assert estimate_run(scn, "numpy").seconds > 10 * est.seconds > 0


def test_a_huge_run_is_refused_before_allocating_with_the_fixes(monkeypatch):
    monkeypatch.delenv(budget.ENV_MAX_MEMORY, raising=False)
    scn = paper_scenario("smc", t_end=1e9)
    with pytest.raises(RunTooLargeError) as info:
        simulate(scn)  # 1e12 samples: would be terabytes
    msg = str(info.value)
    assert "\n" not in msg
    assert "TiB of memory" in msg and "--store-every N" in msg
    assert "shorten the horizon" in msg and "TELECRANE_MAX_MEMORY" in msg and "2 GiB" in msg
    # the suggested N does fit under the limit
    every = int(msg.split("(N >= ")[1].split(" fits")[0])
    assert check_run(dataclasses.replace(scn, store_every=every)).total_bytes <= 2 * 1024**3
    with pytest.raises(RunTooLargeError):
        check_run(dataclasses.replace(scn, store_every=every - 1 if every > 2 else 1))


def test_the_limit_can_be_raised_or_lowered(monkeypatch):
    scn = paper_scenario("smc", t_end=1.0)
    need = estimate_run(scn).total_bytes
    assert check_run(scn).total_bytes == need
    with pytest.raises(RunTooLargeError, match="now 1 KiB"):
        check_run(scn, max_memory="1KiB")
    monkeypatch.setenv(budget.ENV_MAX_MEMORY, str(need - 1))
    with pytest.raises(RunTooLargeError):
        simulate(scn)
    assert check_run(scn, max_memory=need).total_bytes == need  # the argument wins
    monkeypatch.setenv(budget.ENV_MAX_MEMORY, "lots")
    with pytest.raises(ConfigError, match="TELECRANE_MAX_MEMORY: expected a size"):
        check_run(scn)


@pytest.mark.parametrize(
    ("text", "value"),
    [("2GiB", 2 * 1024**3), ("500MB", 500_000_000), ("1.5k", 1500), ("2e9", 2_000_000_000),
     (4096, 4096), ("8 gib", 8 * 1024**3)],
)  # fmt: skip
def test_parse_size(text, value):
    assert parse_size(text) == value


@pytest.mark.parametrize("bad", ["", "-1GB", "0", "1XB", "nan", True, float("inf")])
def test_parse_size_refuses(bad):
    with pytest.raises(ConfigError, match="max_memory"):
        parse_size(bad)


# ----------------------------------------------------------------------------- command line
def test_cli_refuses_a_huge_run_in_one_line_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    from telecrane.cli import main

    monkeypatch.delenv(budget.ENV_MAX_MEMORY, raising=False)
    out = tmp_path / "x"
    assert main(["simulate", "--controller", "smc", "--t-end", "1e9", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "run too large" in err and "--store-every N" in err, err
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    assert not out.exists()
    argv = ["simulate", "--controller", "smc", "--t-end", "0.1", "--max-memory", "1KiB"]
    assert main([*argv, "--out", str(out)]) == 2
    assert "now 1 KiB" in capsys.readouterr().err
    assert not out.exists()


def test_cli_store_every_and_csv(tmp_path):
    from telecrane.cli import main
    from telecrane.results import SimulationResult

    base = ["simulate", "--controller", "smc", "--t-end", "0.5", "--engine", "numpy"]
    assert main([*base, "--out", str(tmp_path / "full")]) == 0
    assert main([*base, "--store-every", "10", "--csv", "--out", str(tmp_path / "dec")]) == 0
    full = SimulationResult.load(tmp_path / "full")
    dec = SimulationResult.load(tmp_path / "dec")
    assert (tmp_path / "dec" / "timeseries.csv").is_file()
    assert not (tmp_path / "full" / "timeseries.csv").exists()
    assert dec.n == 51 and dec.scenario["store_every"] == 10
    _assert_every_nth(full, dec, 10)
