# SAC hyperparameters per environment (rl-zoo3 style). Keys other than the run's own
# (agents/training.py:RUN_KEYS: n_timesteps, n_envs, env_kwargs, normalize, eval_freq, n_eval_episodes,
# train_on, residual_scale, features, action_rate_penalty, actor_smoothness) go to stable_baselines3.SAC (or
# sbx.SAC).
# 16 envs, 4 gradient steps per vector step (one per 4 transitions), 3-step returns, 128 x 128,
# learning rate 1e-3 (heading: falling linearly from 1e-3 to 0); the final runs train with `--backend sbx`
# (benchmarks/training_speed.py, docs/TRAINING.md). Tried (heading, seed 0): one gradient step per 8
# transitions without n-step returns (plateau near -400, 3-step returns near -290), 5-step returns,
# 256 x 256 at 3e-4 with tau 0.005, 8 envs.
Parafoil9DOF-Heading-v0: &defaults
  # heading: at 0.5M the seeds' mean still rose; at 1M two seeds still gained 5-15 per 0.2M; at 1.5M with
  # the settings below four seeds still gain 4-16 per 0.2M over the last 0.4M (docs/TRAINING.md)
  n_timesteps: 1500000
  n_envs: 16
  policy: MlpPolicy
  train_on: benchmark
  # heading: PPO heading's 'precision' term x1 and the learning rate falling linearly to 0 (the other tasks
  # keep the constant rate): 8.37-9.55 deg on validation against 8.85-11.55, every seed better; the
  # benchmark's IQM 8.28 / 8.38 / 9.2 / 8.77 against 9.26 / 9.44 / 10.5 / 10.2 (docs/TRAINING.md); the air
  # data relative to the sensors' wind estimate (air_data: estimated) scored 8.467 deg on validation against
  # 8.214, the mean of five seeds, so heading keeps the default (docs/TRAINING.md)
  env_kwargs: {frame_skip: 5, reward_weights: {precision: 1.0}}
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: lin_1.0e-3
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 4
  n_steps: 3
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 40000
  n_eval_episodes: 16
  # heading only (0 below: off): the deterministic policy chattered between brake commands; 0.2 scores
  # 10-10.5 deg in nominal on two seeds against 11.5-13.2 without (docs/TRAINING.md)
  action_rate_penalty: 0.2
  # heading only ('auto' = -2 below): a target entropy of -4 (SB3's default -dim(action) = -2), a less
  # noisy policy in training: 7.15-9.19 deg on validation against 8.37-9.55 (docs/TRAINING.md)
  target_entropy: -4.0
  # heading only (null below: off): CAPS' spatial smoothness term on the actor (agents/smoothness.py),
  # against the dither: 7.82-8.99 deg on validation against 7.15-9.19 (four seeds better, 8.21 against 8.43 on
  # average), brake travel 14-39 per nominal episode against 91-134; weight 10 smoother and worse (docs/TRAINING.md)
  actor_smoothness: {weight: 3.0, noise: 0.05}

Parafoil9DOF-HeightLoss-v0:
  <<: *defaults
  # the air data relative to the sensors' wind estimate (air_data: estimated, as PPO; the default reads the
  # environment's steady wind): 90.97 s on validation against 92.87, the mean of five seeds (docs/TRAINING.md)
  env_kwargs: {frame_skip: 5, air_data: estimated}
  learning_rate: 1.0e-3
  target_entropy: auto
  n_timesteps: 600000
  gamma: 0.99
  action_rate_penalty: 0
  actor_smoothness: null

Parafoil9DOF-LandingZone-v0:
  <<: *defaults
  # the air data relative to the sensors' wind estimate (air_data: estimated): 47.15 m on validation against
  # 48.6, the mean of five seeds (docs/TRAINING.md)
  env_kwargs: {frame_skip: 5, air_data: estimated}
  learning_rate: 1.0e-3
  target_entropy: auto
  # at 0.6M every seed still rose, at 1.2M they gained 1-6 per 0.2M; at 2M every seed is flat from about
  # 1.2M and the benchmark's misses fell by about a quarter from 1.2M (docs/TRAINING.md)
  n_timesteps: 2000000
  gamma: 0.99
  action_rate_penalty: 0
  actor_smoothness: null
