import numpy as np
import pytest

from parafoil_env import ParafoilModel, ParafoilParams, find_trim


@pytest.fixture(scope="session")
def model():
    return ParafoilModel()


@pytest.fixture(scope="session")
def glide(model):
    """The zero-brake trim at rigging 9 deg."""
    return find_trim(model, 0.0)[0]


def random_states(n, seed=0):
    """Perturbed glides: every angle, rate and velocity component non-zero."""
    rng = np.random.default_rng(seed)
    x = np.zeros((n, 18))
    x[:, 0:3] = rng.normal(0, 50, (n, 3))
    x[:, 3:9] = rng.uniform(-0.5, 0.5, (n, 6))
    x[:, 9:15] = rng.uniform(-0.6, 0.6, (n, 6))
    x[:, 15] = rng.uniform(6, 14, n)
    x[:, 16] = rng.uniform(-3, 3, n)
    x[:, 17] = rng.uniform(2, 7, n)
    return x


@pytest.fixture(scope="session")
def conservative_model():
    """Aerodynamics off, Munk moment on: a conservative two-body pendulum."""
    return ParafoilModel(ParafoilParams.paper().replace(aerodynamics=False, munk_moment=True))


def pytest_collection_modifyitems(items):
    """Grouped tests (the Ray sweeps, `xdist_group`) first: under `pytest -n 2 --dist loadgroup` one worker
    starts on them while the other takes the rest test by test."""
    items.sort(key=lambda item: item.get_closest_marker("xdist_group") is None)
