algo: ppo
backend: sb3
env_id: Parafoil9DOF-Heading-v0
hyperparameters:
  batch_size: 2048
  clip_range: 0.2
  ent_coef: 0.0
  env_kwargs:
    air_data: estimated
    condition_mix:
    - {}
    - turbulence_w20: 7.7
      wind_speed:
      - 0.0
      - 5.0
    - turbulence_w20: 15.4
      wind_speed:
      - 0.0
      - 8.0
    - domain_randomization:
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
    reward_weights:
      precision: 2.0
  eval_freq: 100000
  gae_lambda: 0.95
  gamma: 0.98
  learning_rate: lin_3.0e-4
  n_envs: 64
  n_epochs: 5
  n_eval_episodes: 16
  n_steps: 128
  n_timesteps: 5000000
  normalize:
    norm_obs: true
    norm_reward: true
  policy: MlpPolicy
  policy_kwargs:
    log_std_init: -1.0
    net_arch:
    - 128
    - 128
  train_on: conditions
  warm_start:
    epochs: 10
    law: NDI + pumped turns
    rounds: 4
    steps: 1500
n_envs: 64
seed: 1
timesteps: 5000000
