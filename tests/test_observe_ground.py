"""``observe_ground`` and ``ground_noise``: the episode's ground at the end of the observation,
as it is or with a per-episode error, on every environment and front end."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fallenv  # noqa: F401
from fallenv.envs.sb3 import sb3_vec_env

DRAWN = {
    "ForwardFall-v0": {"ground_stiffness": (12000.0, 20000.0), "adhesive": (True, False)},
    "ForwardFall-v1": {"ground_damping": (800.0, 1200.0)},
    "ForwardFallElbow-v0": {"surface": ("rigid", "padded"), "v0": (0.0, 1.0)},
}


def _exact(env) -> np.ndarray:
    s = env.unwrapped.scenario
    flag = float(s.adhesive) if hasattr(s, "adhesive") else float(s.surface == "padded")
    return np.array([s.ground_stiffness / 16000.0, s.ground_damping / 1000.0, flag], np.float32)


@pytest.mark.parametrize("env_id", sorted(DRAWN))
def test_the_ground_as_it_is_ends_the_observation_for_the_episode(env_id):
    plain = gym.make(env_id, **DRAWN[env_id])
    env = gym.make(env_id, observe_ground=True, **DRAWN[env_id])
    n = plain.observation_space.shape[0]
    assert env.observation_space.shape == (n + 3,)
    for seed in range(6):
        obs, _ = env.reset(seed=seed)
        base, _ = plain.reset(seed=seed)
        assert np.array_equal(obs[:n], base)  # the model's part and the draws are unchanged
        assert env.unwrapped.scenario == plain.unwrapped.scenario
        np.testing.assert_allclose(obs[n:], _exact(env), rtol=1e-6)
        for _ in range(5):
            obs, *_ = env.step(env.action_space.sample())
            assert env.observation_space.contains(obs)
            np.testing.assert_allclose(obs[n:], _exact(env), rtol=1e-6)


@pytest.mark.parametrize("env_id", ["ForwardFall-v0", "ForwardFallElbow-v0"])
def test_ground_noise_errs_once_per_episode_in_k_and_b(env_id):
    exact_env = gym.make(env_id, observe_ground=True, **DRAWN[env_id])
    env = gym.make(env_id, observe_ground=True, ground_noise=0.2, **DRAWN[env_id])
    n = exact_env.observation_space.shape[0] - 3
    ratios = []
    for seed in range(300):
        obs, _ = env.reset(seed=seed)
        exact_env.reset(seed=seed)
        assert env.unwrapped.scenario.options() == exact_env.unwrapped.scenario.options()
        truth = _exact(exact_env)
        assert obs[n + 2] == truth[2]  # the flag is seen as it is
        ratios.append(obs[n : n + 2] / truth[:2])
        again, *_ = env.step(env.action_space.sample())
        assert np.array_equal(again[n:], obs[n:])  # one error for the whole episode
    err = np.array(ratios) - 1.0
    assert np.all(np.abs(err.mean(axis=0)) < 0.04)  # 3 standard errors of 0.2 / sqrt(300)
    assert np.all(np.abs(err.std(axis=0) - 0.2) < 0.03)
    assert np.corrcoef(err.T)[0, 1] < 0.2  # k and b err independently
    first, _ = env.reset(seed=7)
    second, _ = env.reset(seed=7)
    assert np.array_equal(first, second)  # seeded


@pytest.mark.parametrize("env_id", ["ForwardFall-v0", "ForwardFallElbow-v0"])
def test_the_batches_see_what_single_environments_see(env_id):
    kwargs = {"observe_ground": True, "ground_noise": 0.1, **DRAWN[env_id]}
    single = gym.make(env_id, **kwargs)
    vec = gym.make_vec(env_id, num_envs=3, **kwargs)
    sb3 = sb3_vec_env(env_id)(3, seed=0, **kwargs)
    obs, _ = vec.reset(seed=[0, 1, 2])
    sb3_obs = sb3.reset()
    for i in range(3):
        one, _ = single.reset(seed=i)
        assert np.array_equal(obs[i], one)
        assert np.array_equal(sb3_obs[i], one)  # SB3: environment i seeded seed + i


def test_bad_values_are_refused_by_name():
    with pytest.raises(ValueError, match="ground_noise"):
        gym.make("ForwardFall-v0", observe_ground=True, ground_noise=-0.1)
    with pytest.raises(ValueError, match="ground_noise"):
        gym.make("ForwardFallElbow-v0", ground_noise=1.5)
    with pytest.raises(ValueError, match="observe_ground"):
        gym.make("ForwardFall-v0", observe_ground="yes")


def test_the_docstring_lists_the_ground_observations():
    doc = gym.make("ForwardFallElbow-v0").unwrapped.__doc__
    assert "observe_ground=True" in doc and "| surface_padded |" in doc
