"""The blind optimum (``agents/blind_optimal.py``): its sample of grounds, its episodes, its
guarantee, and that playing a plan gives the return the search computed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import agents
from agents.blind_optimal import (
    BlindCEM,
    BlindOptimalPolicy,
    after,
    blind_optimise,
    ground_sample,
    shared_prefix_play,
)
from agents.optimal import as_played, episode_returns, step_times
from fallenv.envs import ForwardFallEnv
from fallenv.envs.paper import EnvConfig
from fallenv.envs.paper import ForwardFallScenario as Scenario
from fallenv.envs.paper.task import OBS_NAMES
from train.blind_bound import ENV_KWARGS
from train.common.runner import make_env, play_agents, run_episode
from train.common.scenarios import GROUNDS

CONFIG = EnvConfig.from_kwargs(**ENV_KWARGS)
CONTACT = OBS_NAMES.index("contact")
SMALL = BlindCEM(companions=1, coarse_population=8, coarse_iterations=2, prefix_population=6,
                 suffix_population=4, iterations=3, n_knots=8)  # fmt: skip
FALLS = [
    Scenario(v0=0.15, ground_stiffness=7000.0, ground_damping=500.0),
    Scenario(v0=0.45, ground_stiffness=22000.0, ground_damping=900.0, adhesive=False),
]


def _in_class(k: float, b: float, name: str) -> bool:
    (k_lo, k_hi), (b_lo, b_hi), _ = GROUNDS[name]
    inside = k_lo <= k <= k_hi and b_lo <= b <= b_hi
    return inside and (name != "stiff or damped" or k >= 20000.0 or b >= 1500.0)


def _play(scenario: Scenario, policy) -> tuple[float, dict]:
    env = ForwardFallEnv(**ENV_KWARGS)
    obs, _ = env.reset(options=scenario.options())
    policy.reset(env)
    total = 0.0
    while True:
        obs, r, terminated, truncated, info = env.step(policy.act(obs))
        total += r
        if terminated or truncated:
            return total, info


def test_a_fall_sample_is_its_own_ground_then_companions_of_each_class_from_its_start():
    cem = BlindCEM(companions=3)
    sample = ground_sample(FALLS[0], cem)
    assert len(sample) == cem.n_grounds == 10 and sample[0] == FALLS[0]
    for i, name in enumerate(("soft", "paper-like", "stiff or damped")):
        for s in sample[1 + 3 * i : 4 + 3 * i]:
            assert _in_class(s.ground_stiffness, s.ground_damping, name), (name, s)
            assert (s.v0, s.dynamics, s.adhesive) == (0.15, FALLS[0].dynamics, True)
    # the companions depend on the fall start only: not on the fall's own ground
    other = dataclasses.replace(FALLS[0], ground_stiffness=15000.0)
    assert ground_sample(other, cem)[1:] == sample[1:]
    moved = dataclasses.replace(FALLS[0], v0=0.16)
    assert ground_sample(moved, cem)[1] != sample[1]
    glued = dataclasses.replace(FALLS[0], adhesive=False)
    assert ground_sample(glued, cem)[1].ground_stiffness != sample[1].ground_stiffness


def test_open_loop_and_a_suffix_that_goes_on_with_the_plan_play_the_plan_on_every_ground():
    rng = np.random.default_rng(1)
    times = step_times(CONFIG)
    knots = np.linspace(0.0, times[-1], 6)
    plans = as_played(np.array([[np.interp(times, knots, rng.uniform(-0.5, 0.9, 6))
                                 for _ in range(3)] for _ in FALLS]))  # fmt: skip
    samples = [ground_sample(f, SMALL) for f in FALLS]
    played = shared_prefix_play(CONFIG, samples, plans)
    for f, sample in enumerate(samples):  # the other path: each ground's episodes on their own
        expected = episode_returns(
            CONFIG, sample, np.repeat(plans[f][None], len(sample), axis=0), times
        )
        np.testing.assert_array_equal(played.returns[f], expected.T)
    assert played.steps.shape == (len(FALLS),) and (played.steps > 0).all()
    on = after(plans, played.switch)
    again = shared_prefix_play(CONFIG, samples, plans,
                               np.repeat(on[:, :, None], SMALL.n_grounds, axis=2))  # fmt: skip
    np.testing.assert_array_equal(again.returns, played.returns)


def test_the_suffix_starts_the_step_after_touchdown_and_the_prefix_ends_there():
    times = step_times(CONFIG)
    plan = as_played(0.1 + 0.1 * np.sin(np.arange(len(times)) / 7.0))
    fall = dataclasses.replace(FALLS[0], v0=0.3)  # a fall this plan lands on its hands
    samples = [ground_sample(fall, SMALL)]
    n_g = SMALL.n_grounds
    base = shared_prefix_play(CONFIG, samples, plan[None, None])
    env = ForwardFallEnv(**ENV_KWARGS)
    env.reset(options=fall.options())
    touchdown = next(n for n, a in enumerate(plan)
                     if env.step(np.array([a], np.float32))[0][CONTACT] > 0.5)  # fmt: skip
    assert base.switch[0, 0] == touchdown + 1
    prefix = plan.copy()
    prefix[touchdown + 1 :] = 0.9  # never played: the suffix rules from then on
    suffix = np.repeat(after(plan[None], base.switch[0])[None, :, None], n_g, axis=2)
    np.testing.assert_array_equal(
        shared_prefix_play(CONFIG, samples, prefix[None, None], suffix).returns, base.returns
    )
    moved = suffix.copy()
    moved[0, 0, 0, :5] = as_played(moved[0, 0, 0, :5] + 0.3)  # ground 0's first steps
    changed = shared_prefix_play(CONFIG, samples, prefix[None, None], moved).returns
    assert changed[0, 0, 0] != base.returns[0, 0, 0]
    np.testing.assert_array_equal(changed[0, 0, 1:], base.returns[0, 0, 1:])


def test_the_blind_plan_beats_every_warm_start_blind_and_plays_its_return():
    times = step_times(CONFIG)
    warm_plan = as_played(np.interp(times, [0.0, 0.3, times[-1]], [0.4, -0.2, 0.1]))
    warm = [[list(warm_plan)], []]
    plans = blind_optimise(CONFIG, FALLS, SMALL, warm)
    samples = [ground_sample(f, SMALL) for f in FALLS]
    # the warm start played open loop on the fall's sample, by the other path
    warm_objective = episode_returns(CONFIG, samples[0],
                                     np.repeat(warm_plan[None, None], SMALL.n_grounds, 0),
                                     times).mean()  # fmt: skip
    assert plans[0].objective >= warm_objective
    policy = BlindOptimalPolicy(SMALL)
    policy.store(policy.search_for(CONFIG, FALLS), plans)
    for fall, plan in zip(FALLS, plans, strict=True):
        total, _ = _play(fall, policy)
        assert total == plan.episode_return
        assert plan.steps > 0 and plan.ground_returns.shape == (SMALL.n_grounds,)
        assert plan.ground_returns[0] == plan.episode_return
        assert plan.objective == pytest.approx(plan.ground_returns.mean(), rel=1e-12)


def test_plans_are_cached_by_fall_and_a_damaged_cache_is_searched_again(tmp_path):
    policy = BlindOptimalPolicy(SMALL)
    search = policy.search_for(CONFIG, FALLS[:1], cache=tmp_path)
    assert search is not None and search.path.parent == tmp_path
    policy.store(search, search.run())
    again = BlindOptimalPolicy(SMALL)
    assert again.search_for(CONFIG, FALLS[:1], cache=tmp_path) is None  # read back
    assert again.plan(FALLS[0]).episode_return == policy.plan(FALLS[0]).episode_return
    search.path.write_bytes(b"truncated")
    assert BlindOptimalPolicy(SMALL).search_for(CONFIG, FALLS[:1], cache=tmp_path) is not None
    other = BlindOptimalPolicy(dataclasses.replace(SMALL, ground_seed=1))
    assert other.search_for(CONFIG, FALLS[:1], cache=tmp_path) is not None  # another sample


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"companions": 0}, "companions must be >= 1"),
        ({"iterations": 2.5}, "iterations must be an integer"),
        ({"std": float("nan")}, "std must be finite"),
        ({"elite_fraction": 1.5}, "elite_fraction must be finite, > 0 and <= 1"),
    ],
)
def test_bad_settings_name_the_setting(kwargs, match):
    with pytest.raises(ValueError, match=match):
        BlindCEM(**kwargs)


def test_the_agent_is_registered_for_the_paper_model_only():
    assert agents.supports("blind_optimal", "ForwardFall-v1")
    assert not agents.supports("blind_optimal", "ForwardFallElbow-v0")
    with pytest.raises(ValueError, match="action-mode"):
        blind_optimise(EnvConfig.from_kwargs(mode="baseline"), FALLS, SMALL)


def test_a_fall_plan_does_not_depend_on_the_falls_searched_with_it():
    together = blind_optimise(CONFIG, FALLS, SMALL)
    alone = blind_optimise(CONFIG, FALLS[1:], SMALL)
    np.testing.assert_array_equal(alone[0].prefix, together[1].prefix)
    np.testing.assert_array_equal(alone[0].suffix, together[1].suffix)
    assert alone[0].objective == together[1].objective


def test_the_optimum_adopts_a_better_history_and_plays_its_return_but_keeps_a_better_plan():
    from agents.optimal import CEMConfig, OptimalPolicy

    fall = FALLS[1]
    weak = OptimalPolicy(CEMConfig(n_knots=4, population=2, iterations=1, fine_iterations=0))
    weak.prepare(CONFIG, [fall])
    before = weak.plan(fall).episode_return
    strong = blind_optimise(CONFIG, [fall], dataclasses.replace(SMALL, iterations=6))[0]
    blind = BlindOptimalPolicy(SMALL)
    blind.store(blind.search_for(CONFIG, [fall]), [strong])
    blind_return, _ = _play(fall, blind)
    # the blind plan as played, recorded by the warm-start path's own runner
    played = run_episode(ForwardFallEnv(**ENV_KWARGS), blind, fall.options(), 0, "b").actions
    assert blind_return > before  # the case the adoption is for
    assert weak.adopt(CONFIG, [fall], [[played]]) == [0]
    assert weak.plan(fall).episode_return == blind_return
    total, _ = _play(fall, weak)
    assert total == blind_return
    worse = [0.0] * len(played)  # no torque: the passive fall, worse than the blind plan
    assert weak.adopt(CONFIG, [fall], [[worse]]) == []
    assert weak.plan(fall).episode_return == blind_return


def test_an_evaluation_gives_the_optimum_the_blind_plans_that_beat_it_on_their_own_fall():
    from agents.optimal import CEMConfig, OptimalPolicy

    env = make_env("ForwardFall-v0", **ENV_KWARGS)
    weak = OptimalPolicy(CEMConfig(n_knots=4, population=2, iterations=1, fine_iterations=0))
    blind = BlindOptimalPolicy(SMALL)
    scenarios = [f.options() for f in FALLS]
    episodes = play_agents(env, scenarios, [], [("optimal", weak), ("blind_optimal", blind)],
                           [range(len(FALLS))])  # fmt: skip
    for i, fall in enumerate(FALLS):
        sighted, seen_blind = weak.plan(fall).episode_return, blind.plan(fall).episode_return
        assert sighted >= seen_blind
        total, info = _play(fall, weak)
        assert total == sighted
        assert episodes["optimal"][i].peak_force_y == info["peak_force_y"]
