"""``--reuse-plans``: the optimum's best plans per group of falls kept in the cache
(``PlannedPolicy.remember`` / ``recall``) and an evaluation that starts from them, searching
again only the falls where one of its agents beats them (``train.common.runner``)."""

from __future__ import annotations

import dataclasses

import pytest
from test_blind_optimal import _play  # one fall played, its return summed

from agents.optimal import CEMConfig, OptimalPolicy, Search
from fallenv.envs.paper import EnvConfig
from fallenv.envs.paper import ForwardFallScenario as Scenario
from train.blind_bound import ENV_KWARGS
from train.common.runner import make_env, play_agents

CONFIG = EnvConfig.from_kwargs(**ENV_KWARGS)
WEAK = CEMConfig(n_knots=4, population=2, iterations=1, fine_iterations=0)
STRONG = CEMConfig(n_knots=8, population=16, iterations=3, fine_iterations=2)
FALLS = [
    Scenario(v0=0.15, ground_stiffness=7000.0, ground_damping=500.0),
    Scenario(v0=0.45, ground_stiffness=22000.0, ground_damping=900.0, adhesive=False),
    Scenario(v0=0.9, ground_stiffness=15000.0, ground_damping=1000.0),
]


@pytest.fixture(scope="module")
def strong() -> OptimalPolicy:
    policy = OptimalPolicy(STRONG)
    policy.prepare(CONFIG, FALLS)
    return policy


def test_recall_takes_what_remember_kept_and_remember_keeps_the_better_plan_per_fall(
    tmp_path, strong
):
    weak = OptimalPolicy(WEAK)
    assert not weak.recall(CONFIG, FALLS, tmp_path)  # nothing kept yet
    weak.prepare(CONFIG, FALLS)
    weak.remember(CONFIG, FALLS, tmp_path)
    fresh = OptimalPolicy(WEAK)
    assert fresh.recall(CONFIG, FALLS, tmp_path)
    for f in FALLS:
        assert fresh.plan(f).episode_return == weak.plan(f).episode_return
        assert _play(f, fresh)[0] == weak.plan(f).episode_return
    # other falls, or another search setting, are other groups
    assert not OptimalPolicy(WEAK).recall(CONFIG, FALLS[:2], tmp_path)
    assert not OptimalPolicy(STRONG).recall(CONFIG, FALLS, tmp_path)

    better = [i for i, f in enumerate(FALLS)
              if strong.plan(f).episode_return > weak.plan(f).episode_return]  # fmt: skip
    assert better  # the case the merge is for
    i = better[0]
    # a policy holding the strong plan on fall i and a worse one on another fall j
    mixed = OptimalPolicy(WEAK)
    assert mixed.recall(CONFIG, FALLS, tmp_path)
    mixed._plans[mixed._key(FALLS[i])] = strong.plan(FALLS[i])
    j = (i + 1) % len(FALLS)
    worse = dataclasses.replace(weak.plan(FALLS[j]), episode_return=-1e9)
    mixed._plans[mixed._key(FALLS[j])] = worse
    mixed.remember(CONFIG, FALLS, tmp_path)
    kept = OptimalPolicy(WEAK)
    assert kept.recall(CONFIG, FALLS, tmp_path)
    assert kept.plan(FALLS[i]).episode_return == strong.plan(FALLS[i]).episode_return
    assert kept.plan(FALLS[j]).episode_return == weak.plan(FALLS[j]).episode_return


def test_an_evaluation_with_reuse_searches_only_the_falls_its_agents_beat(
    tmp_path, strong, monkeypatch
):
    env = make_env("ForwardFall-v0", **ENV_KWARGS)
    scenarios = [f.options() for f in FALLS]
    groups = [range(len(FALLS))]
    first = OptimalPolicy(WEAK)
    play_agents(env, scenarios, [], [("optimal", first)], groups, cache=tmp_path)

    searched: list[int] = []  # the falls of every search that runs
    run = Search.run

    def recording(self, progress=None):
        searched.append(len(self.scenarios))
        return run(self, progress)

    monkeypatch.setattr(Search, "run", recording)
    # the same agents again: every plan recalled, nothing searched
    again = OptimalPolicy(WEAK)
    play_agents(env, scenarios, [], [("optimal", again)], groups, cache=tmp_path, reuse=True)
    assert sum(searched) == 0
    for f in FALLS:
        assert again.plan(f).episode_return == first.plan(f).episode_return

    # a new agent that beats one plan: that fall alone is searched again, from it
    better = [i for i, f in enumerate(FALLS)
              if strong.plan(f).episode_return > first.plan(f).episode_return]  # fmt: skip
    assert better  # the case the reuse is for
    i = better[0]
    beater = OptimalPolicy(WEAK)  # plays the first plans, and the strong one on fall i
    assert beater.recall(CONFIG, FALLS, tmp_path)
    beater._plans[beater._key(FALLS[i])] = strong.plan(FALLS[i])
    reused = OptimalPolicy(WEAK)
    play_agents(env, scenarios, [("beater", beater)], [("optimal", reused)], groups,
                cache=tmp_path, reuse=True)  # fmt: skip
    assert searched == [1]
    for f in FALLS:
        plan = reused.plan(f).episode_return
        assert plan >= beater.plan(f).episode_return
        assert plan >= first.plan(f).episode_return
    assert reused.plan(FALLS[i]).episode_return >= strong.plan(FALLS[i]).episode_return
    # and what it found is kept for the next evaluation
    kept = OptimalPolicy(WEAK)
    assert kept.recall(CONFIG, FALLS, tmp_path)
    assert [kept.plan(f).episode_return for f in FALLS] == [
        reused.plan(f).episode_return for f in FALLS
    ]

    # without reuse, the new agent's warm starts are a new search of every fall
    searched.clear()
    play_agents(env, scenarios, [("beater", beater)], [("optimal", OptimalPolicy(WEAK))], groups,
                cache=tmp_path / "fresh")  # fmt: skip
    assert searched == [len(FALLS)]
