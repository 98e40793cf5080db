"""Continuation of glide equilibria in the rigging angle, and steady turns (short segments)."""

import math

import numpy as np
import pytest

from parafoil_env import Schedule, find_trim, simulate
from parafoil_env.continuation import GlideSystem, trace
from parafoil_env.turns import continue_turns


def _segment(model, mu_start, pick, direction, mu_range_deg, delta_s=0.0):
    system = GlideSystem(model, delta_s)
    trim = pick(find_trim(system.model_at(math.radians(mu_start)), delta_s))
    y0 = GlideSystem.unknowns(trim.state, math.radians(mu_start))
    return system, trace(system, y0, direction, tuple(math.radians(m) for m in mu_range_deg))


@pytest.fixture(scope="module")
def lower_fold(model):
    """Zero brake, from the pre-stall trim at mu = 5 deg towards smaller mu, around the fold near 4.1 deg."""
    return _segment(model, 5.0, lambda trims: trims[0], -1, (3.5, 5.2))


def test_points_are_equilibria_that_find_trim_also_finds(model, lower_fold):
    system, (points, _) = lower_fold
    assert max(p.residual for p in points) < 1e-8
    p = points[len(points) // 4]
    trims = find_trim(system.model_at(math.radians(p.mu_deg)), 0.0)
    assert min(abs(t.alpha_deg - p.alpha_deg) for t in trims) < 1e-5


def test_fold_where_d_mu_ds_changes_sign(lower_fold):
    _, (points, special) = lower_fold
    folds = [s for s in special if s.kind == "fold"]
    assert len(folds) == 1
    fold = folds[0]
    mus = np.array([p.mu_deg for p in points])
    assert fold.mu_deg == pytest.approx(mus.min(), abs=1e-3)       # the branch turns back there
    assert mus[0] > fold.mu_deg and mus[-1] > fold.mu_deg
    assert {fold.n_unstable_before, fold.n_unstable_after} == {0, 1}   # stable below, saddle above


def test_hopf_points_near_the_upper_fold(model):
    """Zero brake: a Hopf point, the fold and a second Hopf point within 0.25 deg of alpha_p."""
    system, (points, special) = _segment(model, 7.3, lambda trims: trims[-1], +1, (7.0, 7.6))
    kinds = sorted(s.kind for s in special)
    assert kinds == ["fold", "hopf", "hopf"]
    alphas = [s.alpha_deg for s in special]
    assert max(alphas) - min(alphas) < 0.25
    for s in special:
        if s.kind == "hopf":
            assert abs(s.n_unstable_after - s.n_unstable_before) == 2 and s.frequency > 0.1
    hopf = next(s for s in special if s.kind == "hopf")
    near = min(points, key=lambda p: abs(p.mu_deg - hopf.mu_deg) + abs(p.alpha_deg - hopf.alpha_deg))
    crossing = near.eigenvalues[np.argmin(np.abs(near.eigenvalues.real))]
    assert abs(crossing.real) < 1e-2 and abs(crossing.imag) == pytest.approx(hopf.frequency, rel=0.05)


def test_steady_turn_matches_simulation(model, glide):
    turn = continue_turns(model, glide.state, 0.0, np.linspace(0.0, 0.24, 7))[-1]
    assert turn["residual"] < 1e-9 and turn["stable"]
    traj = simulate(model, glide.state, Schedule.ramps((1.0, 0.0, 0.24)), 100.0)
    late = traj.t >= 80.0
    assert turn["yaw_rate_deg_s"] == pytest.approx(math.degrees(traj["rp"][late].mean()), rel=0.01)
    assert turn["sink_rate_m_s"] == pytest.approx(traj["wc"][late].mean(), rel=0.01)
    assert turn["alpha_deg"] == pytest.approx(math.degrees(traj["alpha_p"][late].mean()), rel=0.01)


def test_steepest_spiral_is_a_stalled_turn_sinking_faster_than_the_straight_stall(model, glide):
    from parafoil_env.turns import steepest_spiral

    delta_s, delta_a, sink = steepest_spiral(model, np.linspace(0.0, 1.0, 11))
    assert delta_a == 0.24 and 0.4 <= delta_s <= 0.8
    # faster than the zero-brake full turn (5.67 m/s, docs/BIFURCATION.md) and the full-brake straight stall
    straight = simulate(model, glide.state, Schedule.ramps((0.0, 1.0, 0.0)), 90.0)
    assert sink > straight["wc"][straight.t >= 60.0].mean() + 0.1 > 5.67 + 0.1
    # the settled sink of those controls, flown independently
    traj = simulate(model, glide.state, Schedule.ramps((0.0, delta_s, delta_a)), 90.0)
    assert traj["wc"][traj.t >= 60.0].mean() == pytest.approx(sink, rel=0.01)
    assert np.ptp(traj["wc"][traj.t >= 60.0]) < 0.05                   # settled, not a limit cycle
