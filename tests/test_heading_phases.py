"""benchmarks/heading_phases.py: the heading score split by the ideal turn's phase."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

_SPEC = importlib.util.spec_from_file_location(
    "heading_phases", Path(__file__).parent.parent / "benchmarks" / "heading_phases.py")
hp = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(hp)


def test_the_parts_add_up_to_the_score_and_each_error_lands_in_its_phase():
    dt = 0.1
    ideal = np.r_[np.linspace(60.0, 0.0, 40), np.zeros(160)]              # turning for 4 s, then arrived
    late_offset = ideal.copy()
    late_offset[150:] = 2.0                                              # an offset 11 s after the arrival
    masks, parts = hp.phase_split(late_offset, ideal, dt)
    assert masks["turning"].sum() == 39 and masks["early"].sum() == 50 and masks["late"].sum() == 111
    assert parts == pytest.approx({"turning": 0.0, "early": 0.0, "late": 2.0 * 50 / 200})
    lagging = np.r_[np.linspace(60.0, 0.0, 60), np.zeros(140)]           # a slower turn: the loss while turning
    _, parts = hp.phase_split(-lagging, ideal, dt)                       # and just after the arrival
    assert sum(parts.values()) == pytest.approx(np.mean(lagging) - np.mean(ideal))
    assert parts["turning"] > 0 and parts["early"] > 0 and parts["late"] == 0.0
    delta_s = np.r_[np.tile([0.0, 1.0], 20), np.zeros(160)]
    assert hp.brake_use(delta_s, masks["turning"], dt) == pytest.approx((19 / 39, 38 / (39 * dt)))
    assert hp.brake_use(delta_s, ~masks["turning"], dt) == pytest.approx((1 / 161, 2 / (161 * dt)))   # its last 1
