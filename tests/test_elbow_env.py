"""ForwardFallElbow-v0: its arguments across each other, the reward, the elbow, the substep.

Every environment's contracts (checkers, seeding, batches, errors, pickling, rendering) are the
contract suite's (``test_contracts.py``)."""

from __future__ import annotations

import math
import re

import gymnasium as gym
import numpy as np
import pytest

import fallenv  # noqa: F401 - registers the environments
from fallenv.envs.elbow import ElbowEnvConfig, ForwardFallElbowEnv
from fallenv.envs.elbow.task import OBS_NAMES, TaskField
from fallenv.physics.elbow.contact import ContactParameters
from fallenv.physics.elbow.initial import stumble_rate
from fallenv.physics.elbow.model import VECTOR_SIZE, ElbowModelParameters, P, with_ground
from fallenv.physics.elbow.segments import ChainParameters
from fallenv.physics.elbow.trunk import TORSO_IMPACT_SPEED_LIMIT


def _raise_arms(obs: np.ndarray, elbow: float = -0.6) -> np.ndarray:
    """Shoulder flexion towards 75 deg, triceps on: a simple arrest."""
    phi2 = math.atan2(obs[3], obs[2])
    return np.array([np.clip(3.0 * (1.3 - phi2) - 0.3 * obs[6], -1, 1), elbow], np.float32)


def _episode(env, policy, seed=0, options=None):
    obs, info = env.reset(seed=seed, options=options)
    rewards, infos = [], [info]
    while True:
        obs, r, term, trunc, info = env.step(policy(obs))
        rewards.append(r)
        infos.append(info)
        if term or trunc:
            return np.array(rewards), infos


def test_spaces_and_time():
    env = gym.make("ForwardFallElbow-v0", control_dt=0.02, physics_dt=0.002)
    assert env.action_space == gym.spaces.Box(-1, 1, (2,), np.float32)
    assert env.observation_space.shape == (len(OBS_NAMES),)
    assert env.unwrapped.metadata["render_fps"] == 50
    assert env.unwrapped.dt == 0.02


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [  # across arguments (each argument's own range: the contract suite)
        ({"body": "paper", "body_mass": 70}, "body_mass"),
        ({"body": "paper", "body_height": 1.7}, "body_height"),
        ({"contact": "paper", "surface": "padded"}, "surface"),
        ({"delay": 0.15, "control_dt": 0.004, "physics_dt": 0.002}, "delay"),
        ({"physics_dt": 0.003}, "control_dt"),
    ],
)
def test_bad_arguments_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=re.escape(name)):
        ForwardFallElbowEnv(**kwargs)


def test_episode_return_is_minus_peak_over_weight_plus_the_other_terms():
    env = ForwardFallElbowEnv()
    rewards, infos = _episode(env, _raise_arms)
    last = infos[-1]
    assert last["arrested"] and not last["trunk_impact"]
    weight = env.model.chain.weight
    peak_terms = sum(i["reward_peak"] for i in infos[1:])
    assert peak_terms == pytest.approx(-last["peak_force_y"] / weight, rel=1e-12)
    effort = sum(i["reward_effort"] for i in infos[1:])
    assert rewards.sum() == pytest.approx(peak_terms + effort, rel=1e-12)
    assert last["peak_body_weights"] == pytest.approx(last["peak_force_y"] / weight)
    assert last["peak_force_y_per_hand"] == last["peak_force_y"] / 2


def test_trunk_penalty_grows_with_the_impact_speed():
    penalties = {}
    for v0 in (0.0, 1.0):
        env = ForwardFallElbowEnv(v0=v0)
        _, infos = _episode(env, lambda o: np.zeros(2, np.float32))
        last = infos[-1]
        assert last["trunk_impact"] and last["failed_arrest"]
        speed = last["trunk_impact_speed"]
        assert speed > TORSO_IMPACT_SPEED_LIMIT
        impacts = [i["reward_impact"] for i in infos if i["reward_impact"] != 0.0]
        assert impacts == [pytest.approx(-20.0 * speed / TORSO_IMPACT_SPEED_LIMIT)]
        penalties[v0] = (speed, impacts[0])
    assert penalties[1.0][0] > penalties[0.0][0] and penalties[1.0][1] < penalties[0.0][1]


def test_events_are_inf_before_they_happen_and_then_consistent():
    env = ForwardFallElbowEnv()
    _, info = env.reset(seed=0)
    for key in ("touchdown_time", "peak_time", "trunk_impact_time"):
        assert info[key] == math.inf
    assert not info["trunk_impact"] and math.isnan(info["trunk_impact_speed"])
    _, infos = _episode(env, _raise_arms)
    last = infos[-1]
    assert 0 < last["touchdown_time"] <= last["peak_time"] <= last["t"]


def test_locked_elbow_ignores_the_elbow_action_and_stays_straight():
    runs = []
    for elbow in (-1.0, 1.0):
        env = ForwardFallElbowEnv(elbow_locked=True)
        _, infos = _episode(env, lambda o, e=elbow: _raise_arms(o, e))
        runs.append(infos)
        assert all(i["phi3"] == 0.0 for i in infos)
    assert [i["peak_force_y"] for i in runs[0]] == [i["peak_force_y"] for i in runs[1]]


def test_the_elbow_bends_under_load_without_triceps():
    env = ForwardFallElbowEnv()
    _, infos = _episode(env, lambda o: _raise_arms(o, 0.0))
    assert max(i["phi3"] for i in infos) > math.radians(90)


def test_patched_ground_equals_a_model_built_on_it():
    p = ElbowModelParameters(chain=ChainParameters.de_leva("female"))
    k, b = 12345.0, 678.0
    built = ElbowModelParameters(
        chain=p.chain, hand=ContactParameters(k=k, c=b / p.chain.weight)
    ).vector()
    patched = with_ground(p.vector(), k, b)
    ground = [P.GROUND_KX, P.GROUND_KY, P.GROUND_BX, P.GROUND_BY]
    rest = [i for i in range(VECTOR_SIZE) if i not in ground]  # the built one lacks the ground
    np.testing.assert_array_equal(patched[rest], built[rest])
    np.testing.assert_array_equal(patched[ground], [k, k, b, b])
    assert patched[P.HAND_K] == k and patched[P.HAND_C] == b / p.chain.weight


def test_reset_options_and_ranges():
    env = ForwardFallElbowEnv(v0=(0.0, 1.5), ground_stiffness=(5000, 25000))
    seen = set()
    for seed in range(5):
        env.reset(seed=seed)
        s = env.scenario
        assert 0.0 <= s.v0 <= 1.5 and 5000 <= s.ground_stiffness <= 25000
        seen.add(round(s.v0, 6))
    assert len(seen) == 5
    env.reset(seed=0, options={"v0": 0.7, "ground_damping": 900})
    assert env.scenario.v0 == 0.7 and env.scenario.ground_damping == 900
    row = env.row
    expected = stumble_rate(env.unwrapped.model, 0.7)
    assert row[TaskField.DPHI1] == pytest.approx(expected)
    with pytest.raises(ValueError, match="lam"):
        env.reset(seed=0, options={"lam": 3.0})
    with pytest.raises(ValueError, match="v0"):
        env.reset(seed=0, options={"v0": 9.0})


def test_same_seed_same_episode_and_default_ground():
    cfg = ElbowEnvConfig.from_kwargs()
    model = cfg.model()
    k, b = cfg.default_ground(model)
    assert k == model.hand.k and b == pytest.approx(model.hand.c * model.chain.weight)
    a, b_ = ForwardFallElbowEnv(v0=(0, 1)), ForwardFallElbowEnv(v0=(0, 1))
    ra, _ = _episode(a, _raise_arms, seed=3)
    rb, _ = _episode(b_, _raise_arms, seed=3)
    np.testing.assert_array_equal(ra, rb)


def test_render_draws_three_links_and_the_trunk_contact():
    pytest.importorskip("pygame")
    env = ForwardFallElbowEnv(render_mode="rgb_array", width=300, height=200)
    env.reset(seed=0)
    frame = env.frame()
    assert len(frame.joints) == 3  # shoulder, elbow, hand
    (sx, sy), (ex, ey), (hx, hy) = frame.joints
    chain = env.model.chain
    assert math.hypot(ex - sx, ey - sy) == pytest.approx(chain.l2)
    assert math.hypot(hx - ex, hy - ey) == pytest.approx(chain.l3)
    first = env.render()
    assert first.shape == (200, 300, 3) and first.dtype == np.uint8
    _, infos = _episode(env, lambda o: np.zeros(2, np.float32))
    assert infos[-1]["trunk_impact"] and env.frame().trunk_contact is not None
    assert not np.array_equal(env.render(), first)
    venv = gym.make_vec("ForwardFallElbow-v0", num_envs=2, render_mode="rgb_array")
    venv.reset(seed=0)
    frames = venv.render()
    assert len(frames) == 2 and frames[0].shape == (400, 600, 3)
    venv.close()


@pytest.mark.parametrize("v0", [0.0, 1.0])
@pytest.mark.parametrize("policy", ["arrest", "random"])
def test_default_substep_converged_against_a_step_eight_times_finer(v0, policy):
    """The default 2 ms substep (the guard splits stiff phases, events are located) gives the
    peak hand force and the trunk's impact speed of 0.25 ms substeps."""
    results = []
    for physics_dt in (ElbowEnvConfig().physics_dt, ElbowEnvConfig().physics_dt / 8):
        env = ForwardFallElbowEnv(v0=v0, physics_dt=physics_dt)
        rng = np.random.default_rng(0)
        act = _raise_arms if policy == "arrest" else (lambda o, rng=rng: rng.uniform(-1, 1, 2))
        _, infos = _episode(env, act)
        results.append(infos[-1])
    coarse, fine = results
    assert coarse["arrested"] == fine["arrested"] and coarse["t"] == pytest.approx(fine["t"])
    assert coarse["peak_force_y"] == pytest.approx(fine["peak_force_y"], rel=5e-3, abs=1.0)
    assert coarse["trunk_impact"] == fine["trunk_impact"]
    if fine["trunk_impact"]:
        assert coarse["trunk_impact_speed"] == pytest.approx(fine["trunk_impact_speed"], rel=1e-3)


@pytest.mark.parametrize("delay", [0.0227, 0.0531])
def test_a_delay_off_the_substep_grid_is_converged_at_the_default_substep(delay):
    """Delayed commands act at their own time, not the next substep's: the stiff arm's
    co-contraction, delayed by a time no whole number of 2-ms substeps, lands as at 0.25 ms
    (rounded to the substep the peak was 9 % off, issue 20)."""
    from agents.strategies import stiff_arm

    results = []
    for physics_dt in (ElbowEnvConfig().physics_dt, ElbowEnvConfig().physics_dt / 8):
        env = ForwardFallElbowEnv(
            strength="young_female", surface="padded", v0=1.0, delay=delay,
            physics_dt=physics_dt, actuation="excitations",
        )  # fmt: skip
        agent = stiff_arm()
        obs, _ = env.reset(seed=0)
        agent.reset(env)
        done = False
        while not done:
            obs, _, terminated, truncated, info = env.step(agent.act(obs))
            done = terminated or truncated
        results.append(info)
    coarse, fine = results
    assert coarse["peak_force_y"] == pytest.approx(fine["peak_force_y"], rel=5e-3)
    assert coarse["trunk_impact_speed"] == pytest.approx(fine["trunk_impact_speed"], rel=1e-3)


def test_drawn_starts_and_surfaces_replay_and_use_their_own_model():
    """start and surface tuples are drawn per reset and recorded in the scenario; a surface's
    default ground is its own; replaying a scenario's options gives the same episode."""
    env = gym.make("ForwardFallElbow-v0", start=("release", "kneeling"),
                   surface=("rigid", "padded"), v0=(0.0, 1.0))  # fmt: skip
    u = env.unwrapped
    seen, heights = set(), {}
    for seed in range(16):
        env.reset(seed=seed)
        s = u.scenario
        seen.add((s.start, s.surface))
        k, b = u.config.default_ground(u.model)
        assert (s.ground_stiffness, s.ground_damping) == (k, b)
        phi1 = u.row[TaskField.PHI1]
        heights[s.start] = u.model.chain.l1 * math.sin(phi1)
    assert len(seen) == 4
    assert heights["kneeling"] == pytest.approx(1.025, abs=0.01)  # DeGoede's 1-m shoulders
    assert heights["release"] > 1.3
    env.reset(seed=5)
    options = u.scenario.options()
    first = [env.step(np.array([0.3, -0.2], np.float32))[4]["phi1"] for _ in range(30)]
    other = gym.make(
        "ForwardFallElbow-v0", start=("release", "kneeling"), surface=("rigid", "padded")
    )
    other.reset(seed=99, options=options)
    again = [other.step(np.array([0.3, -0.2], np.float32))[4]["phi1"] for _ in range(30)]
    assert first == again


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"body": "paper", "start": "kneeling"}, "start"),
     ({"start": ("release", "sitting")}, "start"),
     ({"contact": "paper", "surface": ("rigid", "padded")}, "surface")],
)  # fmt: skip
def test_start_and_surface_errors_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        gym.make("ForwardFallElbow-v0", **kwargs)


def test_unarrested_penalty_is_charged_once_at_t_max_without_an_arrest():
    """A fall still going at t_max (0.3 s: the hands have not landed) pays unarrested_penalty
    on its last step, in reward_impact, and nowhere else."""
    env = ForwardFallElbowEnv(t_max=0.3, unarrested_penalty=5.0)
    env.reset(seed=0)
    impacts, truncated = [], False
    while not truncated:
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        assert not terminated
        impacts.append(info["reward_impact"])
    assert impacts[-1] == -5.0 and all(x == 0.0 for x in impacts[:-1])


def test_unarrested_penalty_is_charged_once_at_a_failed_arrest():
    """A fall that lands on the trunk faster than 0.5 m/s pays unarrested_penalty on top of the
    impact term, on the step it fails; a fall that does not fail pays it nowhere."""
    rewards = {}
    for penalty in (0.0, 5.0):
        env = ForwardFallElbowEnv(unarrested_penalty=penalty)
        env.reset(seed=0)
        impacts, terminated, truncated = [], False, False
        while not (terminated or truncated):
            _, _, terminated, truncated, info = env.step(np.full(2, -1.0, np.float32))
            impacts.append(info["reward_impact"])
        assert info["failed_arrest"] and terminated
        rewards[penalty] = impacts
    plain, charged = rewards[0.0], rewards[5.0]
    assert plain[-1] < 0.0 and charged[-1] == pytest.approx(plain[-1] - 5.0)
    assert charged[:-1] == plain[:-1]
