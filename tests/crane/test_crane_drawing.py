"""The drawing uses the model's kinematics: check the kinematics and that the figure renders."""

from __future__ import annotations

import math

import numpy as np
import pytest

from telecrane.crane import CraneModel
from telecrane.crane.kinematics import points


def test_kinematics_consistent_with_model(states):
    model = CraneModel()
    p = model.params
    for x in states[:30]:
        q = x[:5]
        pts = points(p, q)
        # cylinder triangle: |K - I| = ll(psi)
        assert np.linalg.norm(pts["K"] - pts["I"]) == pytest.approx(
            model.cylinder_length(q[1]), rel=1e-13
        )
        # rope point k below the tip, payload s below the rope point along the swing angle
        assert np.linalg.norm(pts["P"] - pts["tip"]) == pytest.approx(p.k, rel=1e-13)
        d = pts["payload"] - pts["P"]
        assert np.linalg.norm(d) == pytest.approx(q[3], rel=1e-13)
        assert math.atan2(d[0], -d[1]) == pytest.approx(q[4], abs=1e-13)
        assert np.linalg.norm(pts["tip"]) == pytest.approx(0.5 * (p.lt + p.lb) + q[2], rel=1e-13)


def test_draw_crane_renders(tmp_path):
    pytest.importorskip("matplotlib")
    from telecrane.crane.drawing import draw_crane, save_model_figure

    fig, ax = draw_crane()
    assert len(ax.lines) > 10
    path = tmp_path / "crane.png"
    save_model_figure(str(path))
    assert path.stat().st_size > 10_000
    import matplotlib.pyplot as plt

    plt.close(fig)
