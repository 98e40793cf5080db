# Residual PPO on each task's analytic reference (agents/hybrid.py): the agent's action times
# residual_scale is added to the reference's; the observation gains the reference's action.
# Otherwise the settings of ppo.yml, with a smaller initial exploration (log_std_init -1.5).
Parafoil9DOF-Heading-v0: &defaults
  n_timesteps: 500000
  n_envs: 64
  policy: MlpPolicy
  train_on: benchmark
  residual_scale: 0.3
  # the air data relative to the sensors' wind estimate (air_data: estimated, as plain PPO; the default
  # reads the environment's steady wind), here and in height loss and landing, which inherit it: 6.94 deg on
  # validation against 7.08, the mean of five seeds (docs/TRAINING.md)
  env_kwargs: {frame_skip: 5, air_data: estimated}
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 128
  batch_size: 2048
  n_epochs: 5
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.5}
  eval_freq: 100000
  n_eval_episodes: 16

Parafoil9DOF-HeightLoss-v0:
  <<: *defaults
  gamma: 0.99
  # the inherited air data: 85.58 s on validation against 85.08, within the 1 % fixed before the runs
  # were scored (docs/TRAINING.md)

Parafoil9DOF-LandingZone-v0:
  <<: *defaults
  gamma: 0.99
  # the inherited air data: 41.02 m on validation against 40.76, within the 1 % fixed before the runs
  # were scored (docs/TRAINING.md)
