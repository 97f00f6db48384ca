"""train/blind_bound.py: the shared-prefix episodes it searches over are what they claim to be."""

from __future__ import annotations

import numpy as np
import pytest

from agents.optimal import CEMConfig, as_played, episode_returns, step_times
from fallenv.envs import ForwardFallEnv
from fallenv.envs.paper import EnvConfig
from fallenv.envs.paper import ForwardFallScenario as Scenario
from train import blind_bound

CONFIG = EnvConfig.from_kwargs(**blind_bound.ENV_KWARGS)
GROUNDS = [(6000.0, 500.0), (24000.0, 1900.0), (16000.0, 1000.0)]
SCENARIOS = [Scenario(v0=0.3, ground_stiffness=k, ground_damping=b) for k, b in GROUNDS]


def _plans(n: int, seed: int = 0) -> np.ndarray:
    """Smooth random plans (one action per control step), as played."""
    rng = np.random.default_rng(seed)
    times = step_times(CONFIG)
    knots = np.linspace(0.0, times[-1], 8)
    return as_played(np.stack([np.interp(times, knots, rng.uniform(-0.6, 0.8, 8))
                                for _ in range(n)]))  # fmt: skip


def _touchdown_step(plan: np.ndarray) -> int:
    """The control step the hands first touch in, played in the single environment."""
    env = ForwardFallEnv(**blind_bound.ENV_KWARGS)
    env.reset(options=SCENARIOS[0].options())
    for n, a in enumerate(plan):
        obs, _, terminated, truncated, _ = env.step(np.array([a], dtype=np.float32))
        if obs[blind_bound.CONTACT] > 0.5:
            return n
        assert not (terminated or truncated), "the plan ends without touchdown"
    raise AssertionError("no touchdown")


def test_a_suffix_equal_to_the_prefix_is_the_plan_itself():
    from agents.optimal import _warm_start

    arrests = as_played(_warm_start(CONFIG, SCENARIOS[2], step_times(CONFIG), 13.5, 4.0))
    plans = np.concatenate([_plans(3), arrests[None]])  # random plans fall; the profile arrests
    ep = blind_bound.shared_prefix_episodes(
        CONFIG, SCENARIOS, plans, np.repeat(plans[:, None], len(SCENARIOS), axis=1)
    )
    expected = episode_returns(CONFIG, SCENARIOS, np.repeat(plans[None], len(SCENARIOS), 0),
                               step_times(CONFIG))  # fmt: skip
    np.testing.assert_array_equal(ep.cost, -expected.T)
    env = ForwardFallEnv(**blind_bound.ENV_KWARGS)  # and the arrests, played one by one
    for c, plan in enumerate(plans):
        for g, scenario in enumerate(SCENARIOS):
            env.reset(options=scenario.options())
            for a in plan:
                *_, terminated, truncated, info = env.step(np.array([a], dtype=np.float32))
                if terminated or truncated:
                    break
            assert ep.arrested[c, g] == info["arrested"], (c, g)
    assert ep.arrested.any() and not ep.arrested.all()  # both kinds of episode are checked


def test_the_prefix_rules_until_the_step_after_touchdown_and_the_suffix_after():
    plan = as_played(0.1 + 0.1 * np.sin(np.arange(CONFIG.max_episode_steps) / 7.0))
    n_td = _touchdown_step(plan)
    base = blind_bound.shared_prefix_episodes(
        CONFIG, SCENARIOS, plan[None], np.repeat(plan[None, None], len(SCENARIOS), axis=1)
    )
    other = as_played(plan + 0.3)
    # a suffix that differs only up to the touchdown step changes nothing
    suffix = np.repeat(plan[None, None], len(SCENARIOS), axis=1)
    suffix[0, :, : n_td + 1] = other[: n_td + 1]
    early = blind_bound.shared_prefix_episodes(CONFIG, SCENARIOS, plan[None], suffix)
    np.testing.assert_array_equal(early.cost, base.cost)
    # nor does a prefix that differs only after it
    prefix = plan.copy()
    prefix[n_td + 1 :] = other[n_td + 1 :]
    late = blind_bound.shared_prefix_episodes(
        CONFIG, SCENARIOS, prefix[None], np.repeat(plan[None, None], len(SCENARIOS), axis=1)
    )
    np.testing.assert_array_equal(late.cost, base.cost)
    # but the suffix from the step after touchdown on is played, on its ground only
    suffix = np.repeat(plan[None, None], len(SCENARIOS), axis=1)
    suffix[0, 1, n_td + 1 :] = other[n_td + 1 :]
    changed = blind_bound.shared_prefix_episodes(CONFIG, SCENARIOS, plan[None], suffix)
    assert changed.cost[0, 1] != base.cost[0, 1]
    np.testing.assert_array_equal(changed.cost[0, [0, 2]], base.cost[0, [0, 2]])


def test_the_objective_is_the_median_ratio_and_counts_soft_grounds_not_arrested():
    ep = blind_bound.Episodes(
        cost=np.array([[2.0, 3.0, 6.0, 9.0], [2.0, 3.0, 6.0, 9.0]]),
        arrested=np.array([[True, True, True, True], [False, True, True, True]]),
    )
    soft = np.array([True, False, False, False])
    got = blind_bound.objective(ep, np.array([2.0, 2.0, 3.0, 3.0]), soft)
    np.testing.assert_allclose(got, [2.0, 1002.0])


@pytest.mark.parametrize("argv", [["--v0", "2.0"], ["--grounds", "0"], ["--soft", "0"]])
def test_bad_arguments_are_usage_errors(argv, capsys):
    with pytest.raises(SystemExit) as e:
        blind_bound.main(argv)
    assert e.value.code == 2
    assert argv[0] in capsys.readouterr().err


TINY = blind_bound.Budget(
    optimum=CEMConfig(population=6, iterations=1, n_knots=6, fine_population=4, fine_iterations=1),
    refit_iterations=1, refit_population=4, joint_stages=1, joint_iterations=2, joint_population=4,
)  # fmt: skip


def test_each_fall_start_draws_its_own_stream_and_the_grounds_are_shared():
    starts = [(0.15, "paper", True), (0.35, "paper", True), (0.15, "consistent", False)]
    tasks = blind_bound.fall_starts(starts, 2, 3, TINY)
    assert [(t.v0, t.dynamics, t.adhesive) for t in tasks] == starts
    assert all(t.soft_grounds == tasks[0].soft_grounds and t.grounds == tasks[0].grounds
               for t in tasks)  # fmt: skip
    states = [t.seed.generate_state(4).tolist() for t in tasks]
    assert len({tuple(s) for s in states}) == 3  # one stream per start
    # a start's stream and grounds do not depend on the starts after it
    first = blind_bound.fall_starts(starts[:1], 2, 3, TINY)[0]
    assert first.seed.generate_state(4).tolist() == states[0]
    assert first.grounds == tasks[0].grounds


@pytest.mark.slow
def test_a_two_worker_cluster_finds_the_serial_bound_bit_for_bit():
    distributed = pytest.importorskip("distributed")
    from train.common.cluster import Engine

    tasks = blind_bound.fall_starts([(0.15, "paper", True), (0.35, "consistent", False)], 1, 2,
                                    TINY)  # fmt: skip
    serial = blind_bound.run_starts(Engine("serial"), tasks)
    assert all(np.isfinite(r["median_ratio"]) and len(r["lines"]) == 3 for r in serial)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as started:  # fmt: skip
        remote = blind_bound.run_starts(Engine(started.scheduler_address), tasks)
    assert remote == serial
