"""Steady glides (Sec. IV) and their stability."""

import numpy as np
import pytest

from parafoil_env import ParafoilModel, ParafoilParams, find_trim
from parafoil_env.stability import jacobian, reduced_jacobian


def test_zero_brake_glide_at_rigging_9(model):
    trims = find_trim(model, 0.0)
    assert len(trims) == 1
    t = trims[0]
    assert t.residual < 1e-9 and t.stable
    assert t.alpha_deg == pytest.approx(11.0, abs=0.5) and t.gamma_deg == pytest.approx(19.0, abs=1.0)
    assert 2.5 < t.glide_ratio < 3.0           # about 275 m of range per 100 m of height


def test_full_brake_post_stall_trim_at_rigging_9(model):
    stable = [t for t in find_trim(model, 1.0) if t.stable]
    assert any(t.alpha_deg == pytest.approx(38.0, abs=1.0) and t.gamma_deg == pytest.approx(52.0, abs=1.5)
               and t.residual < 1e-9 for t in stable)


def test_three_trims_at_small_rigging():
    """mu = 6 deg, zero brake: pre-stall and post-stall stable glides with an unstable one between."""
    trims = find_trim(ParafoilModel(ParafoilParams.paper(rigging_deg=6.0)), 0.0)
    assert [t.stable for t in trims] == [True, False, True]
    assert trims[0].alpha_deg < trims[1].alpha_deg < trims[2].alpha_deg
    assert all(t.residual < 1e-9 for t in trims)


def test_reduced_spectrum_is_the_full_one_without_its_structural_zeros(model, glide):
    full = np.linalg.eigvals(jacobian(model, glide.state, glide.controls))
    reduced = np.linalg.eigvals(reduced_jacobian(model, glide.state, glide.controls))
    assert full.size - reduced.size == 3                 # heading, payload yaw, payload spin
    assert np.sort(np.abs(full))[:3].max() < 1e-6
    remaining = list(full[np.argsort(np.abs(full))[3:]])
    for ev in reduced:
        k = int(np.argmin(np.abs(np.array(remaining) - ev)))
        assert abs(remaining.pop(k) - ev) < 1e-5 * max(1.0, abs(ev))
