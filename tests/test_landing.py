"""Precision-landing pieces: the glide polar, the wind estimator, the guidance on a few drops."""

import gymnasium as gym
import numpy as np
import pytest

import parafoil_env  # noqa: F401
from baselines.glide_polar import glide_polar, stable_trim
from baselines.landing import PrecisionLandingPolicy
from baselines.ndi import NDIController
from baselines.plant_identification import PlantBank, PlantIdentifier
from baselines.touchdown import TouchdownPredictor
from baselines.wind_estimate import measure
from parafoil_env import ParafoilModel
from parafoil_env.dynamics import wrap_angle
from parafoil_env.envs.core import Simulator, glide_trim
from parafoil_env.envs.engine import actions_from_brakes
from parafoil_env.envs.tasks.base import payload_height_and_velocity
from parafoil_env.trim import find_trim
from parafoil_env.wind import WindEstimator

LANDING = "Parafoil9DOF-LandingZone-v0"


def test_glide_polar_spans_the_pre_stall_branch_and_inverts():
    polar = glide_polar(ParafoilModel())
    ratio = polar.glide_ratio(0.0)
    assert ratio[0] == pytest.approx(1 / np.tan(np.radians(19.26)), rel=2e-3)      # the zero-brake trim
    assert np.all(np.diff(ratio) < 0) and ratio[-1] < 1.8                         # brake steepens the glide
    for brake in (0.1, 0.35, 0.6):
        r = np.interp(brake, polar.brakes, polar.glide_ratio(-2.0))
        assert polar.brake_for_ratio(r, -2.0) == pytest.approx(brake, abs=1e-9)
    assert polar.brake_for_penetration(4.0)[0] == 1.0                             # the stalled glide: 4.9 m/s
    assert polar.brake_for_penetration(9.0)[0] == pytest.approx(0.5)


def test_wind_estimator_recovers_the_steady_wind_from_the_sensors():
    calm = gym.make_vec(LANDING, num_envs=4, wind_speed=(3.0, 5.0), frame_skip=5)
    calm.reset(seed=1)
    calm.step(np.zeros((4, 2)))
    steady = WindEstimator(4, 0.1)
    assert np.allclose(steady.update(measure(calm.unwrapped.engine)), calm.unwrapped.engine.sim.W, atol=1e-12)
    env = gym.make_vec(LANDING, num_envs=16, wind_speed=(3.0, 5.0), turbulence_w20=7.7, frame_skip=5)
    env.reset(seed=0)
    engine = env.unwrapped.engine
    estimator = WindEstimator(16, engine.dt, tau_s=10.0)
    raw, filtered = [], []
    for _ in range(600):                                                          # 60 s
        env.step(np.zeros((16, 2)))
        estimator.update(measure(engine))
        raw.append(np.linalg.norm(measure(engine) - engine.sim.W, axis=1))
        filtered.append(np.linalg.norm(estimator.estimate - engine.sim.W, axis=1))
    late = slice(300, None)
    # the fast part of the gusts is filtered out; their slow part is wind the canopy really meets
    assert np.mean(filtered[late]) < 0.85 * np.mean(raw[late]) and np.mean(filtered[late]) < 1.5


def test_precision_landing_lands_near_the_target_in_steady_wind():
    env = gym.make_vec(LANDING, num_envs=8, autoreset_mode="SAME_STEP", frame_skip=5)
    policy = PrecisionLandingPolicy(env)
    obs, _ = env.reset(seed=100_000)
    misses, done = np.full(8, np.nan), np.zeros(8, dtype=bool)
    while not done.all():
        action, _ = policy.predict(obs)
        obs, _, term, trunc, info = env.step(action)
        for i in np.flatnonzero((term | trunc) & ~done):
            misses[i] = info["final_info"]["distance_m"][i]
            done[i] = True
    assert np.median(misses) < 15.0 and np.percentile(misses, 75) < 40.0


def test_precision_landing_with_the_plant_known_plans_with_each_episodes_own_plant():
    heavy = {"payload_mass": (160.0, 160.0), "lift_scale": (0.95, 0.95)}
    env = gym.make_vec(LANDING, num_envs=2, autoreset_mode="SAME_STEP", frame_skip=5, domain_randomization=heavy)
    obs, _ = env.reset(seed=0)
    sim = env.unwrapped.engine.sim
    nominal, known = PrecisionLandingPolicy(env), PrecisionLandingPolicy(env, plant="known")
    for policy in (nominal, known):
        policy.predict(obs)
    assert all(planning == nominal.row_planning[0] for planning in nominal.row_planning)
    polar, predictor = known.row_planning[1]
    assert predictor.model.params == sim.row_models[1].params and known.controllers[1].model is sim.row_models[1]
    trim = glide_trim(sim.row_models[1])
    assert polar.airspeed_h[0] == pytest.approx(np.hypot(trim[15], trim[16]), rel=1e-3)
    assert polar.airspeed_h[0] > 1.05 * nominal.polar.airspeed_h[0]     # heavier, less lift: faster


def test_touchdown_predictor_lands_where_the_simulator_does():
    """Holding each candidate brake (flare at 4 m) from a glide in wind: the predictor's touchdown
    is the simulator's to the last digit, and more brake lands shorter."""
    brakes = np.array([0.0, 0.3, 0.6, 0.7])
    sim = Simulator(brakes.size)
    rng = np.random.default_rng(0)
    for i in range(brakes.size):
        sim.reset_row(i, rng, height=60.0, heading=0.5, wind=(-2.0, 1.0, 0.0))
    predicted = TouchdownPredictor(sim.model, sim.rates, brakes, 4.0, 1.0)(sim.X[0], sim.B[0], sim.W[0])
    landed, done = np.zeros((brakes.size, 2)), np.zeros(brakes.size, dtype=bool)
    while not done.all():
        height = np.array([payload_height_and_velocity(sim.X[i], sim.P[i])[0] for i in range(brakes.size)])
        for i in np.flatnonzero((height <= 0.0) & ~done):
            landed[i], done[i] = sim.X[i, :2], True
        sim.advance(np.c_[np.where(height <= 4.0, 1.0, brakes), np.zeros(brakes.size)])
    assert np.array_equal(predicted[:, :2], landed)
    assert np.all(np.diff(np.hypot(*predicted[:, :2].T)) < 0.0)            # released at (0, 0)


def test_model_timed_flare_predicts_the_simulators_touchdown_speed_and_halves_it():
    """From a zero-brake glide in wind, each candidate flare height: the predictor's touchdown vertical
    speed is the simulator's to the last digit; the best of them is below half the unflared one."""
    heights = np.array([-1.0, 3.0, 4.0, 5.0, 6.0, 8.0])                  # -1: no flare
    sim = Simulator(heights.size)
    rng = np.random.default_rng(0)
    for i in range(heights.size):
        sim.reset_row(i, rng, height=20.0, heading=0.5, wind=(-2.0, 1.0, 0.0))
    predictor = TouchdownPredictor(sim.model, sim.rates, [0.0], 6.0, 1.0, speed_up_m=25.0)
    predicted = predictor.flare_timing(sim.X[0], sim.B[0], sim.W[0], heights)
    vz, done = np.zeros(heights.size), np.zeros(heights.size, dtype=bool)
    while not done.all():
        hv = [payload_height_and_velocity(sim.X[i], sim.P[i]) for i in range(heights.size)]
        height = np.array([h for h, _ in hv])
        for i in np.flatnonzero((height <= 0.0) & ~done):
            vz[i], done[i] = hv[i][1][2], True
        sim.advance(np.c_[np.where(height <= heights, 1.0, 0.0), np.zeros(heights.size)])
    assert np.array_equal(predicted[:, 3], vz)
    assert vz[1:].min() < 0.5 * vz[0] and vz[-1] > vz[1:].min() + 1.0          # timing matters


def test_heading_loop_holds_heading_in_turbulence_when_it_inverts_the_local_wind():
    # the planning wind (the low-passed estimate) misses the gusts' sideslip, and the inversion's yaw
    # drift with it; the air data's local wind does not
    n = 8
    errors = {}
    for local in (False, True):
        env = gym.make_vec(LANDING, num_envs=n, wind_speed=(0.0, 5.0), turbulence_w20=7.7, frame_skip=5)
        env.reset(seed=7)
        engine = env.unwrapped.engine
        estimator = WindEstimator(n, engine.dt)
        controllers = [NDIController(engine.sim.model, "best", dt=engine.dt) for _ in range(n)]
        psi_cmd = engine.sim.X[:, 8] + np.radians(90.0)
        late = []
        for step in range(300):                                                   # 30 s
            estimator.update(measure(engine))
            action = np.zeros((n, 2), dtype=np.float32)
            for i, ctl in enumerate(controllers):
                ctl.delta_a = engine.sim.B[i, 1]
                wind = measure(engine)[i] if local else estimator.estimate[i]
                action[i] = actions_from_brakes((0.0, ctl.command(engine.sim.X[i], psi_cmd=psi_cmd[i], wind=wind)))
            env.step(action)
            if step >= 100:
                late.append(np.abs(wrap_angle(psi_cmd - engine.sim.X[:, 8])))
        errors[local] = np.degrees(np.mean(late))
    assert errors[True] < 1.0 and errors[False] > 3.0 * errors[True]


def test_final_turns_back_through_its_course_not_round_the_back():
    turn = PrecisionLandingPolicy._through_course
    rad = np.radians
    # an S-turn reversal from 100 deg left of the final heading to 100 deg right: through the course,
    # where the shortest way (200 deg -> -160 deg) would go round the back
    assert turn(rad(-100.0), rad(100.0), 0.0) - rad(-100.0) == pytest.approx(rad(179.0))
    assert wrap_angle(rad(100.0) - rad(-100.0)) < 0.0
    # small errors are the heading loop's own
    assert turn(rad(30.0), rad(50.0), rad(40.0)) == pytest.approx(rad(50.0))
    assert turn(rad(175.0), rad(-170.0), rad(180.0)) - rad(175.0) == pytest.approx(rad(15.0))


def test_plant_identification_finds_the_candidate_that_glides_as_measured():
    model = ParafoilModel()
    bank = PlantBank(model, {"payload_mass": (110.0, 160.0), "drag_scale": (0.95, 1.10)}, size=4)
    assert bank.models[0] is model and len({m.params for m in bank.models}) == 4
    for k, brake in ((5, 0.25), (-1, 1.0)):            # a candidate's trims, from the nominal's: the search's
        searched = stable_trim(bank.models[3], brake, None, post_stall=brake == 1.0).state
        assert np.allclose(bank.polars[3].states[k], searched, rtol=0, atol=1e-9)
    identifier = PlantIdentifier(bank, n=3, dt=0.1, settle_s=1.0)
    flown, wind = bank.models[2], np.array([2.0, -1.0, 0.0])
    x = next(t for t in find_trim(flown, 0.0) if t.stable).state.copy()
    x[15:18] += wind                                      # the trim is air-relative; GPS sees the wind too
    turning = x.copy()
    turning[14] = 0.2
    for step in range(100):                               # 10 s of steady glide
        best = identifier.update(0, x, 0.0, wind)
        identifier.update(1, turning, 0.0, wind)          # in a turn nothing is measured: the nominal plant
        identifier.update(2, x, 0.0, wind, gust_sigma=1.0)  # nor in turbulence
        if step < 9:                                      # not yet steady for 1 s
            assert best == 0 and identifier.measured[0] == 0
    assert identifier.best(0) == 2 and identifier.measured[0] > 80     # only candidate 2's polar fits
    assert identifier.best(1) == 0 and identifier.measured[1] == 0 and identifier.measured[2] == 0
    measured = identifier.measured[0]
    for _ in range(9):                                    # a brake step: the glide lags, nothing is measured
        identifier.update(0, x, 0.5, wind)
    assert identifier.measured[0] == measured
    identifier.restart(0)
    assert identifier.best(0) == 0


def test_precision_landing_with_the_plant_identified_plans_with_the_nearest_candidate():
    light = {"payload_mass": (108.0, 108.0)}
    env = gym.make_vec(LANDING, num_envs=1, autoreset_mode="SAME_STEP", frame_skip=5, domain_randomization=light)
    obs, _ = env.reset(seed=3)
    policy = PrecisionLandingPolicy(env, plant="identified", plant_ranges={"payload_mass": (100.0, 160.0)}, bank_size=4)
    masses = [m.params.payload_mass for m in policy.identifier.bank.models]
    while policy.identifier.measured[0] < 100:           # 10 s of quasi-steady straight flight
        obs, *_ = env.step(policy.predict(obs)[0])
    nearest = int(np.argmin(np.abs(np.array(masses) - 108.0)))
    assert nearest != 0 and policy.identifier.best(0) == nearest
    assert policy.row_planning[0][1].model is policy.identifier.bank.models[nearest]
    with pytest.raises(ValueError, match="plant_ranges"):
        PrecisionLandingPolicy(env, plant="identified")
    with pytest.raises(ValueError, match="unknown plant ranges"):
        PlantBank(ParafoilModel(), {"wing_area": (1.0, 2.0)})
