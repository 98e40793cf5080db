"""benchmarks/mismatch_sensitivity.py: the `mismatch` plants drawn again as the benchmark drew them, and the fit."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from agents.evaluation import MISMATCH

_SPEC = importlib.util.spec_from_file_location(
    "mismatch_sensitivity", Path(__file__).parent.parent / "benchmarks" / "mismatch_sensitivity.py")
ms = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(ms)

HEADING = "Parafoil9DOF-Heading-v0"


def test_each_scenarios_plant_is_its_own_seeds_inside_the_ranges():
    """Scenario i's plant depends on its seed only (not on how many are drawn), lies in MISMATCH's ranges and
    differs from the others'."""
    six = ms.plants(HEADING, 6, 100000)
    assert six.shape == (6, 4) and np.array_equal(six, ms.plants(HEADING, 12, 100000)[:6])
    lo, hi = np.array([MISMATCH[k] for k in ms.PARAMETERS]).T
    assert ((six >= lo) & (six <= hi)).all()
    assert len({tuple(row) for row in six}) == 6
    assert not np.array_equal(six, ms.plants(HEADING, 6, 100006))


def test_the_fit_recovers_a_planted_dependence_across_each_range():
    """y = 5 + 3 (mass scaled to its range) - 2 (drag scaled): the coefficients are (3, 0, 0, -2), each
    interval holding its value; without noise every draw fits it exactly."""
    rng = np.random.default_rng(1)
    lo, hi = np.array([MISMATCH[k] for k in ms.PARAMETERS]).T
    values = lo + (hi - lo) * rng.uniform(size=(40, 4))
    scaled = (values - lo) / (hi - lo)
    y = 5.0 + 3.0 * scaled[:, 0] - 2.0 * scaled[:, 3]
    coefficients, interval = ms.range_fit(values, y)
    assert np.allclose(coefficients, [3.0, 0.0, 0.0, -2.0], atol=1e-9)
    assert np.allclose(interval, [[3.0, 0.0, 0.0, -2.0]] * 2, atol=1e-8)
    noisy, (low, high) = ms.range_fit(values, y + rng.normal(0.0, 0.3, 40))
    assert (low < [3.0, 0.0, 0.0, -2.0]).all() and (high > [3.0, 0.0, 0.0, -2.0]).all()
    assert np.allclose(noisy, [3.0, 0.0, 0.0, -2.0], atol=0.5)


def test_results_of_other_scenarios_are_refused():
    entry = {"reference": {"name": "NDI"}, "rl": {}, "controllers": {"NDI": [{"heading_excess_deg": 1.0}] * 3}}
    with pytest.raises(ValueError, match="3 stored scenarios, 4 plants drawn"):
        ms.sensitivity(entry, HEADING, np.zeros((4, 4)))
