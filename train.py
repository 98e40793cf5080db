"""Train Stable-Baselines3 PPO or SAC on a parafoil environment.

    python train.py --algo sac                      # heading tracking, the file's defaults
    python train.py --algo ppo --env Parafoil9DOF-LandingZone-v0 --seed 1

See agents/training.py for the run directory layout; agents/hyperparams/ for settings.
"""

import sys

from agents.training import main

if __name__ == "__main__":
    sys.exit(main())
