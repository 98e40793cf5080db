algo: sac
backend: sbx
env_id: Parafoil9DOF-LandingZone-v0
hyperparameters:
  action_rate_penalty: 0
  actor_smoothness: null
  batch_size: 256
  buffer_size: 1000000
  env_kwargs:
    air_data: estimated
    domain_randomization:
      drag_scale:
      - 0.95
      - 1.1
      lift_scale:
      - 0.95
      - 1.05
      payload_mass:
      - 110.0
      - 160.0
      rigging_deg:
      - 8.0
      - 10.0
    frame_skip: 5
    turbulence_w20:
    - 0.0
    - 15.4
    wind_speed:
    - 0.0
    - 8.0
  eval_freq: 40000
  gamma: 0.99
  gradient_steps: 4
  learning_rate: 0.001
  learning_starts: 10000
  n_envs: 16
  n_eval_episodes: 16
  n_steps: 3
  n_timesteps: 2000000
  normalize:
    norm_obs: true
    norm_reward: false
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
    - 128
    - 128
  target_entropy: auto
  tau: 0.01
  train_freq: 1
  train_on: benchmark
n_envs: 16
seed: 0
timesteps: 2000000
