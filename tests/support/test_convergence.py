"""The shared EOC helper against hand-computed slopes."""

from __future__ import annotations

import numpy as np
import pytest

from .convergence import eoc, local_eoc


def test_eoc_recovers_the_exponent_of_a_power_law():
    h = np.array([0.1, 0.05, 0.025, 0.0125])
    assert eoc(h, 3.0 * h**1.5) == pytest.approx(1.5, abs=1e-12)
    assert eoc(list(h[::-1]), list(7.0 * h[::-1] ** 0.25)) == pytest.approx(0.25, abs=1e-12)


def test_eoc_is_the_least_squares_slope_not_a_pair():
    # log h = [0, 1, 2], log err = [0, 2, 2.5]: the pairs give 2 and 0.5, the end points 1.25,
    # least squares sum((x - 1)(y - 1.5)) / sum((x - 1)^2) = (1.5 + 1) / 2 = 1.25 ...
    h = np.exp([0.0, 1.0, 2.0])
    np.testing.assert_allclose(local_eoc(h, np.exp([0.0, 2.0, 2.5])), [2.0, 0.5], atol=1e-12)
    assert eoc(h, np.exp([0.0, 2.0, 2.5])) == pytest.approx(1.25, abs=1e-12)
    # ... and with log err = [0, 3, 2] (end points 1, pairs 3 and -1): (5/3 + 1/3) / 2 = 1
    assert eoc(h, np.exp([0.0, 3.0, 2.0])) == pytest.approx(1.0, abs=1e-12)
    # four points off a line: the fit differs from every pair and from the end points
    h4 = np.exp([0.0, 1.0, 2.0, 3.0])
    e4 = np.exp([0.0, 2.0, 2.0, 4.0])  # x mean 1.5, y mean 2: (3 + 0 + 0 + 3) / 5 = 1.2
    assert eoc(h4, e4) == pytest.approx(1.2, abs=1e-12)


def test_local_eoc_with_halved_steps_is_log2_of_the_error_ratios():
    h = 0.1 / 2.0 ** np.arange(4)
    err = np.array([1e-2, 2.6e-3, 6.1e-4, 1.6e-4])
    np.testing.assert_allclose(local_eoc(h, err), np.log2(err[:-1] / err[1:]), rtol=1e-13)


@pytest.mark.parametrize(
    ("h", "err", "match"),
    [
        ([0.1, 0.05], [1e-3], "same length >= 2"),
        ([0.1], [1e-3], "same length >= 2"),
        ([0.1, 0.05], [1e-3, 0.0], "finite and > 0"),
        ([0.1, -0.05], [1e-3, 1e-4], "finite and > 0"),
        ([0.1, 0.05], [1e-3, np.nan], "finite and > 0"),
    ],
)
def test_bad_input_is_one_clear_error(h, err, match):
    with pytest.raises(ValueError, match=match):
        eoc(h, err)
    with pytest.raises(ValueError, match=match):
        local_eoc(h, err)
