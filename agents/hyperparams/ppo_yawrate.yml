# PPO as the outer loop of NDI (agents/hybrid.py): the agent commands the symmetric brake and a yaw
# rate, its second action times yaw_rate_max_deg (deg/s; the canopy's steady yaw rate at full asymmetric
# brake is 15.2 deg/s, docs/BIFURCATION.md, and NDI (best) caps its command at 15), and NDI's inner loop gives the
# asymmetric brake. Otherwise the settings of ppo.yml, its rewards and features included.
Parafoil9DOF-Heading-v0: &defaults
  # at 1.5M four of five seeds still gained 5-20 per 0.3M steps (docs/TRAINING.md)
  n_timesteps: 3000000
  n_envs: 64
  policy: MlpPolicy
  train_on: benchmark
  yaw_rate_max_deg: 15.0
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 128
  batch_size: 2048
  n_epochs: 5
  gamma: 0.98
  gae_lambda: 0.95
  # ppo.yml's heading design (128 x 128, the rate falling linearly to 0, the 'precision' term x1): 8.4
  # deg against 10.05 (64 x 64, constant rate, no precision term) on validation, seed 0 (docs/TRAINING.md)
  learning_rate: lin_3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], log_std_init: -1.0}
  env_kwargs: {frame_skip: 5, reward_weights: {precision: 1.0}}
  eval_freq: 100000
  n_eval_episodes: 16

# height loss and landing: ppo.yml's settings, not trained yet (docs/TRAINING.md)
Parafoil9DOF-HeightLoss-v0:
  <<: *defaults
  learning_rate: 3.0e-4
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  n_timesteps: 6000000
  gamma: 0.99
  env_kwargs: {frame_skip: 5, reward_weights: {outside: 5.0}}

Parafoil9DOF-LandingZone-v0:
  <<: *defaults
  learning_rate: 3.0e-4
  policy_kwargs: {net_arch: [128, 128], log_std_init: -1.0}
  n_timesteps: 8000000
  gamma: 0.99
  features: [touchdown]
  env_kwargs: {frame_skip: 5, reward_weights: {glide: 1.0}}
