"""ForwardFallElbow-v0's actuation and its agents: the documented strategies and the paper's
profile played through the environment, against the same laws integrated by
``fallenv.validate`` (its own loop over ``advance``, no environment)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import agents
import fallenv  # noqa: F401
from fallenv import validate
from fallenv.envs.elbow import ForwardFallElbowEnv
from fallenv.physics.elbow.strategies import STRATEGIES

EXCITATIONS = {"actuation": "excitations"}
"""The environment the co-contracting agents play."""


def _play(env, policy=None, actions=None, seed=0):
    """Infos of one episode under a policy, or a fixed list of actions (then cycled)."""
    obs, info = env.reset(seed=seed)
    if policy is not None:
        policy.reset(env.unwrapped)
    infos, rewards, i = [info], [], 0
    while True:
        a = policy.act(obs) if policy is not None else actions[i % len(actions)]
        assert a.shape == env.action_space.shape and np.all(np.abs(a) <= 1.0)
        obs, r, terminated, truncated, info = env.step(a)
        infos.append(info)
        rewards.append(r)
        i += 1
        if terminated or truncated:
            return infos, rewards


def test_four_excitations_without_co_contraction_equal_net_activations():
    """a_net = e_flexor - e_extensor with one of them zero: the same physics step for step;
    only the effort term differs (sum of e^2 against a^2, here the same numbers)."""
    rng = np.random.default_rng(3)
    net = rng.uniform(-1.0, 1.0, (40, 2)).astype(np.float32)
    four = np.zeros((40, 4), np.float32)
    four[:, 0], four[:, 1] = np.maximum(net[:, 0], 0), np.maximum(-net[:, 0], 0)
    four[:, 2], four[:, 3] = np.maximum(net[:, 1], 0), np.maximum(-net[:, 1], 0)
    four = 2.0 * four - 1.0
    a = gym.make("ForwardFallElbow-v0", t_max=0.4)
    b = gym.make("ForwardFallElbow-v0", t_max=0.4, **EXCITATIONS)
    assert b.action_space.shape == (4,) and a.action_space.shape == (2,)
    ia, ra = _play(a, actions=list(net))
    ib, rb = _play(b, actions=list(four))
    assert len(ia) == len(ib)
    for x, y in zip(ia, ib, strict=True):
        for key in ("phi1", "phi2", "phi3", "force_y", "peak_force_y", "reward_peak"):
            assert x[key] == pytest.approx(y[key], rel=1e-6, abs=1e-9), key
        assert x["reward_effort"] == pytest.approx(y["reward_effort"], rel=1e-5, abs=1e-12)


def test_co_contraction_excites_both_elbow_groups_and_stiffens_the_elbow():
    """Flexors and extensors both at 1 (net zero) hold the elbow closer to straight under the
    landing than neither: the sum of the two torque generators' stiffness."""
    idx = {n: i for i, n in enumerate(fallenv.envs.elbow.task.OBS_NAMES)}
    flex = {}
    for level in (-1.0, 1.0):
        env = gym.make("ForwardFallElbow-v0", **EXCITATIONS)
        action = np.array([0.0, -1.0, level, level], np.float32)
        infos, _ = _play(env, actions=[action])
        flex[level] = max(i["phi3"] for i in infos)
        obs = env.unwrapped._obs
        if level == 1.0:
            assert obs[idx["act_elbow_flexion"]] > 0.9 and obs[idx["act_elbow_extension"]] > 0.9
    assert flex[1.0] < flex[-1.0]


@pytest.mark.parametrize("name", STRATEGIES)
def test_strategy_agents_play_the_laws_validate_integrates(name):
    """The agent reads the environment's row each control step and returns the strategy's
    excitations as 2 e - 1; at validate's periods (2 ms controls, 1 ms RK4) the landing is the
    one validate's own loop computes (float32 actions: 1e-7 relative differences)."""
    kwargs = {"control_dt": validate.CONTROL_DT, "physics_dt": validate.PHYSICS_DT,
              "elbow_locked": name == "stiff_arm", **EXCITATIONS}  # fmt: skip
    env = ForwardFallElbowEnv(**kwargs)  # no TimeLimit of the default control_dt's 300 steps
    infos, _ = _play(env, agents.make(name))
    reference = validate.default_fall(name)
    td = next(i["touchdown_time"] for i in infos if np.isfinite(i["touchdown_time"]))
    assert td == pytest.approx(reference.touchdown_time, abs=1e-6)
    settled = [i for i in infos if i["t"] <= reference.touchdown_time + validate.AFTER_TOUCHDOWN]
    peak = max(i["peak_force_y"] for i in settled)
    assert peak == pytest.approx(reference.peak_both, rel=5e-3)


def test_free_elbow_stiff_arm_lands_straight_and_natural_at_its_30_degrees():
    """Without the lock the stiff arm's elbow target is straight: it lands within a few degrees
    of 0, the natural landing near its 30 deg (Giddins & Giddins 2020's mean)."""
    at_touchdown = {}
    for name in ("stiff_arm", "natural"):
        infos, _ = _play(gym.make("ForwardFallElbow-v0", **EXCITATIONS), agents.make(name))
        td = infos[-1]["touchdown_time"]
        at_touchdown[name] = np.degrees(next(i["phi3"] for i in infos if i["t"] >= td))
    assert at_touchdown["stiff_arm"] < 5.0
    assert 20.0 < at_touchdown["natural"] < 40.0


def test_co_contracting_agents_refuse_net_actuation():
    env = gym.make("ForwardFallElbow-v0")
    env.reset(seed=0)
    for name in (*STRATEGIES, "exponential"):
        assert not agents.supports(name, "ForwardFallElbow-v0", env.unwrapped.config)
        with pytest.raises(ValueError, match="actuation"):
            agents.make(name).reset(env.unwrapped)
    assert agents.supports(
        "exponential", "ForwardFall-v0", gym.make("ForwardFall-v0").unwrapped.config
    )
    assert not agents.supports("natural", "ForwardFall-v0")


def test_exponential_tracks_the_paper_profile_in_the_elbow_model():
    """Before touchdown the shoulder follows phi0 (1 - exp(-lam t)) with the lag of a
    proportional law on excitations (holding the arms against gravity takes an excitation of
    about 0.3, i.e. 0.3 / SHOULDER_GAIN = 0.1 rad = 5.7 deg of error: bound 7 deg), reaches
    phi0 by touchdown (within 2 deg), and the elbow stays near straight."""
    env = gym.make("ForwardFallElbow-v0", **EXCITATIONS)
    policy = agents.make("exponential")
    infos, _ = _play(env, policy)
    td = infos[-1]["touchdown_time"]
    assert np.isfinite(td)
    before = [i for i in infos if 0.3 <= i["t"] < td]
    t = np.array([i["t"] for i in before])
    phi2 = np.array([i["phi2"] for i in before])
    ref = policy._elbow.phi0 * (1.0 - np.exp(-policy.lam * t))
    err = np.degrees(np.abs(phi2 - ref))
    assert err.max() < 7.0 and err[-1] < 2.0
    assert max(np.degrees(i["phi3"]) for i in infos if i["t"] < td) < 5.0


def test_optimal_in_the_elbow_model_keeps_its_guarantee():
    """A small search over the four excitations, warm-started from the stiff arm's and the
    natural landing's episodes: its return is at least each warm start's, and playing the plan
    in the environment gives exactly the return the search computed."""
    from agents.optimal import CEMConfig, OptimalPolicy

    env = ForwardFallElbowEnv(**EXCITATIONS, t_max=1.2, start="kneeling")
    options = {"v0": 0.4}
    episodes = [_played(env, agents.make(n), options) for n in ("stiff_arm", "natural")]
    warm, returns = [a for a, _ in episodes], [r for _, r in episodes]
    env.reset(seed=0, options=options)
    cem = CEMConfig(population=8, iterations=2, n_knots=9, horizon=1.2, fine_population=4,
                    fine_iterations=1)  # fmt: skip
    optimal = OptimalPolicy(cem)
    optimal.prepare(env.config, [env.scenario], warm=[warm])
    plan_return = optimal.plan(env.scenario).episode_return
    assert plan_return >= max(returns) - 1e-12
    assert _played(env, optimal, options)[1] == plan_return


def test_reaction_time_holds_every_excitation_and_leaves_the_strategies_alone():
    """reaction_time=0.1: an agent that pushes at once excites nothing (and pays nothing) until
    the step that starts at 0.1 s; the natural strategy, which waits 0.1 s itself, plays the
    very same fall with or without it."""
    env = ForwardFallElbowEnv(reaction_time=0.1, **EXCITATIONS)
    env.reset(seed=0)
    idx = [fallenv.envs.elbow.task.OBS_NAMES.index(n) for n in ("act_shoulder_flexion",
           "act_elbow_extension")]  # fmt: skip
    for _ in range(50):  # 0.1 s of 2-ms steps
        obs, _, _, _, info = env.step(np.ones(4, np.float32))
        assert info["reward_effort"] == 0.0 and np.all(obs[idx] == 0.0)
    obs, _, _, _, info = env.step(np.ones(4, np.float32))
    assert info["reward_effort"] < 0.0 and np.all(obs[idx] > 0.0)
    a, _ = _play(ForwardFallElbowEnv(reaction_time=0.1, **EXCITATIONS), agents.make("natural"))
    b, _ = _play(ForwardFallElbowEnv(**EXCITATIONS), agents.make("natural"))
    assert [i["phi3"] for i in a] == [i["phi3"] for i in b]


def _played(env, policy, options):
    """(actions as played, return) of one episode of ``policy`` (None: zero excitations)."""
    obs, _ = env.reset(seed=0, options=options)
    if policy is not None:
        policy.reset(env)
    played, total = [], 0.0
    while True:
        a = policy.act(obs) if policy is not None else np.zeros(4, np.float32)
        played.append(a.astype(np.float64).tolist())
        obs, r, terminated, truncated, _ = env.step(a)
        total += r
        if terminated or truncated:
            return played, total


@pytest.mark.parametrize("exchange_every", [0, 1])
def test_an_exchange_carries_a_neighbours_landing_to_a_fall_that_searched_none(exchange_every):
    """Two kneeling falls 0.02 m/s apart, searched together: the first starts from the stiff
    arm's episode (which arrests), the second from zero excitations (the chest lands), with a
    search too small to find an arrest on its own. With exchanges the second fall's plan
    scores at least what the first fall's plan scores when played on it (computed here by
    playing it), and playing each plan gives exactly its return; without, it does not."""
    from agents.optimal import CEMConfig, OptimalPolicy

    env = ForwardFallElbowEnv(**EXCITATIONS, t_max=1.2, start="kneeling")
    falls = [{"v0": 0.60}, {"v0": 0.62}]
    stiff, stiff_return = _played(env, agents.make("stiff_arm"), falls[0])
    limp, limp_return = _played(env, None, falls[1])
    scenarios = []
    for f in falls:
        env.reset(seed=0, options=f)
        scenarios.append(env.scenario)
    cem = CEMConfig(population=2, iterations=1, n_knots=5, horizon=1.2, fine_population=2,
                    fine_iterations=1, init_std=0.02, fine_std=0.02,
                    exchange_every=exchange_every)  # fmt: skip
    optimal = OptimalPolicy(cem)
    optimal.prepare(env.config, scenarios, warm=[[stiff], [limp]])
    plans = [optimal.plan(s) for s in scenarios]
    assert len(plans[0].knots) == env.config.max_episode_steps  # one action per step
    _, neighbour = _played(env, _Replay(plans[0].knots), falls[1])  # the first plan on fall 2
    for f, plan in zip(falls, plans, strict=True):
        assert _played(env, optimal, f)[1] == plan.episode_return
    assert plans[0].episode_return >= stiff_return
    if exchange_every:
        assert plans[1].episode_return >= neighbour > limp_return + 1.0
    else:
        assert plans[1].episode_return < neighbour - 1.0  # the chest's penalty: 20 body weights


class _Replay:
    """Plays a fixed sequence of actions, one per control step."""

    def __init__(self, actions):
        self.actions, self.k = actions, 0

    def reset(self, env):
        self.k = 0

    def act(self, obs):
        a = self.actions[self.k]
        self.k += 1
        return np.asarray(a, dtype=np.float32)
