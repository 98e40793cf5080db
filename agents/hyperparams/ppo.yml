# PPO hyperparameters per environment (rl-zoo3 style). Keys other than n_timesteps,
# n_envs, env_kwargs, normalize, eval_freq and n_eval_episodes go to stable_baselines3.PPO.
Parafoil9DOF-Heading-v0:
  n_timesteps: 1000000
  n_envs: 16
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  eval_freq: 50000
  n_eval_episodes: 8

Parafoil9DOF-HeightLoss-v0:
  n_timesteps: 1000000
  n_envs: 16
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  eval_freq: 50000
  n_eval_episodes: 8

Parafoil9DOF-LandingZone-v0:
  n_timesteps: 1000000
  n_envs: 16
  policy: MlpPolicy
  env_kwargs: {frame_skip: 5}
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  eval_freq: 50000
  n_eval_episodes: 8
