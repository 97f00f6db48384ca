# PPO on the envelope of falls (issue 11): v0 up to 1.5 m/s, Fig. 9's grounds, both equations and
# both adhesions drawn per episode, ForwardFall-v1's reward (impact_penalty_per_speed), and the
# last 4 observations. The same layout as configs/ppo.yaml (the default config, paper-like
# ground). Read by train/ppo.py (every value type- and range-checked on load) and,
# as it is, by rl-baselines3-zoo:
#   python -m rl_zoo3.train --algo ppo --env ForwardFall-v0 --gym-packages fallenv \
#       --conf-file configs/envelope.yaml
# (keyed ForwardFall-v0 like configs/ppo.yaml: impact_penalty_per_speed = 4 is v1's reward, the
# only difference between the two ids).
# Write floats as 3.0e-4, not 3e-4: YAML reads that as a string.

# rl-zoo3's section: only keys rl-zoo3 knows, the rest go to stable_baselines3.PPO.
ForwardFall-v0:
  n_timesteps: 10000000      # environment steps (all envs together)
  n_envs: 32                 # parallel simulations (train/ppo.py: one batched SB3 VecEnv)
  policy: MlpPolicy
  normalize: true            # VecNormalize on observations and rewards (stats saved beside the model)
  frame_stack: 4             # the last 4 observations (SB3's VecFrameStack outside VecNormalize)
  # training distribution: the envelope of train/evaluate.py --envelope (README)
  env_kwargs:
    mode: action
    v0: [0.0, 1.5]                        # m/s, uniform (walking speed is about 1.3 m/s)
    ground_stiffness: [5000.0, 25000.0]   # N/m, uniform (Fig. 9's range)
    ground_damping: [400.0, 2000.0]       # N s/m, uniform (Fig. 9's range)
    dynamics: [paper, consistent]         # one drawn per episode
    adhesive: [true, false]               # one drawn per episode
    impact_penalty_per_speed: 4.0         # BW per m/s of trunk impact speed: ForwardFall-v1's reward
    max_torque: 150.0                     # N m, both arms
  n_steps: 256
  batch_size: 1024
  n_epochs: 10                # as the README's envelope runs were trained
  learning_rate: lin_1.0e-3   # rl-zoo3 style: 1e-3 decaying linearly to 0 over n_timesteps
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 4
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -2.0

# This project's own settings: rl-zoo3 ignores this section (it would pass these to PPO).
fallenv:
  torch_threads: 1           # 1 vs torch default 2: same speed here (see train/ppo.py)
  eval_freq: 100000          # steps between evaluations on the separate eval envs
  n_eval_episodes: 48
  checkpoint_freq: 500000    # steps between checkpoints (model + VecNormalize)
