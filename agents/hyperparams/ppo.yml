# PPO hyperparameters per environment (rl-zoo3 style). Keys other than the run's own
# (agents/training.py:RUN_KEYS: n_timesteps, n_envs, env_kwargs, normalize, eval_freq, n_eval_episodes,
# train_on, residual_scale, yaw_rate_max_deg, features, action_rate_penalty, exploration_noise, warm_start) go to
# stable_baselines3.PPO.
# train_on: one agent for all benchmark conditions: `benchmark` draws the wind, turbulence and plant each from its
# range (agents/evaluation.py:TRAINING_MIX), `conditions` one of the four conditions per episode.
# 64 envs x 128 steps per rollout, 5 epochs of 4 minibatches of 2048: 17-22k env-steps/s on one core
# (benchmarks/training_speed.py; the former 16 x 256, 10 epochs of 256: 5.9k). Budgets from the
# learning curves (docs/TRAINING.md).
Parafoil9DOF-Heading-v0: &defaults
  # 128 x 128, the learning rate falling linearly to 0, the 'precision' term and 5M steps: 6.8-7.4 deg
  # against 9.4-10.4 (64 x 64, constant rate, 1.5M) on validation, seed 0, at 3M; 5M better than 3M on
  # three seeds; the precision term x2 (default 0): 6.969 deg on validation against 7.108 with x1 and 7.385
  # with x4, the mean of five seeds (10 epochs and twice the learning rate were tried and not adopted;
  # docs/TRAINING.md)
  n_timesteps: 5000000
  n_envs: 64
  policy: MlpPolicy
  # heading: the benchmark's four conditions, one per episode (train_on: conditions; the other tasks keep the
  # independent ranges, train_on: benchmark): 6.839 deg on validation against 6.969, the mean of five seeds
  # (docs/TRAINING.md)
  train_on: conditions
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 128
  batch_size: 2048
  n_epochs: 5
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: lin_3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [128, 128], log_std_init: -1.0}
  # heading: the air data relative to the sensors' estimate of the steady wind (air_data: estimated, the
  # references' own; the default reads the environment's steady wind): 7.11 deg on validation against 7.19,
  # the mean of five seeds (docs/TRAINING.md)
  env_kwargs: {frame_skip: 5, reward_weights: {precision: 2.0}, air_data: estimated}
  eval_freq: 100000
  n_eval_episodes: 16
  # heading: warm-started on the analytic law NDI + pumped turns (agents/warm_start.py: behaviour cloning with
  # DAgger, 384k env steps before PPO's 5M): 5.443 deg on validation against 6.839, the mean of five seeds; the
  # law itself scores 5.194 and the warm start alone 5.35, so the gain is the law's, not PPO's (docs/TRAINING.md)
  warm_start: {law: NDI + pumped turns, rounds: 4, steps: 1500, epochs: 10}

Parafoil9DOF-HeightLoss-v0:
  <<: *defaults
  train_on: benchmark
  warm_start: null        # heading's law is heading's (a warm start here not tried)
  # the former defaults (heading's changes not tried here: 64 x 64, the learning rate constant)
  learning_rate: 3.0e-4
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  # at 2M no seed was flat (the three that looked flat rose again later); at 4M four of five were flat
  # from about 2.8M, seed 1 still rose; 6M (docs/TRAINING.md)
  n_timesteps: 6000000
  gamma: 0.99
  # the 'outside' term x5 (default 1): better on validation scenarios in every condition but
  # wind+turbulence (a tie); the air data relative to the sensors' wind estimate, as heading and landing:
  # 88.95 s on validation against 88.08 (the steady wind's, which no sensor gives), within the 1 s fixed
  # before the runs were scored (docs/TRAINING.md)
  env_kwargs: {frame_skip: 5, reward_weights: {outside: 5.0}, air_data: estimated}

Parafoil9DOF-LandingZone-v0:
  <<: *defaults
  train_on: benchmark
  warm_start: null        # heading's law is heading's
  # 128 x 128 as heading: final models 51.0-59.6 m on validation (mean over the conditions) against
  # 55.8-62.6 m with 64 x 64, every seed better (docs/TRAINING.md); the learning rate constant
  learning_rate: 3.0e-4
  # at 4M steps two of five seeds still rose; 8M for every seed (docs/TRAINING.md)
  n_timesteps: 8000000
  gamma: 0.99
  # the target as seen from the predicted touchdown point (agents/features.py) and the glide
  # term x1 (default 0): no failed seed at 8M, 56-63 m on validation (docs/TRAINING.md)
  features: [touchdown]
  # the air data relative to the sensors' wind estimate, as heading: 53.2 m on validation against 53.6
  # (the steady wind's, which no sensor gives), each seed's checkpoint chosen on validation (docs/TRAINING.md)
  env_kwargs: {frame_skip: 5, reward_weights: {glide: 1.0}, air_data: estimated}
