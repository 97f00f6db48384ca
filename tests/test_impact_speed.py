"""ForwardFall-v1: the trunk's impact speed in info, and a penalty that grows with it."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from scipy.optimize import brentq

import fallenv  # noqa: F401
from fallenv.envs import ForwardFallEnv
from fallenv.envs.info import NO_IMPACT_SPEED
from fallenv.envs.paper import task as tk
from fallenv.envs.sb3 import ForwardFallSB3VecEnv
from fallenv.physics.paper.reference import reference

STIFF = {"v0": 1.5, "ground_stiffness": 25000.0, "ground_damping": 2000.0}
"""The issue's example: a constant action 0.5 arrests this fall, with a peak of 38.7 BW."""
W = fallenv.BodyParameters().weight
L1 = fallenv.BodyParameters().l1


def _play(env: gym.Env, action: float) -> tuple[float, dict, int]:
    """(return, last info, steps) of a constant action."""
    env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        _, r, te, tr, info = env.step(np.array([action], np.float32))
        total += r
        steps += 1
        if te or tr:
            return total, info, steps


@pytest.mark.parametrize(
    ("action", "kwargs", "end_of_step_error"),
    [
        (0.0, STIFF, 0.05),  # hands off: a smooth fall
        (0.3, STIFF, 0.5),  # the hands brake hard inside the last step
        (0.2, {"v0": 0.8, "ground_stiffness": 5000.0, "ground_damping": 400.0}, 0.0),
        (0.0, {"v0": 0.0}, 0.02),  # from standing: the slowest fall
    ],
)
def test_impact_speed_is_the_shoulders_speed_at_the_crossing(action, kwargs, end_of_step_error):
    """Against a DOP853 solve (rtol 1e-10) under the same torque, its crossing of
    l1 sin(phi1) = trunk_clearance found by root finding on the end time."""
    env = ForwardFallEnv(**kwargs)
    env.reset(seed=0)
    start = env.state
    while True:
        *_, te, tr, info = env.step(np.array([action], np.float32))
        if te or tr:
            break
    assert info["trunk_impact"]
    torque = action * env.config.max_torque
    clearance = env.config.trunk_clearance

    def end_state(t: float) -> np.ndarray:
        ref = reference(env.scenario, t_max=t, drive=env.config.drive(),
                        torque=lambda t, s: torque, start=start, rtol=1e-10)  # fmt: skip
        return ref.final_state

    dt = env.config.control_dt
    t_hit = brentq(lambda t: L1 * math.sin(end_state(t)[0]) - clearance,
                   info["t"] - dt, info["t"], xtol=1e-10)  # fmt: skip
    phi1, dphi1 = end_state(t_hit)[:2]
    expected = -L1 * math.cos(phi1) * dphi1
    assert info["trunk_impact_speed"] == pytest.approx(expected, abs=2e-3)
    # the speed at the step's end (what a plain read-out would give) is further off
    s = env.state
    at_end = -L1 * math.cos(s.phi1) * s.dphi1
    assert abs(at_end - expected) >= end_of_step_error


def test_no_impact_no_speed_in_every_front_end():
    env = ForwardFallEnv(**STIFF)
    _, info = env.reset(seed=0)
    assert math.isnan(info["trunk_impact_speed"]) and not info["trunk_impact"]
    _, info, _ = _play(env, 0.5)  # arrested
    assert info["arrested"] and math.isnan(info["trunk_impact_speed"])
    _, hit, _ = _play(env, 0.0)
    assert hit["trunk_impact"] and math.isfinite(hit["trunk_impact_speed"])
    assert isinstance(hit["trunk_impact_speed"], float)

    venv = gym.make_vec("ForwardFall-v1", num_envs=2, **STIFF)
    _, infos = venv.reset(seed=0)
    assert infos["trunk_impact_speed"].dtype == np.float64
    assert np.isnan(infos["trunk_impact_speed"]).all()
    for vectorization_mode in ("sync",):  # Gymnasium's own batching of the single env's info
        sync = gym.make_vec("ForwardFall-v1", 2, vectorization_mode=vectorization_mode, **STIFF)
        _, infos = sync.reset(seed=0)
        assert infos["trunk_impact_speed"].dtype == np.float64
        assert np.isnan(infos["trunk_impact_speed"]).all()

    sb3 = ForwardFallSB3VecEnv(2, seed=0, **STIFF)
    sb3.reset()
    while True:
        _, _, dones, infos = sb3.step(np.zeros((2, 1), np.float32))
        if dones.any():
            break
    speed = infos[0]["trunk_impact_speed"]
    assert speed == pytest.approx(hit["trunk_impact_speed"], rel=1e-12)


def test_the_missing_speed_is_nan_that_gymnasiums_comparison_accepts():
    """gymnasium 1.4's data_equivalence compares scalars with == and arrays with allclose, so
    no plain NaN (float, numpy scalar, 0-d or 1-element array) passes its determinism check;
    if this first assertion fails, Gymnasium accepts NaN now and NoImpactSpeed can go."""
    nan = math.nan
    for a, b in ((nan, nan), (np.float64(nan), np.float64(nan)), (np.array(nan), np.array(nan)),
                 (np.array([nan]), np.array([nan]))):  # fmt: skip
        assert not data_equivalence({"x": a}, {"x": b})
        assert not data_equivalence({"x": a}, {"x": b}, exact=True)
    other = type(NO_IMPACT_SPEED)(math.nan)
    assert data_equivalence({"x": NO_IMPACT_SPEED}, {"x": other}, exact=True)
    # and otherwise it is NaN
    assert math.isnan(NO_IMPACT_SPEED) and np.isnan(NO_IMPACT_SPEED)
    assert NO_IMPACT_SPEED != NO_IMPACT_SPEED  # the x != x idiom still finds it
    assert NO_IMPACT_SPEED != 1.0 and not NO_IMPACT_SPEED == 1.0  # noqa: SIM201
    assert math.isnan(NO_IMPACT_SPEED + 1.0) and isinstance(NO_IMPACT_SPEED, float)


@pytest.mark.parametrize("env_id", ["ForwardFall-v0", "ForwardFall-v1"])
def test_gymnasium_and_sb3_checkers_pass_with_the_nan_in_info(env_id):
    """check_env compares the infos of two seeded first steps: both hold the missing speed."""
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, **STIFF).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
        sb3_check_env(env)


def test_v1_penalty_definition():
    """impact_penalty + impact_penalty_per_speed * max(v - 0.5, 0), in body weights."""
    task = ForwardFallEnv(impact_penalty_per_speed=4.0).engine.task
    for v, expected in ((0.0, 20.0), (0.5, 20.0), (1.5, 24.0), (15.0, 78.0)):
        assert tk.impact_penalty(task, v) == pytest.approx(expected, abs=1e-12)
    v0_task = ForwardFallEnv().engine.task
    assert all(tk.impact_penalty(v0_task, v) == 20.0 for v in (0.0, 3.0, 15.0))
    env = gym.make("ForwardFall-v1", v0=1.0)
    _, info, _ = _play(env, 0.0)
    assert info["reward_impact"] == pytest.approx(
        -(20.0 + 4.0 * (info["trunk_impact_speed"] - 0.5))
    )


def test_v1_arrest_costs_less_than_letting_the_trunk_hit():
    """The issue's example: at v0 = 1.5 m/s on k = 25000, b = 2000 a constant 0.5 arrests the
    fall at 38.7 BW. Under v0 giving up (hands off, or arms thrown overhead) pays; under v1 the
    arrest is the cheapest of the three."""
    returns = {}
    for env_id in ("ForwardFall-v0", "ForwardFall-v1"):
        env = gym.make(env_id, **STIFF)
        for action in (0.5, 0.0, 1.0):
            total, info, steps = _play(env, action)
            returns[env_id, action] = total
            if action == 0.5:
                assert info["arrested"] and not info["trunk_impact"]
                assert info["peak_force_y"] / W == pytest.approx(38.7, abs=0.05)
                # an arrest's return is -peak/W minus the torque cost, nothing else
                assert total == pytest.approx(-info["peak_force_y"] / W - 1e-3 * 0.25 * steps)
            else:
                assert info["trunk_impact"] and info["peak_force_y"] == 0.0
                assert info["trunk_impact_speed"] > 13.0  # m/s: the hands never touched
    v0 = {a: returns["ForwardFall-v0", a] for a in (0.5, 0.0, 1.0)}
    v1 = {a: returns["ForwardFall-v1", a] for a in (0.5, 0.0, 1.0)}
    assert v0[0.5] < v0[0.0] and v0[0.5] < v0[1.0]  # why v1 exists
    assert v1[0.5] > v1[0.0] and v1[0.5] > v1[1.0]
    assert v1[0.5] == v0[0.5]  # an arrest costs the same in both


def test_v1_differs_from_v0_only_in_the_impact_reward():
    kw = {"v0": (0.0, 1.5), "ground_damping": (400.0, 2000.0)}
    a, b = gym.make("ForwardFall-v0", **kw), gym.make("ForwardFall-v1", **kw)
    rng = np.random.default_rng(0)
    impacts = 0
    for seed in range(4):
        oa, ia = a.reset(seed=seed)
        ob, ib = b.reset(seed=seed)
        np.testing.assert_array_equal(oa, ob)
        while True:
            action = rng.uniform(-1, 1, 1).astype(np.float32)
            oa, ra, ta, tra, ia = a.step(action)
            ob, rb, tb, trb, ib = b.step(action)
            np.testing.assert_array_equal(oa, ob)
            assert (ta, tra) == (tb, trb)
            same = {k: v for k, v in ia.items() if k != "reward_impact"}
            assert data_equivalence(same, {k: ib[k] for k in same}, exact=True)
            assert set(ia) == set(ib)
            if ia["trunk_impact"]:
                impacts += 1
                assert ia["reward_impact"] == -20.0 and ib["reward_impact"] < -20.0
                assert rb - ra == pytest.approx(ib["reward_impact"] - ia["reward_impact"])
            else:
                assert ra == rb
            if ta or tra:
                break
    assert impacts >= 1


def test_registration_and_arguments():
    spec = gym.spec("ForwardFall-v1")
    assert spec.kwargs == {"impact_penalty_per_speed": 4.0}
    assert spec.max_episode_steps == gym.spec("ForwardFall-v0").max_episode_steps
    assert gym.make("ForwardFall-v1").unwrapped.config.impact_penalty_per_speed == 4.0
    assert gym.make("ForwardFall-v0").unwrapped.config.impact_penalty_per_speed == 0.0
    assert (
        gym.make(
            "ForwardFall-v1", impact_penalty_per_speed=1.0
        ).unwrapped.engine.task.impact_penalty_per_speed
        == 1.0
    )
    with pytest.raises(ValueError, match=r"impact_penalty_per_speed must be finite and in \[0"):
        ForwardFallEnv(impact_penalty_per_speed=-1.0)


def test_making_v0_says_that_v1_exists():
    """Gymnasium's own notice once a newer version is registered (v0 itself is unchanged)."""
    with pytest.warns(DeprecationWarning, match="ForwardFall-v0 is out of date.*`v1`"):
        gym.make("ForwardFall-v0")
