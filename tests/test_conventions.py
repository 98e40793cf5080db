"""The environments at the ecosystem's edges: time limits, vector info and autoreset, seeding,
rendering, the SB3 adapter and torchrl (each item of the conventions issue)."""

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import parafoil_env  # registers the ids
from parafoil_env.envs import ENV_IDS
from parafoil_env.envs.sb3 import ParafoilSB3VecEnv

IDS = list(ENV_IDS.values())
HEADING = "Parafoil9DOF-Heading-v0"
ZERO = np.zeros(2, dtype=np.float32)


def scalar_length(env):
    env.reset(seed=0)
    for k in range(1, 10**6):
        _, _, term, trunc, _ = env.step(ZERO)
        if term or trunc:
            return k, trunc


def vector_length(vec):
    vec.reset(seed=0)
    for k in range(1, 10**6):
        _, _, term, trunc, _ = vec.step(np.zeros((1, 2), dtype=np.float32))
        if term[0] or trunc[0]:
            return k, bool(trunc[0])


def sb3_length(venv):
    venv.seed(0)
    venv.reset()
    for k in range(1, 10**6):
        _, _, done, infos = venv.step(np.zeros((1, 2)))
        if done[0]:
            return k, infos[0]["TimeLimit.truncated"]


@pytest.mark.parametrize("frame_skip", [1, 3, 5, 7])
def test_one_time_limit_through_make_make_vec_and_sb3_at_every_frame_skip(frame_skip):
    expected = math.ceil(150.0 / (0.02 * frame_skip) - 1e-9)          # 150 s, the heading task's limit
    env = gym.make(HEADING, frame_skip=frame_skip)
    vec = gym.make_vec(HEADING, num_envs=1, frame_skip=frame_skip)
    sb3 = ParafoilSB3VecEnv(HEADING, num_envs=1, frame_skip=frame_skip)
    assert scalar_length(env) == vector_length(vec) == sb3_length(sb3) == (expected, True)
    assert env.spec.max_episode_steps == vec.spec.max_episode_steps == expected


def test_time_limit_keywords():
    long = {"start_height": (3000.0, 3000.0), "frame_skip": 5}
    assert scalar_length(gym.make(HEADING, max_episode_seconds=400, **long)) == (4000, True)
    assert vector_length(gym.make_vec(HEADING, num_envs=1, max_episode_seconds=400, **long)) == (4000, True)
    # a step cap shortens the episode the same way through make (Gymnasium's TimeLimit) and make_vec
    assert scalar_length(gym.make(HEADING, max_episode_steps=123, frame_skip=5)) == (123, True)
    assert vector_length(gym.make_vec(HEADING, num_envs=1, max_episode_steps=123, frame_skip=5)) == (123, True)
    # -1: no cap, as gymnasium.make reads it (not a truncation at every step)
    assert vector_length(gym.make_vec(HEADING, num_envs=1, max_episode_steps=-1, frame_skip=5)) == (1500, True)
    for bad in (0, -3.0, math.nan, math.inf, "long"):
        with pytest.raises(ValueError, match="max_episode_seconds"):
            gym.make(HEADING, max_episode_seconds=bad)
    for bad in (0, -2, 1.5):
        with pytest.raises(ValueError, match="max_episode_steps"):
            gym.make_vec(HEADING, num_envs=1, max_episode_steps=bad)


@pytest.mark.parametrize("env_id", IDS)
def test_vector_info_has_gymnasium_layout_and_the_scalar_keys(env_id):
    from gymnasium.wrappers.vector import DictInfoToList

    n = 3
    vec = gym.make_vec(env_id, num_envs=n, autoreset_mode="SAME_STEP", max_episode_seconds=0.3)
    _, info = vec.reset(seed=4)
    scalar_info = gym.make(env_id, max_episode_seconds=0.3).reset(seed=4)[1]
    assert set(scalar_info) <= set(info)
    for key, value in scalar_info.items():
        assert info[f"_{key}"].all() and np.array_equal(info[key][0], value)
    for _ in range(15):
        _, _, term, trunc, info = vec.step(np.zeros((n, 2)))
    assert (term | trunc).all() and info["_final_info"].all()
    final = info["final_info"]
    assert isinstance(final, dict) and final["_state"].all() and final["state"].shape == (n, 18)
    assert final["time_s"] == pytest.approx([0.3] * n)
    listed = DictInfoToList(gym.make_vec(env_id, num_envs=n, autoreset_mode="SAME_STEP", max_episode_seconds=0.3))
    _, infos = listed.reset(seed=4)
    assert isinstance(infos, list) and np.array_equal(infos[1]["joint_force"], listed.unwrapped.engine.sim.FC[1])
    for _ in range(15):
        _, _, _, _, infos = listed.step(np.zeros((n, 2)))
    assert all("final_info" in i and "wind" in i["final_info"] for i in infos)


@pytest.mark.parametrize("env_id", IDS)
def test_next_step_autoreset_equals_sync_vector_env_under_normalize_observation(env_id):
    from gymnasium.wrappers.vector import NormalizeObservation

    n, steps = 3, 120
    kw = {"max_episode_seconds": 1.5, "turbulence_w20": 4.0, "frame_skip": 2}
    native = NormalizeObservation(gym.make_vec(env_id, num_envs=n, **kw))
    sync = NormalizeObservation(gym.make_vec(env_id, num_envs=n, vectorization_mode="sync", **kw))
    assert native.unwrapped.autoreset_mode == native.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert sync.unwrapped.autoreset_mode == AutoresetMode.NEXT_STEP
    a, _ = native.reset(seed=9)
    b, _ = sync.reset(seed=9)
    assert np.array_equal(a, b)
    actions = np.random.default_rng(5).uniform(-1, 1, (steps, n, 2)).astype(np.float32)
    ends = 0
    for k in range(steps):
        ra, rb = native.step(actions[k]), sync.step(actions[k])
        for x, y in zip(ra[:4], rb[:4], strict=True):
            assert np.array_equal(x, y)
        assert np.array_equal(ra[4]["state"], rb[4]["state"])
        ends += int((ra[2] | ra[3]).sum())
    assert ends >= 2 * n                       # several autoresets on both


def test_disabled_autoreset_and_reset_mask():
    vec = gym.make_vec(HEADING, num_envs=3, autoreset_mode=AutoresetMode.DISABLED, max_episode_seconds=0.1)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    vec.reset(seed=1)
    for _ in range(5):
        _, _, _, trunc, _ = vec.step(np.zeros((3, 2)))
    assert trunc.all()
    with pytest.raises(RuntimeError, match="reset_mask"):
        vec.step(np.zeros((3, 2)))
    before = vec.unwrapped.engine.sim.X.copy()
    mask = np.array([True, False, True])
    _, info = vec.reset(options={"reset_mask": mask})
    after = vec.unwrapped.engine.sim.X
    assert np.array_equal(after[1], before[1]) and not np.array_equal(after[0], before[0])
    assert np.array_equal(info["_state"], mask) and np.array_equal(info["_time_s"], mask)
    with pytest.raises(ValueError):
        gym.make_vec(HEADING, num_envs=2, autoreset_mode="sometimes")


def test_reset_clears_the_previous_episode_and_pickles_equal():
    a, b = gym.make(HEADING), gym.make(HEADING)
    a.reset(seed=3)
    for _ in range(40):
        a.step(np.array([1.0, 1.0], dtype=np.float32))
    ia, ib = a.reset(seed=11)[1], b.reset(seed=11)[1]
    assert ia.keys() == ib.keys() and all(np.array_equal(ia[k], ib[k]) for k in ia)
    assert 1000.0 < np.linalg.norm(ia["joint_force"]) < 2000.0          # the glide's joint force, not zero
    clone = pickle.loads(pickle.dumps(a))
    assert all(np.array_equal(x, y) for x, y in zip(clone.step(ZERO)[:1], a.step(ZERO)[:1], strict=True))


def test_sb3_set_attr_applies_frame_skip_or_raises():
    venv = ParafoilSB3VecEnv(HEADING, num_envs=2)
    venv.set_attr("frame_skip", 5)
    assert venv.get_attr("frame_skip") == [5, 5] and math.isclose(venv.engine.dt, 0.1)
    venv.seed(0)
    venv.reset()
    t0 = venv.engine.sim.t.copy()
    venv.step(np.zeros((2, 2)))
    assert venv.engine.sim.t - t0 == pytest.approx([0.1, 0.1])
    with pytest.raises(ValueError, match="frame_skip"):
        venv.set_attr("frame_skip", 0)
    with pytest.raises(AttributeError, match="cannot set"):
        venv.set_attr("brake_rate", 2.0)


def test_seeds_numpy_integers_and_the_vector_seed_tuple():
    vec = gym.make_vec(HEADING, num_envs=3)
    obs, _ = vec.reset(seed=np.int64(7))
    assert vec.unwrapped.np_random_seed == (7, 8, 9)
    same, _ = gym.make_vec(HEADING, num_envs=3).reset(seed=7)
    assert np.array_equal(obs, same)
    env = gym.make(HEADING)
    assert np.array_equal(env.reset(seed=np.int32(8))[0], obs[1])
    assert env.unwrapped.np_random_seed == 8
    vec.reset(seed=[np.int64(1), 2, np.uint8(3)])
    assert vec.unwrapped.np_random_seed == (1, 2, 3)


def test_vector_render_and_no_figure_leaks():
    import matplotlib.pyplot as plt

    open_figures = len(plt.get_fignums())
    vec = gym.make_vec(HEADING, num_envs=2, render_mode="rgb_array")
    vec.reset(seed=0)
    vec.step(np.zeros((2, 2)))
    frame = vec.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.std() > 0
    for _ in range(5):                        # dropped without close(): nothing left behind in pyplot
        env = gym.make(HEADING, render_mode="rgb_array")
        env.reset(seed=0)
        env.render()
    assert len(plt.get_fignums()) == open_figures
    env.close()
    with pytest.raises(RuntimeError, match="close"):
        env.render()
    vec.close()


def test_unknown_keyword_uses_pythons_wording():
    with pytest.raises(TypeError, match="got an unexpected keyword argument 'frameskip'.*frame_skip|valid"):
        gym.make(HEADING, frameskip=1)


@pytest.mark.parametrize("env_id", IDS)
def test_torchrl_gym_env_and_wrapped_native_vector_env(env_id):
    torchrl_envs = pytest.importorskip("torchrl.envs")
    from torchrl.envs.utils import check_env_specs

    check_env_specs(torchrl_envs.GymEnv(env_id))
    for mode in ("DISABLED", "SAME_STEP"):          # torchrl takes these two modes of a Gymnasium vector env
        wrapped = torchrl_envs.GymWrapper(gym.make_vec(env_id, num_envs=4, autoreset_mode=mode,
                                                       max_episode_seconds=0.3))
        check_env_specs(wrapped)
        rollout = wrapped.rollout(40, break_when_any_done=False)
        assert rollout["next", "done"].sum() >= 4


def test_the_installed_distribution_carries_the_package_version():
    """pyproject reads the version from `parafoil_env.__version__`: one place, what pip and the changelog show."""
    import re
    from importlib.metadata import version

    assert version("parafoil-env") == parafoil_env.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+(\.dev\d+)?", parafoil_env.__version__)
