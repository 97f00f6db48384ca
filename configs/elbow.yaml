# PPO on ForwardFallElbow-v0, the elbow model: `python train/ppo.py --config configs/elbow.yaml`.
# rl-baselines3-zoo's layout, as configs/ppo.yaml (rl-zoo3 reads it with --conf-file).
# One policy per strength preset (README, "The elbow model: learning against the strategies
# people use"): strength=young_female / older_female as an override
#   python train/ppo.py --config configs/elbow.yaml env_kwargs.strength=older_female
# Write floats as 3.0e-4, not 3e-4: YAML reads that as a string.

ForwardFallElbow-v0:
  n_timesteps: 10000000      # environment steps (all envs together)
  n_envs: 32
  policy: MlpPolicy
  normalize: true
  # training distribution: the elbow envelope (README)
  env_kwargs:
    actuation: excitations            # four excitations: the policy may co-contract
    strength: young_male              # one policy per preset
    start: [release, kneeling]        # standing release, DeGoede's kneeling start
    surface: [rigid, padded]
    v0: [0.0, 1.0]                    # m/s, uniform: from a release to a 1-m/s stumble
    reaction_time: 0.1                # s, no excitation before it (the strategies wait as long)
    unarrested_penalty: 20.0          # body weights once if not arrested (failed, or t_max)
  n_steps: 512
  batch_size: 2048
  n_epochs: 5
  learning_rate: lin_1.0e-3
  gamma: 0.998               # the 2-ms control period: a horizon of 0.5 s of the fall
  gae_lambda: 0.98
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 4
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0

fallenv:
  torch_threads: 1
  eval_freq: 500000
  n_eval_episodes: 48
  checkpoint_freq: 1000000
