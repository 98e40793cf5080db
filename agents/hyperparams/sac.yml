# SAC hyperparameters per environment (rl-zoo3 style). Keys other than n_timesteps,
# n_envs, env_kwargs, normalize, eval_freq and n_eval_episodes go to stable_baselines3.SAC.
Parafoil9DOF-Heading-v0:
  n_timesteps: 150000
  n_envs: 2
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 1.0e-3
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.98
  tau: 0.02
  train_freq: 2
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 15000
  n_eval_episodes: 8

Parafoil9DOF-HeightLoss-v0:
  n_timesteps: 150000
  n_envs: 2
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 1.0e-3
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.02
  train_freq: 2
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 15000
  n_eval_episodes: 8

Parafoil9DOF-LandingZone-v0:
  n_timesteps: 150000
  n_envs: 2
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 1.0e-3
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.02
  train_freq: 2
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 15000
  n_eval_episodes: 8
