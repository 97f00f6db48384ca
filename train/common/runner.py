"""Playing agents on a set of falls: every agent that supports the environment, PPO from each
run, and the agents with a search (``optimal``) last, warm-started from what the others played.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import agents
from fallenv.envs.single import FallEnv
from fallenv.progress import Stage
from train.common.cluster import Engine


@dataclass
class Episode:
    """One fall under one agent."""

    agent: str
    scenario: int
    v0: float
    peak_force_y: float
    touchdown_time: float
    arrested: bool
    trunk_impact: bool
    trunk_impact_speed: float = math.nan
    """m/s, the trunk's speed at its impact; NaN without one."""
    cell: str = ""
    """the envelope cell of the fall (``envelope_cells``), "" in the training-range set."""
    ground_stiffness: float = math.nan
    """N/m, the ground the fall ran on."""
    ground_damping: float = math.nan
    """N s/m."""
    dynamics: str = ""
    """the equations the fall ran with, where the model has a choice (drawn by the reset)."""
    adhesive: bool | str = ""
    """whether its ground could pull, where the model has the choice."""
    start: str = ""
    """the fall's start (the elbow model: ``release`` or ``kneeling``), where it has the choice."""
    surface: str = ""
    """the hands' surface (the elbow model: ``rigid`` or ``padded``), where it has the choice."""
    arm_energy_absorbed: float = math.nan
    """J, what the shoulders and elbows absorbed after the hands' first touchdown (the info
    key of that name), where the model reports it."""
    hand_energy_absorbed: float = math.nan
    """J, what the floor's force took from the hands then (palm and surface), likewise."""
    t: list[float] = field(default_factory=list, repr=False)
    force_y: list[float] = field(default_factory=list, repr=False)
    actions: list[Any] = field(default_factory=list, repr=False)
    """the actions played, one per control step (a float each for a one-value action; the warm
    starts of the optimal agent's search)."""


def make_env(env_id: str, **kwargs: Any) -> FallEnv:
    """The unwrapped single environment of a registered id (its own arguments applied)."""
    return gym.make(env_id, **kwargs).unwrapped


def run_episode(
    env: FallEnv, policy: Any, options: dict, index: int, name: str, cell: str = ""
) -> Episode:
    """Reset ``env`` to the scenario ``options`` (seed ``index``) and play ``policy`` (None:
    zero actions) to the end."""
    obs, info = env.reset(seed=index, options=options)
    if policy is not None:
        policy.reset(env)
    zero = np.zeros(env.action_space.shape, np.float32)
    t, fy, actions = [info["t"]], [info["force_y"]], []
    while True:
        action = policy.act(obs) if policy is not None else zero
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        actions.append(float(a[0]) if a.size == 1 else a.tolist())
        obs, _, terminated, truncated, info = env.step(action)
        t.append(info["t"])
        fy.append(info["force_y"])
        if terminated or truncated:
            break
    td = info["touchdown_time"]
    return Episode(
        name,
        index,
        options["v0"],
        info["peak_force_y"],
        td if math.isfinite(td) else math.nan,
        info["arrested"],
        info["trunk_impact"],
        float(info["trunk_impact_speed"]),
        cell,
        getattr(env.scenario, "ground_stiffness", math.nan),
        getattr(env.scenario, "ground_damping", math.nan),
        getattr(env.scenario, "dynamics", ""),
        getattr(env.scenario, "adhesive", ""),
        getattr(env.scenario, "start", ""),
        getattr(env.scenario, "surface", ""),
        float(info.get("arm_energy_absorbed", math.nan)),
        float(info.get("hand_energy_absorbed", math.nan)),
        t,
        fy,
        actions,
    )


def played_scenario(env: FallEnv, options: dict, index: int) -> Any:
    """The scenario ``run_episode(env, policy, options, index)`` plays: what ``options`` leave
    open (the elbow model's start and surface on the held-out set, drawn from the environment's
    choices) is drawn as the episode draws it, from the reset's seed ``index``. A search for
    another draw (the environment's generator as it happened to be) planned other falls, and
    the optimal agent then searched each played fall again alone, without warm starts."""
    env.reset(seed=index, options=options)
    return env.scenario


def make_agents(
    env_id: str,
    runs: Sequence[Path],
    which: str = "final",
    agent_kwargs: dict[str, dict] | None = None,
    optimal: bool = True,
    config: Any = None,
    blind_optimal: bool = False,
) -> tuple[list[tuple[str, Any]], list[tuple[str, Any]], list[str]]:
    """(agents played first, agents with a search, PPO's names): every registered agent that
    supports ``env_id`` (in ``config``, the environment's arguments, if given) and needs no run
    folder (the optimal agent only if ``optimal``, the blind optimum only if
    ``blind_optimal``), then PPO from each run (``ppo``, or ``ppo[i]`` for several)."""
    agent_kwargs = agent_kwargs or {}
    policies: list[tuple[str, Any]] = []
    searched: list[tuple[str, Any]] = []
    for name in agents.AGENTS:
        if agents.requires(name) or not agents.supports(name, env_id, config):
            continue
        if (name == "optimal" and not optimal) or (name == "blind_optimal" and not blind_optimal):
            continue
        try:
            policy = agents.make(name, **agent_kwargs.get(name, {}))
        except FileNotFoundError as missing:
            print(f"note: {name} skipped: {missing}")
            continue
        (searched if hasattr(policy, "prepare") else policies).append((name, policy))
    ppo_names = []
    for i, run in enumerate(runs):
        name = "ppo" if len(runs) == 1 else f"ppo[{i}]"
        ppo_names.append(name)
        policies.append((name, agents.make("ppo", run=run, which=which, name=name)))
    return policies, searched, ppo_names


def warm_starts(episodes: dict[str, list[Episode]], n: int) -> list[list[list[Any]]]:
    """Per fall, what every agent but ``passive`` played on it (PPO's runs, the exponential
    profiles): the optimal agent's search starts from them, so its optimum is at least as good
    as each."""
    return [[e[i].actions for name, e in episodes.items() if name != "passive"] for i in range(n)]


def play_agents(
    env: FallEnv,
    scenarios: list[dict],
    policies: list[tuple[str, Any]],
    searched: list[tuple[str, Any]],
    groups: list[range],
    labels: list[str] | None = None,
    cache: Path | None = None,
    engine: Engine | None = None,
    reuse: bool = False,
) -> dict[str, list[Episode]]:
    """Every agent's episode on every fall: ``policies`` first, then each agent of ``searched``
    after its search over each group of falls (one search per group, its plans cached in
    ``cache`` if given), warm-started from what the others played (``warm_starts``). The
    searches run on ``engine`` (``train.common.cluster``) when there are several, else here.
    Last, the per-fall optimum takes any later search's episode that beats its plan on the fall
    and searches that fall again from it (``_search_again_where_beaten``).

    A per-fall optimum (an agent with ``adopt``) keeps its best plans per group in ``cache``
    (``remember``); with ``reuse`` it starts from them instead of searching a group afresh
    (``_search_from_best``), so evaluating new runs costs a search only where they beat it."""
    labels = labels or [""] * len(scenarios)

    def play(name: str, policy: Any) -> list[Episode]:
        start = time.perf_counter()
        eps = []
        with Stage(f"{name}: playing", total=len(scenarios), unit="fall") as bar:
            for i, s in enumerate(scenarios):
                eps.append(run_episode(env, policy, s, i, name, labels[i]))
                bar.advance()
        print(f"{name}: {len(scenarios)} falls in {time.perf_counter() - start:.0f} s", flush=True)
        return eps

    episodes = {name: play(name, policy) for name, policy in policies}
    drawn: dict[str, list[list[Any]]] = {}
    for name, policy in searched:
        warm = warm_starts(episodes, len(scenarios))
        # every group's falls drawn first, in order: the draws do not depend on where the
        # searches then run
        drawn[name] = [[played_scenario(env, scenarios[i], i) for i in g] for g in groups]
        if reuse and cache is not None and hasattr(policy, "adopt"):
            _search_from_best(name, policy, env.config, groups, drawn[name], warm, cache, engine)
        else:
            group_warm = [[warm[i] for i in g] for g in groups]
            search_groups(name, policy, env.config, drawn[name], group_warm, cache, engine)
        episodes[name] = play(name, policy)
    for k, (name, policy) in enumerate(searched):
        later = [n for n, _ in searched[k + 1 :]]
        if not (hasattr(policy, "adopt") and later):
            continue
        if _search_again_where_beaten(name, policy, env, groups, drawn[name], later, episodes,
                                      cache, engine):  # fmt: skip
            episodes[name] = play(name, policy)
    for name, policy in searched:
        if cache is not None and hasattr(policy, "adopt"):
            for f in drawn[name]:
                policy.remember(env.config, f, cache)
    return episodes


def search_groups(
    name: str,
    policy: Any,
    config: Any,
    falls: list[list[Any]],
    warm: list[list[Any]] | None,
    cache: Path | None,
    engine: Engine | None,
) -> None:
    """``policy``'s plans of every group of ``falls`` (one search per group, warm-started from
    ``warm``, cached), on ``engine`` when there are several searches to run, else here."""
    start = time.perf_counter()
    warm = warm if warm is not None else [None] * len(falls)
    searches = [policy.search_for(config, f, cache=cache, warm=w)
                for f, w in zip(falls, warm, strict=True)]  # fmt: skip
    todo = [(g, s) for g, s in enumerate(searches) if s is not None]
    if len(todo) == 1 or (todo and engine is None):
        for g, search in todo:  # in this process, a bar on the search's batches
            desc = f"{name}: search {g + 1}/{len(falls)} ({len(falls[g])} falls)"
            with Stage(desc, total=getattr(policy, "search_steps", 0), unit="batch") as bar:
                policy.store(search, search.run(bar.advance))
            print(f"{desc} done after {time.perf_counter() - start:.0f} s", flush=True)
    elif todo:
        desc = f"{name}: {len(todo)} searches ({sum(len(falls[g]) for g, _ in todo)} falls)"
        pending = [s for _, s in todo]
        keep = functools.partial(_keep_plans, policy, pending)  # each as its search ends
        engine.map(_run_search, pending, desc, unit="search", done=keep)
        print(f"{desc} done on {engine.where()} after {time.perf_counter() - start:.0f} s",
              flush=True)  # fmt: skip


def _search_again_where_beaten(
    name: str,
    policy: Any,
    env: FallEnv,
    groups: list[range],
    falls: list[list[Any]],
    later: list[str],
    episodes: dict[str, list[Episode]],
    cache: Path | None,
    engine: Engine | None,
) -> int:
    """A per-fall optimum (an agent with ``adopt``) searched before another search (the blind
    optimum, which starts from its plans) takes the later search's episode where it scores
    higher on the fall, then searches those falls again from every agent's episodes (the later
    one's among them): an open-loop history that is better on the fall bounds the optimum from
    below, wherever it was found (the blind optimum arrested 55 falls of the envelope that the
    sighted search alone did not). Returns how many plans were beaten."""
    beaten = []
    for g, f in zip(groups, falls, strict=True):
        candidates = [[episodes[n][i].actions for n in later] for i in g]
        beaten.append(policy.adopt(env.config, f, candidates))
    n = sum(len(b) for b in beaten)
    print(f"{name}: {n} of {sum(len(g) for g in groups)} plans beaten by {', '.join(later)}'s "
          "on their own fall, searched again from them", flush=True)  # fmt: skip
    if n:
        warm = warm_starts(episodes, len(episodes[name]))
        _search_again(name, policy, env.config, groups, falls, beaten, warm, cache, engine)
    return n


def _search_from_best(
    name: str,
    policy: Any,
    config: Any,
    groups: list[range],
    falls: list[list[Any]],
    warm: list[list[Any]],
    cache: Path,
    engine: Engine | None,
) -> None:
    """``reuse``: each group's best plans from earlier evaluations (``recall``), whatever they
    were warm-started from; where an episode of ``warm`` (this evaluation's agents) scores
    higher on its fall, the plan takes it and that fall is searched again from ``warm``, so
    the plans stay at least every agent's. Groups without remembered plans are searched."""
    recalled = [policy.recall(config, f, cache) for f in falls]
    fresh = [g for g, r in enumerate(recalled) if not r]
    search_groups(name, policy, config, [falls[g] for g in fresh],
                  [[warm[i] for i in groups[g]] for g in fresh], cache, engine)  # fmt: skip
    beaten = [policy.adopt(config, f, [warm[i] for i in g]) if r else []
              for g, f, r in zip(groups, falls, recalled, strict=True)]  # fmt: skip
    n = sum(len(b) for b in beaten)
    m = sum(len(g) for g, r in zip(groups, recalled, strict=True) if r)
    print(
        f"{name}: best plans of {sum(recalled)} of {len(falls)} groups recalled; {n} of their "
        f"{m} falls beaten by an agent's episode, searched again from them",
        flush=True,
    )
    if n:
        _search_again(name, policy, config, groups, falls, beaten, warm, cache, engine)


def _search_again(
    name: str,
    policy: Any,
    config: Any,
    groups: list[range],
    falls: list[list[Any]],
    beaten: list[list[int]],
    warm: list[list[Any]],
    cache: Path | None,
    engine: Engine | None,
) -> None:
    """Search the ``beaten`` falls of each group (indices into it) again from ``warm``."""
    again = [[g[j] for j in b] for g, b in zip(groups, beaten, strict=True) if b]
    again_falls = [[f[j] for j in b] for f, b in zip(falls, beaten, strict=True) if b]
    policy.forget([fall for f in again_falls for fall in f])
    search_groups(f"{name} (again)", policy, config, again_falls,
                  [[warm[i] for i in g] for g in again], cache, engine)  # fmt: skip


def _keep_plans(policy: Any, searches: list, i: int, plans: Any) -> None:
    """``Engine.map``'s ``done``: store search i's plans (and write its cache file) at once."""
    policy.store(searches[i], plans)


def _run_search(search: Any) -> Any:
    """A task of ``Engine.map``: one search's plans."""
    return search.run()
