"""parafoil-env: the 9-DOF parafoil-payload model of Prakash and Ananthkrishnan (AIAA 2006-6130)."""

from parafoil_env.model import STATE_INDEX, STATE_NAMES, ParafoilModel
from parafoil_env.params import ParafoilParams
from parafoil_env.simulate import Schedule, Trajectory, simulate
from parafoil_env.trim import Trim, find_trim

__all__ = ["ParafoilModel", "ParafoilParams", "STATE_NAMES", "STATE_INDEX", "Schedule",
           "Trajectory", "simulate", "Trim", "find_trim"]
__version__ = "0.2.0.dev0"   # PEP 440: 0.2.0 in development (docs/CHANGELOG.md); pyproject reads it

from parafoil_env import envs as _envs  # noqa: E402,F401  (registers the Gymnasium ids)
