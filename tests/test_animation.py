"""`telecrane animate`: geometry to scale, frames drawn where the kinematics say, files, errors.

The runs are synthetic (smooth trajectories saved with ``SimulationResult.save``), so the tests
need no simulation; the kinematics oracle is written out here from the spec (1.2), not taken
from the package.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from telecrane.animation import (
    AnimationOptions,
    animate,
    frame_times,
    load_run,
    report_animation,
    sample_run,
)
from telecrane.animation.scene import ARROW_LENGTH, Scene, force_scale
from telecrane.animation.writers import gif_delays_ms, mp4_available
from telecrane.cli import main
from telecrane.crane import CraneModel, CraneParams
from telecrane.crane.geometry import BASE_HALF_WIDTH, TOP_HALF_WIDTH, crane_geometry
from telecrane.crane.kinematics import points
from telecrane.errors import ConfigError
from telecrane.results import SimulationResult

PARAMS = CraneParams()
REF = np.array([18.26, math.radians(60.0), 1.5, 3.0, 0.0])


def _states(n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.array([-5.0, 0.1, 0.1, 0.5, -0.6])
    hi = np.array([25.0, 1.35, 2.5, 8.0, 0.6])
    return lo + (hi - lo) * rng.random((n, 5))


def _payload_oracle(p: CraneParams, q: np.ndarray) -> np.ndarray:
    """Spec 1.2 by hand: L = (lt + lb)/2 + q, M = L e_r - k e_t, payload = M + s (sin, -cos)."""
    _, psi, qq, s, th = q
    L = 0.5 * (p.lt + p.lb) + qq
    mx = L * math.cos(psi) + p.k * math.sin(psi)
    my = L * math.sin(psi) - p.k * math.cos(psi)
    return np.array([mx + s * math.sin(th), my - s * math.cos(th)])


def _run(t_end: float = 2.0, dt: float = 0.01, *, luff: float = 1.0, limits=None):
    """A smooth synthetic run (luff 30 -> 30 + 30 luff deg, a swing, changing forces)."""
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    w = np.clip(t / t_end, 0.0, 1.0)
    x = np.zeros((t.size, 10))
    x[:, 0] = 18.0 * w
    x[:, 1] = np.radians(30.0 + 30.0 * luff * w)
    x[:, 2] = 0.7 + 0.8 * w
    x[:, 3] = 5.0 - 2.0 * w
    x[:, 4] = 0.2 * np.sin(2.0 * math.pi * t / t_end)
    u = np.column_stack([2e4 * np.cos(t), 4e6 + 1e6 * w, 3e4 * np.sin(t)])
    scenario = {"name": "synthetic", "controller": {"name": "nfoc", "alpha": 0.9}}
    if limits is not None:
        scenario["limits"] = {"u_max": list(limits)}
    nan3 = np.full((t.size, 3), np.nan)
    return SimulationResult(t=t, x=x, u=u, ref=REF, e=nan3, Lhat=np.zeros((t.size, 3)),
                            scenario=scenario)  # fmt: skip


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return _run().save(tmp_path_factory.mktemp("runs") / "a")


@pytest.fixture(scope="module")
def run_dir2(tmp_path_factory):
    return _run(luff=0.5).save(tmp_path_factory.mktemp("runs") / "b")


# ----------------------------------------------------------------------------- geometry
def test_geometry_is_to_scale_and_follows_the_kinematics():
    model = CraneModel()
    for q in _states(40):
        g = crane_geometry(PARAMS, q)
        np.testing.assert_allclose(g.payload, _payload_oracle(PARAMS, q), atol=1e-12)
        np.testing.assert_array_equal(g.payload, points(PARAMS, q)["payload"])
        # boom sections of lengths lb and lt, depths 2 x half width, along the boom angle
        for poly, length, half in ((g.base, PARAMS.lb, BASE_HALF_WIDTH),
                                   (g.top, PARAMS.lt, TOP_HALF_WIDTH)):  # fmt: skip
            assert np.linalg.norm(poly[1] - poly[0]) == pytest.approx(length, rel=1e-12)
            assert np.linalg.norm(poly[3] - poly[0]) == pytest.approx(2 * half, rel=1e-12)
            d = poly[1] - poly[0]
            assert math.atan2(d[1], d[0]) == pytest.approx(q[1], abs=1e-12)
        # the cylinder has the model's length ll(psi); the rope ends are k and s long
        assert np.linalg.norm(g.cylinder[1] - g.cylinder[0]) == pytest.approx(
            model.cylinder_length(q[1]), rel=1e-12
        )
        assert np.linalg.norm(g.rope[1] - g.rope[0]) == pytest.approx(PARAMS.k, rel=1e-12)
        assert np.linalg.norm(g.rope[2] - g.rope[1]) == pytest.approx(q[3], rel=1e-12)
        # the drum spoke has length Rh and turns by -phi
        spoke = g.drum_spoke[1] - g.drum_spoke[0]
        assert np.linalg.norm(spoke) == pytest.approx(PARAMS.Rh, rel=1e-12)
        assert math.atan2(spoke[1], spoke[0]) == pytest.approx(
            math.remainder(0.5 * math.pi - q[0], 2 * math.pi), abs=1e-9
        )


def test_geometry_to_dict_is_plain_and_rejects_bad_poses():
    import json

    d = crane_geometry(PARAMS, _states(1)[0]).to_dict()
    assert set(d) >= {"base", "top", "cylinder", "rope", "payload", "points", "drum"}
    json.dumps(d)
    with pytest.raises(ValueError, match="5 finite coordinates"):
        crane_geometry(PARAMS, [0.0, 0.5, 1.0])
    with pytest.raises(ValueError, match="5 finite coordinates"):
        crane_geometry(PARAMS, [0.0, math.nan, 1.0, 2.0, 0.0])


def _centroid(img: np.ndarray, rgb: tuple[int, int, int], box) -> np.ndarray:
    x0, y0, x1, y1 = box
    sub = img[y0:y1, x0:x1].astype(int)
    mask = np.all(np.abs(sub - np.array(rgb)) <= 6, axis=2)
    ys, xs = np.nonzero(mask)
    assert xs.size > 10, "payload marker not found in the frame"
    return np.array([xs.mean() + x0, ys.mean() + y0])


def test_the_payload_is_drawn_where_the_kinematics_put_it():
    res = _run()
    times = frame_times(0.0, 2.0, 5.0, 1.0)
    xs, us = sample_run(res, times)
    scene = Scene([res], ["synthetic"], times, [xs], [us])
    ax = scene.panels[0].ax
    h = scene.size[1]
    for i in (0, 5, 10):
        img = scene.render_array(i)
        assert img.shape == (h, scene.size[0], 3)
        want = ax.transData.transform(_payload_oracle(PARAMS, xs[i, :5]))
        want[1] = h - want[1]
        box = (int(want[0]) - 20, int(want[1]) - 20, int(want[0]) + 20, int(want[1]) + 20)
        got = _centroid(img, (0x5B, 0x8C, 0x3A), box)  # the payload's green
        assert np.linalg.norm(got - want) < 1.5, (i, got, want)
    scene.close()


def test_sampling_and_frame_times():
    assert len(frame_times(0.0, 45.0, 25.0, 1.0)) == 1126  # 0, 0.04, ..., 45 s
    tt = frame_times(0.0, 45.0, 25.0, 2.0)  # 0, 0.08, ..., 44.96, then the end, 45 s
    assert len(tt) == 564 and tt[-1] == 45.0 and tt[-2] == pytest.approx(44.96)
    tt = frame_times(3.0, 4.0, 10.0, 1.0)
    np.testing.assert_allclose(tt, 3.0 + 0.1 * np.arange(11))
    res = _run()
    xs, us = sample_run(res, np.array([0.005, 1.0, 99.0]))
    np.testing.assert_allclose(xs[0], 0.5 * (res.x[0] + res.x[1]), rtol=1e-12)
    np.testing.assert_allclose(xs[2], res.x[-1])  # held after the end
    np.testing.assert_allclose(us[1], res.u[100], rtol=1e-12)


def test_force_arrows_scale_to_the_limits_or_to_the_largest_force():
    lim = (5e4, 8e6, 6e4)
    s = force_scale([_run(limits=lim)])
    assert s.source == "limits"
    np.testing.assert_allclose(s.lengths(lim), ARROW_LENGTH)
    np.testing.assert_allclose(s.lengths(np.array(lim) / 2), ARROW_LENGTH / 2)
    a, b = _run(), _run(luff=0.5)
    b.u[:, 1] *= 2.0
    s = force_scale([a, b])  # one scale for compared runs: the larger peak
    assert s.source == "run"
    np.testing.assert_allclose(s.full, np.abs(np.vstack([a.u, b.u])).max(axis=0))


# ----------------------------------------------------------------------------- files
def test_gif_has_the_expected_frames_size_and_timing(run_dir, tmp_path):
    from PIL import Image

    out = tmp_path / "a.gif"
    opts = AnimationOptions(fps=10.0, speed=1.0, end=1.5, scale=0.5)
    summary = animate(run_dir, out, opts)
    n = len(frame_times(0.0, 1.5, 10.0, 1.0))
    assert summary.n_frames == n == 16
    with Image.open(out) as im:
        assert im.size == summary.size == (480, 272)
        assert im.n_frames == n  # every frame differs (the clock moves)
        total = 0
        for k in range(im.n_frames):
            im.seek(k)
            total += im.info["duration"]
        assert total == pytest.approx(1000 * n / 10.0, abs=10)
    assert [p.name for p in tmp_path.iterdir()] == ["a.gif"]  # no partial file left behind


def test_gif_delays_follow_the_frame_rate():
    d = gif_delays_ms(90, 30.0)
    assert set(d) <= {30, 40} and sum(d) == 3000
    assert gif_delays_ms(4, 25.0) == [40, 40, 40, 40]


def test_compare_draws_two_runs_side_by_side(run_dir, run_dir2, tmp_path):
    from PIL import Image

    out = tmp_path / "c.gif"
    summary = animate([run_dir, run_dir2], out, AnimationOptions(fps=4.0, scale=0.5))
    assert summary.size == (640, 272) and summary.n_frames == 9
    with Image.open(out) as im:
        assert im.size == (640, 272) and im.n_frames == 9
    # each panel draws its own run's payload where that run's kinematics put it
    runs = [load_run(run_dir), load_run(run_dir2)]
    times = frame_times(0.0, 2.0, 4.0, 1.0)
    sampled = [sample_run(r, times) for r in runs]
    scene = Scene(runs, ["a", "b"], times, [s[0] for s in sampled], [s[1] for s in sampled])
    img, h = scene.render_array(8), scene.size[1]
    drawn = []
    for panel, (xs, _) in zip(scene.panels, sampled, strict=True):
        want = panel.ax.transData.transform(_payload_oracle(PARAMS, xs[8, :5]))
        want[1] = h - want[1]
        box = (int(want[0]) - 20, int(want[1]) - 20, int(want[0]) + 20, int(want[1]) + 20)
        got = _centroid(img, (0x5B, 0x8C, 0x3A), box)
        assert np.linalg.norm(got - want) < 1.5
        drawn.append(got - panel.ax.transAxes.transform((0.0, 1.0)) * [1, -1] - [0, h])
    assert np.linalg.norm(drawn[0] - drawn[1]) > 20  # the second run luffs half as far
    scene.close()


@pytest.mark.skipif(not mp4_available(), reason="imageio-ffmpeg (extra 'anim') not installed")
# imageio-ffmpeg (0.8.2) read_frames closes ffmpeg's stdin/stdout pipes only when ffmpeg is
# still running at the end; read to the end, ffmpeg has exited and the two pipes are left to
# the garbage collector (a ResourceWarning each, third-party, not telecrane's)
@pytest.mark.filterwarnings("ignore:unclosed file <_io.Buffered:ResourceWarning")
def test_mp4_is_written_and_reads_back(run_dir, tmp_path):
    import imageio_ffmpeg

    out = tmp_path / "a.mp4"
    summary = animate(run_dir, out, AnimationOptions(fps=10.0, end=1.0, scale=0.5))
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    assert tuple(meta["size"]) == (480, 272) and meta["fps"] == 10.0
    assert sum(1 for _ in reader) == summary.n_frames == 11


def test_mp4_without_imageio_ffmpeg_says_how_to_install(run_dir, tmp_path, monkeypatch, capsys):
    import telecrane.animation.writers as W

    monkeypatch.setattr(W, "mp4_available", lambda: False)
    rc = main(["animate", str(run_dir), "--out", str(tmp_path / "a.mp4")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1
    assert "imageio-ffmpeg" in err and "telecrane[anim]" in err
    assert not (tmp_path / "a.mp4").exists()


def test_cli_writes_a_gif_and_refuses_to_overwrite(run_dir, tmp_path, capsys):
    out = tmp_path / "x.gif"
    args = ["animate", str(run_dir), "--out", str(out), "--fps", "5", "--scale", "0.4"]
    assert main(args) == 0
    assert "wrote" in capsys.readouterr().out and out.stat().st_size > 1000
    assert main(args) == 2
    assert "--force" in capsys.readouterr().err
    assert main([*args, "--force", "--quiet"]) == 0
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize(
    ("case", "needle"),
    [
        ("missing", "no such folder"),
        ("empty", "not a run folder"),
        ("sweep", "sweep folder"),
        ("reproduce", "reproduce folder"),
        ("suffix", "unknown suffix"),
        ("fps", "--fps: expected frames per second > 0"),
        ("speed", "--speed"),
        ("window", "--start/--end"),
        ("frames", "would be 200000 frames"),
    ],
)
def test_bad_inputs_give_one_clear_line(case, needle, run_dir, tmp_path, capsys):
    src, out, extra = str(run_dir), str(tmp_path / "o.gif"), []
    if case == "missing":
        src = str(tmp_path / "nowhere")
    elif case == "empty":
        (tmp_path / "e").mkdir()
        src = str(tmp_path / "e")
    elif case == "sweep":
        (tmp_path / "sw").mkdir()
        (tmp_path / "sw" / "sweep.json").write_text("{}")
        src = str(tmp_path / "sw")
    elif case == "reproduce":
        (tmp_path / "rp" / "runs" / "nfoc-a0.9-wf").mkdir(parents=True)
        src = str(tmp_path / "rp")
    elif case == "suffix":
        out = str(tmp_path / "o.avi")
    elif case == "fps":
        extra = ["--fps", "0"]
    elif case == "speed":
        extra = ["--speed", "-1"]
    elif case == "window":
        extra = ["--start", "5", "--end", "9"]
    elif case == "frames":
        extra = ["--fps", "1000", "--speed", "0.01"]
    rc = main(["animate", src, "--out", out, *extra])
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert needle in err, err


def test_options_are_validated():
    with pytest.raises(ConfigError, match="end > start"):
        AnimationOptions(start=3.0, end=2.0)
    with pytest.raises(ConfigError, match="scale"):
        AnimationOptions(scale=10.0)
    with pytest.raises(ConfigError, match="finite"):
        AnimationOptions(fps=math.inf)


def test_load_run_reads_a_saved_run(run_dir):
    res = load_run(run_dir)
    np.testing.assert_array_equal(res.x, _run().x)


def test_report_animation_adds_a_figure(tmp_path):
    from types import SimpleNamespace

    an = SimpleNamespace(results={"nfoc-a0.9-wf": _run(t_end=3.0)}, figures=[], missing_figures=[])
    path = report_animation(an, tmp_path)
    assert path is not None and path.suffix == ".gif" and path.is_file()
    _, caption, png, svg = an.figures[-1]
    assert png == path and svg is None and "nfoc-a0.9-wf" in caption
    an.results = {}
    assert report_animation(an, tmp_path) is None and "missing" in an.missing_figures[-1]


def test_the_runs_own_plant_is_drawn_and_a_bad_one_is_refused(tmp_path):
    res = _run()
    res.scenario["plant"] = {"lb": 13.0}  # a longer base section than Table 1's 11 m
    times = frame_times(0.0, 2.0, 1.0, 1.0)
    xs, us = sample_run(res, times)
    scene = Scene([res], ["long"], times, [xs], [us])
    base = scene.geos[0][0].base
    assert np.linalg.norm(base[1] - base[0]) == pytest.approx(13.0)
    scene.close()
    res.scenario["plant"] = {"bogus": 1.0}
    with pytest.raises(ConfigError, match="does not describe a crane"):
        animate(res, tmp_path / "a.gif", AnimationOptions(fps=1.0))


def test_status_names_wind_faults_and_divergence():
    res = _run()
    res.scenario["wind"] = {"t_on": 0.5, "t_off": 1.0, "scale": 1.0}
    res.scenario["faults"] = {"t_on": [1.5, 0.8, 9.0], "t_off": [math.inf, 1.2, math.inf]}
    res.status, res.t_fail = "diverged", float(res.t[-1]) + 0.01
    times = np.array([0.0, 0.7, 0.9, 1.6, 2.0])
    xs, us = sample_run(res, times)
    scene = Scene([res], ["s"], times, [xs], [us])
    got = []
    for i in range(len(times)):
        scene.render(i)
        got.append(scene.panels[0].status.text.replace("\n", " | "))
    scene.close()
    assert got[:4] == ["", "wind", "wind | fault: Fl", "fault: Mh"]
    assert got[4] == f"diverged at t = {res.t_fail:.2f} s | fault: Mh"


# ----------------------------------------------------------------------------- sweep runs
@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory):
    from telecrane.sweep import parse_spec, run_sweep

    doc = {
        "sweep": {"name": "anim", "draws": 2, "seed": 3, "design": "random"},
        "base": {"scenario": "paper", "disturbance": "wind", "set": {"t_end": 0.5}},
        "controllers": {"smc": {"controller": "smc"}},
        "params": {"plant.mp": {"dist": "uniform", "low": -0.5, "high": 1.0, "scale": "relative"}},
    }
    out = tmp_path_factory.mktemp("sweep") / "s"
    run_sweep(parse_spec(doc), out, executor="serial", reports=False)
    return out


@pytest.mark.slow  # a real sweep (two 0.5 s runs; the compile dominates)
def test_a_sweep_run_is_rebuilt_to_the_sweeps_own_numbers(tiny_sweep):
    from telecrane.animation.sweep_case import sweep_case
    from telecrane.metrics import summary

    for draw in (0, 1):
        case = sweep_case(tiny_sweep, draw)
        rec = case.record
        assert rec["draw"] == draw and rec["controller"] == "smc"
        assert case.result.scenario["plant"]["mp"] == rec["inputs"]["plant.mp"]
        assert case.result.scenario["seed"] == rec["seed"]
        got = summary(case.result)
        shared = [k for k, v in rec["outputs"].items() if k in got and math.isfinite(v)]
        assert len(shared) >= 10
        for k in shared:  # same configuration and seed: the same numbers
            assert got[k] == pytest.approx(rec["outputs"][k], rel=1e-12, abs=1e-15), k


@pytest.mark.slow  # a real sweep (two 0.5 s runs; the compile dominates)
def test_cli_animates_a_sweep_draw_and_explains_bad_picks(tiny_sweep, run_dir, tmp_path, capsys):
    out = tmp_path / "s.gif"
    base = ["animate", str(tiny_sweep), "--out", str(out), "--fps", "4", "--scale", "0.4"]
    assert main([*base, "--draw", "1"]) == 0
    printed = capsys.readouterr().out
    assert "re-simulated d000001__smc" in printed and out.is_file()
    for extra, needle in (
        (["--draw", "9"], "draw 9 of 'smc' is not in"),
        (["--draw", "0", "--controller", "pid"], "expected one of smc"),
        (["--controller", "smc"], "give --draw N as well"),
    ):
        assert main([*base, "--force", *extra]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and needle in err, err
    assert main(["animate", str(run_dir), "--out", str(out), "--force", "--draw", "0"]) == 2
    assert "not a sweep folder" in capsys.readouterr().err
