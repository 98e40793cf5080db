# Residual SAC on each task's analytic reference (agents/hybrid.py): the agent's action times residual_scale
# is added to the reference's; the observation gains the reference's action. Otherwise sac.yml's entries
# (`base: sac`), the backend SBX as for SAC (`train.py --backend sbx`).
# Heading: full authority (residual_scale 1.0, as the heading residual PPO) and 0.5M steps: 8.36 deg on validation,
# the mean of five seeds, against plain SAC's 8.214 and NDI's 6.725 (at 0.3 of the authority 8.631, two seeds);
# not in the benchmark (docs/TRAINING.md).
Parafoil9DOF-Heading-v0:
  base: sac
  residual_scale: 1.0
  n_timesteps: 500000

# height loss and landing: sac.yml's entries at the residual PPO's scale, not trained yet (docs/TRAINING.md)
Parafoil9DOF-HeightLoss-v0:
  base: sac
  residual_scale: 0.3

Parafoil9DOF-LandingZone-v0:
  base: sac
  residual_scale: 0.3
