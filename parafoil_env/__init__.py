"""parafoil-env: the 9-DOF parafoil-payload model of Prakash and Ananthkrishnan (AIAA 2006-6130)."""

from parafoil_env.model import STATE_INDEX, STATE_NAMES, ParafoilModel
from parafoil_env.params import ParafoilParams

__all__ = ["ParafoilModel", "ParafoilParams", "STATE_NAMES", "STATE_INDEX"]
__version__ = "0.1.0"
