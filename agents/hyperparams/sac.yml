# SAC hyperparameters per environment (rl-zoo3 style). Tried first (heading, seed 0): n_envs 2,
# learning_rate 1e-3, tau 0.02, train_freq 2 (one gradient step per 4 transitions): best eval return
# -378 after 150k steps, 451 s; replaced by one gradient step per transition at 3e-4.
# Keys other than n_timesteps,
# n_envs, env_kwargs, normalize, eval_freq and n_eval_episodes go to stable_baselines3.SAC.
Parafoil9DOF-Heading-v0:
  n_timesteps: 80000
  n_envs: 1
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 3.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  n_eval_episodes: 8

Parafoil9DOF-HeightLoss-v0:
  n_timesteps: 80000
  n_envs: 1
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 3.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  n_eval_episodes: 8

Parafoil9DOF-LandingZone-v0:
  n_timesteps: 80000
  n_envs: 1
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 3.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  n_eval_episodes: 8
