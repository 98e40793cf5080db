# PPO as the outer loop of NDI (agents/hybrid.py): the agent commands the symmetric brake and a yaw
# rate, its second action times yaw_rate_max_deg (deg/s; the canopy's steady yaw rate at full asymmetric
# brake is 15.2 deg/s, docs/BIFURCATION.md, and NDI (best) caps its command at 15), and NDI's inner loop gives the
# asymmetric brake. Otherwise ppo.yml's entries (`base: ppo`), its rewards and features included: on heading
# 128 x 128, the rate falling linearly to 0 and the 'precision' term, 8.4 deg against 10.05 (64 x 64, constant
# rate, no precision term) on validation, seed 0 (docs/TRAINING.md). With ppo.yml's heading entry it observes the
# air data relative to the sensors' wind estimate (`air_data: estimated`): 9.036 deg on validation against 8.998
# relative to the environment's steady wind, the mean of five seeds, within the 1 % fixed before scoring.
# The precision term x2 (ppo.yml's heading entry): 8.755 deg on validation against 9.036 with x1, the mean of
# five seeds (docs/TRAINING.md).
Parafoil9DOF-Heading-v0:
  base: ppo
  yaw_rate_max_deg: 15.0
  # ppo.yml's heading warm start teaches a plain PPO policy the brakes; this agent commands a yaw rate
  warm_start: null
  # the independent ranges it was trained on (ppo.yml's heading entry trains on the four conditions since)
  train_on: benchmark
  # 3M (ppo.yml: 5M; about 15 min per run here, NDI's inner loop in Python): at 1.5M four of five seeds still
  # gained 5-20 per 0.3M steps; with the design every seed still gained at 3M (docs/TRAINING.md)
  n_timesteps: 3000000

# height loss and landing: ppo.yml's entries, not trained yet (docs/TRAINING.md)
Parafoil9DOF-HeightLoss-v0:
  base: ppo
  yaw_rate_max_deg: 15.0

Parafoil9DOF-LandingZone-v0:
  base: ppo
  yaw_rate_max_deg: 15.0
