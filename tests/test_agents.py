"""The agents of ``agents/``: interface, valid actions, and the exponential profile's tracking."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import agents
import fallenv  # noqa: F401
from agents.optimal import WARM_STARTS, CEMConfig, optimise
from fallenv.envs.paper import EnvConfig
from fallenv.envs.paper import ForwardFallScenario as Scenario

SMALL_CEM = {"population": 16, "iterations": 2, "n_knots": 8, "fine_iterations": 10}
SMALL_BLIND = {"coarse_population": 8, "coarse_iterations": 1, "prefix_population": 4,
               "suffix_population": 4, "iterations": 1, "n_knots": 8, "companions": 1}  # fmt: skip
TEST_KWARGS = {"optimal": SMALL_CEM, "blind_optimal": SMALL_BLIND}
"""Arguments that keep an agent's test cheap; every other agent is built with none."""


def _episode(env, policy, v0: float) -> list[dict]:
    obs, _ = env.reset(seed=0, options={"v0": v0})
    policy.reset(env.unwrapped)
    infos = []
    while True:
        action = policy.act(obs)
        assert isinstance(action, np.ndarray) and action.shape == (1,)
        assert np.isfinite(action).all() and -1.0 <= action[0] <= 1.0
        obs, _, terminated, truncated, info = env.step(action)
        infos.append(info)
        if terminated or truncated:
            return infos


@pytest.mark.parametrize(
    "name", [n for n in agents.available("ForwardFall-v0") if not agents.requires(n)]
)
def test_agents_return_valid_actions(name, tmp_path):
    kwargs = dict(TEST_KWARGS.get(name, {}))
    if name == "exponential_tuned":
        path = tmp_path / "tuned.yaml"
        path.write_text("phi0: 1.2\nlam: 8.0\n")
        kwargs["path"] = path
    policy = agents.make(name, **kwargs)
    assert policy.name == name
    env = gym.make("ForwardFall-v0", v0=(0.0, 1.0))
    for v0 in (0.1, 0.9):
        assert _episode(env, policy, v0)


def test_unknown_agent_is_rejected():
    with pytest.raises(ValueError, match="unknown agent"):
        agents.make("nope")


def test_act_before_reset_is_an_error():
    with pytest.raises(RuntimeError, match="reset"):
        agents.make("exponential").act(np.zeros(12, np.float32))


def test_tuned_file_must_hold_numbers(tmp_path):
    path = tmp_path / "tuned.yaml"
    path.write_text("phi0: fast\nlam: 4.0\n")
    with pytest.raises(ValueError, match="phi0"):
        agents.make("exponential_tuned", path=path)


def test_exponential_tracks_its_profile_while_not_saturated():
    """v0 = 0 with a generous torque limit: phi2 follows (20) within 2 deg (RMS 0.5 deg).

    The largest error is at touchdown, where the ground force jumps inside a control period
    while the torque is held."""
    env = gym.make("ForwardFall-v0", v0=0.0, max_torque=2000.0)
    policy = agents.make("exponential")
    infos = _episode(env, policy, 0.0)
    t = np.array([i["t"] for i in infos])
    phi2 = np.array([i["phi2"] for i in infos])
    ref = np.array([policy.reference(x)[0] for x in t])
    torque = np.abs([i["shoulder_torque"] for i in infos])
    assert torque.max() < 2000.0  # never saturated
    settled = t > 0.2  # the arm starts at rest while (20) starts moving at phi0 lam
    err = np.degrees(np.abs(phi2 - ref)[settled])
    assert err.max() < 2.0
    assert np.sqrt(np.mean(err**2)) < 0.5


def test_optimal_is_no_worse_than_its_warm_start():
    config = EnvConfig.from_kwargs(v0=(0.0, 1.0))
    scenarios = [Scenario(v0=0.3), Scenario(v0=0.8)]
    plans = optimise(config, scenarios, CEMConfig(**SMALL_CEM))
    env = gym.make("ForwardFall-v0")
    for scenario, plan in zip(scenarios, plans, strict=True):
        total = 0.0
        obs, _ = env.reset(seed=0, options={"v0": scenario.v0})
        exp = agents.make("exponential")
        exp.reset(env.unwrapped)
        while True:
            obs, r, terminated, truncated, _ = env.step(exp.act(obs))
            total += r
            if terminated or truncated:
                break
        assert plan.episode_return >= total - 0.5  # knots approximate the history


def _play(env, act, options, on_reset=None) -> tuple[float, list[float]]:
    obs, _ = env.reset(seed=0, options=options)
    if on_reset is not None:
        on_reset(env.unwrapped)
    total, actions = 0.0, []
    while True:
        a = act(obs)
        actions.append(float(a[0]))
        obs, r, terminated, truncated, _ = env.step(a)
        total += r
        if terminated or truncated:
            return total, actions


@pytest.mark.parametrize("fine_iterations", [2, 0])
def test_optimal_plan_plays_its_return_and_beats_every_warm_sequence(fine_iterations):
    """Warm-started from a policy's played actions (here a noisy feedback law standing in for
    PPO), the plan's return is at least that policy's on the fall, with or without the second
    stage, and playing the plan in the environment gives exactly the return the search
    computed."""
    options = {"v0": 0.7, "ground_stiffness": 9000.0, "ground_damping": 600.0}
    config = EnvConfig.from_kwargs(**options, impact_penalty_per_speed=4.0)
    env = gym.make("ForwardFall-v0", **options, impact_penalty_per_speed=4.0)
    rng = np.random.default_rng(3)

    def feedback(obs):
        phi2 = np.arctan2(obs[3], obs[2])
        u = 3.0 * (1.4 - phi2) - 0.3 * obs[5] + 0.1 * rng.standard_normal()
        return np.clip([u], -1, 1).astype(np.float32)

    warm_return, warm_actions = _play(env, feedback, options)
    scenario = config.engine().sample(np.random.default_rng(0))
    cem = CEMConfig(**{**SMALL_CEM, "fine_population": 8, "fine_iterations": fine_iterations})
    plan = optimise(config, [scenario], cem, warm=[[warm_actions]])[0]
    assert plan.episode_return >= warm_return - 1e-12
    policy = agents.make("optimal", cem=cem)
    policy._plans[policy._key(scenario)] = plan
    played, _ = _play(env, policy.act, options, on_reset=policy.reset)
    assert played == plan.episode_return


def test_a_plans_steps_are_the_environment_steps_its_search_played(monkeypatch):
    """``Plan.steps`` (the search's cost per fall) adds up to the rows the batches stepped,
    counted at the batch itself."""
    from fallenv.envs.batch import FallBatch

    stepped = [0]
    step = FallBatch.step

    def counting(self, actions):
        stepped[0] += len(actions)
        return step(self, actions)

    monkeypatch.setattr(FallBatch, "step", counting)
    config = EnvConfig.from_kwargs(max_torque=150.0)
    cem = CEMConfig(**{**SMALL_CEM, "fine_population": 8, "fine_iterations": 2})
    for scenarios in ([Scenario(v0=0.4)], [Scenario(v0=0.1), Scenario(v0=0.9)]):
        stepped[0] = 0
        plans = optimise(config, scenarios, cem, warm=[[[0.2] * 40]] * len(scenarios))
        assert sum(p.steps for p in plans) == stepped[0]
        # at least one step per episode: the warm starts, then every iteration's candidates
        episodes = len(WARM_STARTS) + cem.population * cem.iterations
        assert all(p.steps > episodes + cem.fine_population * cem.fine_iterations for p in plans)


@pytest.mark.parametrize("n", [2, 8, 16])
def test_elite_weights_fall_with_rank_and_sum_to_one(n):
    from agents.optimal import elite_weights

    w = elite_weights(n, "log")
    assert np.isclose(w.sum(), 1.0) and np.all(w > 0) and np.all(np.diff(w) < 0)
    assert np.array_equal(elite_weights(n, "equal"), np.full(n, 1.0 / n))


def test_a_plan_of_the_first_stage_alone_plays_its_return_exactly():
    """A plan between knots (no second stage, no warm start) is played as the search played
    it: interpolated the same way and rounded to float32 as a policy hands it over."""
    options = {"v0": 0.45, "ground_stiffness": 22000.0, "ground_damping": 900.0}
    config = EnvConfig.from_kwargs(**options)
    env = gym.make("ForwardFall-v0", **options)
    cem = CEMConfig(n_knots=4, population=4, iterations=2, fine_iterations=0)
    scenario = config.engine().sample(np.random.default_rng(0))
    plan = optimise(config, [scenario], cem)[0]
    assert len(plan.knot_times) == 4  # the case: a plan on its knots, not per step
    policy = agents.make("optimal", cem=cem)
    policy._plans[policy._key(scenario)] = plan
    played, _ = _play(env, policy.act, options, on_reset=policy.reset)
    assert played == plan.episode_return


def _returns_stepping_every_row(config, scenarios, knots, knot_times):
    """The search's returns as computed before candidates were dropped when their fall ended:
    every row stepped to the end of the longest episode, rewards after the end ignored."""
    from agents.optimal import FallBatch, _actions_at, _outputs, as_played
    from fallenv.core.rows import flag

    n_s, n_c, n_k = knots.shape[:3]
    out_fields = _outputs(config)
    batch = FallBatch(config, n_s * n_c)
    for s, scenario in enumerate(scenarios):
        batch.start(range(s * n_c, (s + 1) * n_c), scenario)
    flat = knots.reshape(n_s * n_c, n_k, -1)
    total, done = np.zeros(n_s * n_c), np.zeros(n_s * n_c, dtype=bool)
    for k in range(config.max_episode_steps):
        batch.step(as_played(_actions_at(flat, knot_times, k * config.control_dt)))
        total += np.where(done, 0.0, batch.out[:, out_fields.REWARD])
        done |= flag(batch.out[:, out_fields.TERMINATED]) | flag(batch.out[:, out_fields.TRUNCATED])
        if done.all():
            break
    return total.reshape(n_s, n_c)


def test_dropping_ended_candidates_changes_no_return():
    from agents.optimal import episode_returns

    config = EnvConfig.from_kwargs(max_torque=150.0)
    scenarios = [Scenario(v0=0.2), Scenario(v0=0.9, ground_damping=900.0)]
    knot_times = np.linspace(0.0, 1.5, 8)
    knots = np.random.default_rng(3).uniform(-1.0, 1.0, (2, 12, 8)).astype(np.float32) * 1.0
    fast = episode_returns(config, scenarios, knots.astype(np.float64), knot_times)
    slow = _returns_stepping_every_row(config, scenarios, knots.astype(np.float64), knot_times)
    assert np.array_equal(fast, slow)  # bit for bit: each row is stepped on its own


def test_a_batch_subset_steps_its_rows_as_the_whole_batch_does():
    from fallenv.envs.batch import FallBatch

    config = EnvConfig.from_kwargs(v0=(0.0, 1.0))
    whole = FallBatch(config, 5)
    whole.seed(11)
    for i in range(5):
        whole.reset_one(i)
    part = whole.subset(np.array([True, False, True, False, True]))
    actions = np.linspace(-1.0, 1.0, 5)[:, None].astype(np.float32)
    for _ in range(40):
        whole.step(actions)
        part.step(actions[[0, 2, 4]])
    assert np.array_equal(part.rows, whole.rows[[0, 2, 4]], equal_nan=True)  # NaN: not yet
    assert np.array_equal(part.obs, whole.obs[[0, 2, 4]])
    assert part.scenarios == [whole.scenarios[i] for i in (0, 2, 4)]
