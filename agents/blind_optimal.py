"""``blind_optimal``: per fall, the best a policy that does not see the ground can do.

Before the hands touch down nothing of the ground acts on the body, so a policy that does not
observe the ground plays the same torque history until touchdown on every ground of a fall start
(v0, the equations, the adhesion), whatever memory it has. ``optimal`` plans each fall for its
own ground; this agent plans one **prefix** shared by a sample of grounds and a **suffix** per
ground, played from the control step after the one the hands first touch in and indexed by the
steps since then (so that a prefix that lands a step earlier or later carries each ground's
suffix along).

The sample of one fall: its own ground and ``BlindCEM.companions`` grounds of each of the
envelope's three ground classes (soft, paper-like, stiff or damped; drawn as the envelope's cells
draw them, ``train.common.scenarios.draw_ground``), from a stream seeded by the fall start alone,
and the search draws from a stream seeded by the fall, so that a fall's plan depends neither on
the other falls searched with it nor on where it runs.
The search maximises the **mean return over the sample** (ForwardFall's return: -peak F_y / W,
the trunk penalty, the torque cost), the objective a policy trained over the envelope's grounds
maximises. The suffix is generous to the policy: it may depend on the ground from the first step
after touchdown, as if the ground were identified at once, more than any history can tell. So the
fall's plan (the shared prefix, then its own ground's suffix) is a reference a blind policy can
only approach; the fall's return under it is what the evaluation reports.

Search (``blind_optimise``): from the best of the exponential warm starts and ``warm`` (the
sequences the other agents played on the fall, each played open loop as prefix and as every
suffix), a broad CEM on open-loop plans at the knots chooses the basin (as ``optimal``'s first
stage); each ground's suffix is then the best of those sequences behind that prefix (each taken
on from the prefix's touchdown and from its own), refitted by a broad CEM ground by ground
(``refit_iterations``), and every ground takes the best of all the grounds' suffixes
(``exchange``, again every ``EXCHANGE_EVERY`` iterations and at the end); then
``iterations`` rounds of two kinds of candidates in one batch: ``prefix_population`` new
prefixes (smooth perturbations, behind the best suffixes), and ``suffix_population`` new
suffixes per ground (behind the best prefix, each ground ranked on its own). Means and spreads
are refitted to the elite with CMA-ES's logarithmic weights, as ``optimal``'s second stage. The
best so far is always kept, so the plan's objective is at least every warm start's, and every
number reported is the return of an episode played: playing the plan gives exactly its return.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agents.base import PAPER_IDS
from agents.optimal import (
    WARM_STARTS,
    _warm_start,
    as_played,
    as_step_plan,
    elite_weights,
    step_times,
)
from agents.planned import PlannedPolicy, load_arrays
from fallenv.core.rows import flag
from fallenv.envs import ForwardFallEnv
from fallenv.envs.batch import FallBatch
from fallenv.envs.paper import EnvConfig
from fallenv.envs.paper import ForwardFallScenario as Scenario
from fallenv.envs.paper.task import Out, TaskField
from fallenv.physics.paper.state import in_contact

GROUND_CLASSES = ("soft", "paper-like", "stiff or damped")
"""The envelope's ground classes a fall's sample draws from (``train.common.scenarios.GROUNDS``)."""
EXCHANGE_EVERY = 10
"""Iterations of the search between exchanges of the suffixes among the grounds."""
GROUND_SEED = 20_261_217
"""Seed of the grounds sampled besides each fall's own (with the fall start's digest)."""


@dataclass(frozen=True)
class BlindCEM:
    """Settings of the search. The defaults are the stated budget: twice its populations and
    iterations move the falls' own returns and peaks by less than 1 % on average, the sample's
    mean return by 2.9 % (``python train/blind_budget.py``; the README's "The blind
    optimum")."""

    companions: int = 2
    """grounds of each class sampled besides the fall's own (2: seven grounds per fall)."""
    coarse_population: int = 64
    """open-loop plans per fall and iteration of the first, broad stage."""
    coarse_iterations: int = 5
    """iterations of the first stage (it chooses the basin, as ``optimal``'s first stage)."""
    coarse_std: float = 0.3
    """first standard deviation of the first stage, at the knots."""
    refit_population: int = 32
    """suffixes per fall, ground and iteration of the broad refit of the suffixes."""
    refit_iterations: int = 10
    """iterations of the refit (whether a ground is arrested is decided after touchdown: a
    local search alone misses the suffixes that arrest, as ``train/blind_bound.py`` found)."""
    prefix_population: int = 24
    """new prefixes per fall and iteration."""
    suffix_population: int = 16
    """new suffixes per fall, ground and iteration."""
    iterations: int = 30
    """rounds of the search."""
    n_knots: int = 31
    """knots of the smooth perturbations over the episode (interpolated to every step)."""
    std: float = 0.05
    """first standard deviation of the perturbations (actions are in [-1, 1])."""
    elite_fraction: float = 0.25
    """share of each kind of candidate the means and spreads are refitted to."""
    seed: int = 0
    """seed of the sampling of candidates (with the fall's digest)."""
    ground_seed: int = GROUND_SEED
    """seed of the sampled grounds."""

    def __post_init__(self) -> None:
        """Every setting in its range, before any search."""
        ints = {"companions": 1, "coarse_population": 2, "coarse_iterations": 0,
                "refit_population": 2, "refit_iterations": 0, "prefix_population": 2,
                "suffix_population": 2, "iterations": 0, "n_knots": 2, "seed": 0,
                "ground_seed": 0}  # fmt: skip
        for name, low in ints.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise ValueError(f"blind_optimal {name} must be an integer, got {value!r}")
            if value < low:
                raise ValueError(f"blind_optimal {name} must be >= {low}, got {value}")
        for name, high in (("coarse_std", 2.0), ("std", 2.0), ("elite_fraction", 1.0)):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and 0.0 < value <= high):
                raise ValueError(f"blind_optimal {name} must be finite, > 0 and <= {high:g}, "
                                 f"got {value!r}")  # fmt: skip

    @property
    def n_grounds(self) -> int:
        """Grounds per fall: its own and the companions."""
        return 1 + self.companions * len(GROUND_CLASSES)

    def scaled(self, factor: float) -> BlindCEM:
        """The same search with ``factor`` times the populations and the iterations."""
        return dataclasses.replace(
            self,
            coarse_population=round(factor * self.coarse_population),
            coarse_iterations=round(factor * self.coarse_iterations),
            refit_population=round(factor * self.refit_population),
            refit_iterations=round(factor * self.refit_iterations),
            prefix_population=round(factor * self.prefix_population),
            suffix_population=round(factor * self.suffix_population),
            iterations=round(factor * self.iterations),
        )


def _start_digest(scenario: Scenario) -> int:
    """An integer of the fall start (v0, equations, adhesion): it seeds the fall's sample."""
    key = repr((float(scenario.v0).hex(), scenario.dynamics, bool(scenario.adhesive)))
    return int.from_bytes(hashlib.sha256(key.encode()).digest()[:8], "little")


def _fall_digest(scenario: Scenario) -> int:
    """An integer of the whole fall (its start and its ground): it seeds the fall's search."""
    key = repr((_start_digest(scenario), float(scenario.ground_stiffness).hex(),
                float(scenario.ground_damping).hex()))  # fmt: skip
    return int.from_bytes(hashlib.sha256(key.encode()).digest()[:8], "little")


def ground_sample(scenario: Scenario, cem: BlindCEM = BlindCEM()) -> list[Scenario]:
    """The fall's sample: the fall itself, then ``cem.companions`` falls from its start on
    grounds of each class (soft first), drawn from ``cem.ground_seed`` and the fall start."""
    from train.common.scenarios import draw_ground

    rng = np.random.default_rng([cem.ground_seed, _start_digest(scenario)])
    out = [scenario]
    for name in GROUND_CLASSES:
        for _ in range(cem.companions):
            k, b = draw_ground(rng, name)
            out.append(dataclasses.replace(scenario, ground_stiffness=k, ground_damping=b))
    return out


@dataclass(frozen=True)
class Played:
    """Episodes of candidates: ``returns[f, c, g]`` and ``arrested[f, c, g]`` of candidate c of
    fall f on ground g of its sample; ``switch[f, c]``: the first control step played from the
    suffix (the step after the one the hands first touch in; the episode's length if they never
    do), the same on every ground; ``steps[f]``: the environment steps played for fall f."""

    returns: np.ndarray
    arrested: np.ndarray
    switch: np.ndarray
    steps: np.ndarray


def shared_prefix_play(
    config: EnvConfig, samples: Sequence[Sequence[Scenario]], prefix: np.ndarray,
    suffix: np.ndarray | None = None,
) -> Played:  # fmt: skip
    """Play candidate c of fall f on every ground g of ``samples[f]`` (scenarios of one fall
    start): ``prefix[f, c, n]`` at control step n until the step the hands first touch in, then
    ``suffix[f, c, g, j]`` at the j-th step after it (j = n - switch; None: the prefix goes on,
    open loop). All episodes are stepped in one batch."""
    n_f, n_c, n_steps = prefix.shape
    n_g = len(samples[0])
    if suffix is not None and suffix.shape != (n_f, n_c, n_g, n_steps):
        raise ValueError(f"suffix must be {(n_f, n_c, n_g, n_steps)}, got {suffix.shape}")
    # environment ((f * n_g) + g) * n_c + c: each (fall, ground) a contiguous range
    batch = FallBatch(config, n_f * n_g * n_c)
    for f, sample in enumerate(samples):
        for g, scenario in enumerate(sample):
            first = (f * n_g + g) * n_c
            batch.start(range(first, first + n_c), scenario)
    pre = np.broadcast_to(prefix[:, None], (n_f, n_g, n_c, n_steps)).reshape(-1, n_steps)
    suf = pre if suffix is None else suffix.transpose(0, 2, 1, 3).reshape(-1, n_steps)
    n = n_f * n_g * n_c
    total, arrested = np.zeros(n), np.zeros(n, dtype=bool)
    length = np.zeros(n, dtype=np.int64)
    switch = np.full(n, n_steps, dtype=np.int64)
    running = np.arange(n)  # the episodes not yet ended, as the batch's rows
    sw = np.full(n, n_steps, dtype=np.int64)  # of the running rows
    rows = np.arange(n)
    for k in range(min(config.max_episode_steps, n_steps)):
        on = sw <= k
        j = np.where(on, k - sw, 0) if suffix is not None else np.full(len(sw), k)
        batch.step(np.where(on, suf[rows, j], pre[:, k]))
        length[running] += 1
        out = batch.out
        total[running] += out[:, Out.REWARD]
        ended = flag(out[:, Out.TERMINATED]) | flag(out[:, Out.TRUNCATED])
        arrested[running[ended]] = flag(batch.rows[ended, TaskField.ARRESTED])
        sw = np.where((sw == n_steps) & flag(batch.rows[:, TaskField.CONTACT]), k + 1, sw)
        switch[running] = sw
        if ended.all():
            break
        if ended.any():  # an ended episode is stepped no more
            keep = ~ended
            batch, pre, suf = batch.subset(keep), pre[keep], suf[keep]
            sw, running = sw[keep], running[keep]
            rows = np.arange(len(running))

    def per_candidate(x: np.ndarray) -> np.ndarray:
        return x.reshape(n_f, n_g, n_c).transpose(0, 2, 1)

    return Played(per_candidate(total), per_candidate(arrested), per_candidate(switch)[:, :, 0],
                  length.reshape(n_f, -1).sum(axis=1))  # fmt: skip


def after(plans: np.ndarray, switch: np.ndarray) -> np.ndarray:
    """Each plan (last axis: one action per control step) from its step ``switch`` on, its last
    action held: the suffix that plays it on past touchdown."""
    n = plans.shape[-1]
    j = np.minimum(switch[..., None] + np.arange(n), n - 1)
    return np.take_along_axis(plans, j, axis=-1)


@dataclass(frozen=True)
class BlindPlan:
    """A fall's blind plan: one action per control step until touchdown (``prefix``), then one
    per step after it (``suffix[j]`` at the j-th step from the one after touchdown: the fall's own
    ground's)."""

    prefix: np.ndarray
    suffix: np.ndarray
    episode_return: float
    """return of the plan on the fall's own ground."""
    objective: float
    """mean return of the shared prefix and each ground's suffix over the fall's sample."""
    ground_returns: np.ndarray
    """the return on each ground of the sample (the fall's own first): their mean is
    ``objective``."""
    steps: int = 0
    """environment steps the search played for this fall."""


def _smooth(z: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Values at knots spread over the episode (last axis), interpolated to every control step."""
    knots = np.linspace(0.0, times[-1], z.shape[-1])
    flat = z.reshape(-1, z.shape[-1])
    out = np.empty((len(flat), len(times)))
    for i, row in enumerate(flat):
        out[i] = np.interp(times, knots, row)
    return out.reshape(z.shape[:-1] + times.shape)


def _refit(cand: np.ndarray, z: np.ndarray, order: np.ndarray, w: np.ndarray, floor: float):
    """Weighted mean of the elite candidates and spread of their perturbations about zero, along
    axis 1 (``order``: their indices, best first, per leading index)."""
    idx = order.reshape(order.shape + (1,) * (cand.ndim - order.ndim))
    elite = np.take_along_axis(cand, idx, axis=1)
    elite_z = np.take_along_axis(z, idx, axis=1)
    wr = w.reshape((1, -1) + (1,) * (cand.ndim - 2))
    mean = (wr * elite).sum(axis=1)
    spread = np.sqrt((wr * elite_z**2).sum(axis=1))
    return mean, np.maximum(spread, floor)


def blind_optimise(
    config: EnvConfig,
    scenarios: Sequence[Scenario],
    cem: BlindCEM = BlindCEM(),
    warm: Sequence[Sequence[Sequence[float]]] | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[BlindPlan]:
    """The blind plan of each fall (all searched in one batch); ``progress(1)`` after each of
    the ``search_steps(cem)`` batches."""
    if getattr(config, "mode", "action") != "action":
        raise ValueError("the blind_optimal agent needs an action-mode environment")
    warm = [[] for _ in scenarios] if warm is None else [list(w) for w in warm]
    if len(warm) != len(scenarios):
        raise ValueError(f"warm must give sequences for {len(scenarios)} scenarios")
    tick = progress or (lambda n: None)
    # a stream per fall, seeded by the fall itself: its plan does not depend on the falls
    # searched with it (nor on where the search runs)
    rngs = [np.random.default_rng([cem.seed, _fall_digest(s)]) for s in scenarios]

    def normal(*shape: int) -> np.ndarray:
        return np.stack([r.standard_normal(shape) for r in rngs])

    times = step_times(config)
    n_f, n_g = len(scenarios), cem.n_grounds
    fall = np.arange(n_f)
    samples = [ground_sample(s, cem) for s in scenarios]
    spent = np.zeros(n_f, dtype=np.int64)

    def play(prefix: np.ndarray, suffix: np.ndarray | None = None) -> Played:
        played = shared_prefix_play(config, samples, prefix, suffix)
        spent[:] += played.steps
        return played

    # the warm starts: the exponential profiles and the sequences given, as played, open loop
    starts = [[as_played(_warm_start(config, s, times, *p)) for p in WARM_STARTS]
              + [as_played(as_step_plan(a, config)) for a in w]
              for s, w in zip(scenarios, warm, strict=True)]  # fmt: skip
    n_s = max(len(s) for s in starts)
    seqs = np.stack([[s[i % len(s)] for i in range(n_s)] for s in starts])  # (F, S, T)
    played = play(seqs)
    obj = played.returns.mean(axis=2)
    j = np.argmax(obj, axis=1)
    best_p, best_obj = seqs[fall, j], obj[fall, j]
    tick(1)
    # first stage: CEM on open-loop plans at the knots, broad, to choose the basin
    knot_times = np.linspace(0.0, times[-1], cem.n_knots)
    n_c = cem.coarse_population
    n_e = max(2, round(cem.elite_fraction * n_c))
    mean = np.stack([np.interp(knot_times, times, p) for p in best_p])
    std = np.full_like(mean, cem.coarse_std)
    for _ in range(cem.coarse_iterations):
        knots = mean[:, None] + std[:, None] * normal(n_c, cem.n_knots)
        cand = as_played(_smooth(knots, times))
        cand[:, 0] = best_p
        obj = play(cand).returns.mean(axis=2)
        order = np.argsort(-obj, axis=1)
        i = order[:, 0]
        better = obj[fall, i] > best_obj
        best_p[better] = cand[better, i[better]]
        best_obj[better] = obj[better, i[better]]
        elite = np.take_along_axis(knots, order[:, :n_e, None], axis=1)
        mean, std = elite.mean(axis=1), np.maximum(elite.std(axis=1), 0.1 * cem.std)
        tick(1)
    # each ground's suffix: the best, behind that prefix, of the warm starts and the plan, each
    # from the prefix's touchdown on and from its own
    seqs = np.concatenate([seqs, best_p[:, None]], axis=1)
    own = play(seqs).switch  # (F, S + 1): where each sequence touches down, open loop
    sw = own[:, -1]  # the prefix's
    shifted = np.concatenate([after(seqs, np.repeat(sw[:, None], n_s + 1, axis=1)),
                              after(seqs, own)], axis=1)  # fmt: skip
    n_k = shifted.shape[1]
    played = play(np.repeat(best_p[:, None], n_k, axis=1),
                  np.repeat(shifted[:, :, None], n_g, axis=2))  # fmt: skip
    g_best = np.argmax(played.returns, axis=1)  # (F, G)
    best_s = shifted[fall[:, None], g_best]  # (F, G, T)
    best_r = np.take_along_axis(played.returns, g_best[:, None], axis=1)[:, 0]  # (F, G)
    # the suffixes' broad refit behind that prefix, ground by ground, at the knots
    n_r = cem.refit_population
    e_r = max(2, round(cem.elite_fraction * n_r))
    mean = np.stack([[np.interp(knot_times, times, x) for x in f] for f in best_s])  # (F, G, K)
    std = np.full_like(mean, cem.coarse_std)
    for _ in range(cem.refit_iterations):
        knots = mean[:, None] + std[:, None] * normal(n_r, n_g, cem.n_knots)
        cand = as_played(_smooth(knots, times))  # (F, R, G, T)
        cand[:, 0] = best_s
        r = play(np.repeat(best_p[:, None], n_r, axis=1), cand).returns  # (F, R, G)
        order = np.argsort(-r, axis=1)
        top = np.take_along_axis(r, order[:, :1], axis=1)[:, 0]
        better = top > best_r
        new_s = np.take_along_axis(cand, order[:, :1, :, None], axis=1)[:, 0]
        best_s = np.where(better[..., None], new_s, best_s)
        best_r = np.where(better, top, best_r)
        elite = np.take_along_axis(knots, order[:, :e_r, :, None], axis=1)
        mean, std = elite.mean(axis=1), np.maximum(elite.std(axis=1), 0.1 * cem.std)
        tick(1)

    def exchange() -> None:
        """Each ground's suffix: the best of every ground's best suffix behind the best prefix
        (a suffix that arrests one soft ground often arrests another, which a local search from
        that ground's own suffix may not reach)."""
        nonlocal best_s, best_r
        cand = np.repeat(best_s[:, :, None], n_g, axis=2)  # cand[f, h, g]: ground h's suffix
        r = play(np.repeat(best_p[:, None], n_g, axis=1), cand).returns  # (F, H, G)
        h = np.argmax(r, axis=1)  # (F, G)
        top = np.take_along_axis(r, h[:, None], axis=1)[:, 0]
        better = top > best_r
        best_s = np.where(better[..., None], best_s[fall[:, None], h], best_s)
        best_r = np.where(better, top, best_r)

    exchange()
    n_p, n_q = cem.prefix_population, cem.suffix_population
    e_p, e_q = max(2, round(cem.elite_fraction * n_p)), max(2, round(cem.elite_fraction * n_q))
    w_p, w_q = elite_weights(e_p, "log"), elite_weights(e_q, "log")
    mp, ms = best_p.copy(), best_s.copy()
    sp = np.full((n_f, cem.n_knots), cem.std)
    ss = np.full((n_f, n_g, cem.n_knots), cem.std)
    for it in range(cem.iterations):
        zp = normal(n_p, cem.n_knots) * sp[:, None]
        zq = normal(n_q, n_g, cem.n_knots) * ss[:, None]
        cp = as_played(mp[:, None] + _smooth(zp, times))  # (F, P, T)
        cq = as_played(ms[:, None] + _smooth(zq, times))  # (F, Q, G, T)
        cp[:, 0], cq[:, 0] = best_p, best_s
        # one batch: the new prefixes before the best suffixes, the best prefix before the new
        # suffixes
        prefix = np.concatenate([cp, np.repeat(best_p[:, None], n_q, axis=1)], axis=1)
        suffix = np.concatenate([np.repeat(best_s[:, None], n_p, axis=1), cq], axis=1)
        played = play(prefix, suffix)
        r_p, r_q = played.returns[:, :n_p], played.returns[:, n_p:]  # (F, P, G), (F, Q, G)
        # suffixes: ground by ground, behind the best prefix
        q_order = np.argsort(-r_q, axis=1)  # (F, Q, G)
        top = np.take_along_axis(r_q, q_order[:, :1], axis=1)[:, 0]  # (F, G)
        new_s = np.take_along_axis(cq, q_order[:, :1, :, None], axis=1)[:, 0]
        better = top > best_r
        s_after = np.where(better[..., None], new_s, best_s)
        r_after = np.where(better, top, best_r)
        # prefixes, with the suffixes they were played with
        obj_p = r_p.mean(axis=2)
        p_order = np.argsort(-obj_p, axis=1)
        i_best = p_order[:, 0]
        take_p = obj_p[fall, i_best] > r_after.mean(axis=1)
        for f in range(n_f):
            if take_p[f]:
                best_p[f], best_r[f] = cp[f, i_best[f]], r_p[f, i_best[f]]
            else:
                best_s[f], best_r[f] = s_after[f], r_after[f]
        mp, sp = _refit(cp, zp, p_order[:, :e_p], w_p, 0.1 * cem.std)
        ms, ss = _refit(cq, zq, q_order[:, :e_q], w_q, 0.1 * cem.std)
        if (it + 1) % EXCHANGE_EVERY == 0 or it + 1 == cem.iterations:
            exchange()
        tick(1)
    return [BlindPlan(best_p[f], best_s[f, 0], float(best_r[f, 0]), float(best_r[f].mean()),
                      best_r[f].copy(), int(spent[f])) for f in range(n_f)]  # fmt: skip


def search_steps(cem: BlindCEM) -> int:
    """The batches of episodes ``blind_optimise`` plays (its ``progress`` calls)."""
    return 1 + cem.coarse_iterations + cem.refit_iterations + cem.iterations


@dataclass(frozen=True)
class BlindSearch:
    """One batch search still to run (``BlindOptimalPolicy.search_for``); it pickles, so it can
    run in another process or on another machine (``train.common.cluster``)."""

    config: EnvConfig
    scenarios: list
    cem: BlindCEM
    warm: list | None
    path: Path | None

    def run(self, progress: Callable[[int], None] | None = None) -> list[BlindPlan]:
        return blind_optimise(self.config, self.scenarios, self.cem, self.warm, progress)


NAMES = ("prefix", "suffix", "returns", "objectives", "ground_returns", "steps")
"""The arrays of a cache file, in ``BlindPlan``'s order."""


def _cached(path: Path, n: int) -> list[BlindPlan] | None:
    """The plans of a cache file, or None if there is none, it is damaged or it is not of n."""
    d = load_arrays(path, NAMES)
    if d is None or set(d) != set(NAMES) or any(len(a) != n for a in d.values()):
        return None
    return [BlindPlan(p, s, float(r), float(o), g, int(k))
            for p, s, r, o, g, k in zip(*(d[k] for k in NAMES), strict=True)]  # fmt: skip


class BlindOptimalPolicy(PlannedPolicy):
    """Plays the blind plan of the current fall open loop: its prefix until the hands touch,
    its suffix from the next control step on. Plans are searched and cached as ``optimal``'s
    (``agents.planned.PlannedPolicy``)."""

    name = "blind_optimal"
    envs = PAPER_IDS

    def __init__(self, cem: BlindCEM | None = None, **cem_kwargs) -> None:
        super().__init__()
        self.cem = cem or BlindCEM(**cem_kwargs)
        self._plan: BlindPlan | None = None
        self._env: ForwardFallEnv | None = None
        self._step = 0
        self._switch: int | None = None

    @property
    def search_steps(self) -> int:
        return search_steps(self.cem)

    def _search(self, config: EnvConfig, todo: list, warm: list | None,
                path: Path | None) -> BlindSearch:  # fmt: skip
        return BlindSearch(config, todo, self.cem, warm, path)

    @staticmethod
    def _arrays(plans: Sequence[BlindPlan]) -> dict[str, np.ndarray]:
        return {
            "prefix": np.stack([p.prefix for p in plans]),
            "suffix": np.stack([p.suffix for p in plans]),
            "returns": np.array([p.episode_return for p in plans]),
            "objectives": np.array([p.objective for p in plans]),
            "ground_returns": np.stack([p.ground_returns for p in plans]),
            "steps": np.array([p.steps for p in plans], dtype=np.int64),
        }

    _plans_of = staticmethod(_cached)

    def reset(self, env: ForwardFallEnv) -> None:
        """Find (or recall) the plan of the fall ``env`` just began."""
        self._env = env
        self.prepare(env.config, [env.scenario])
        self._plan = self.plan(env.scenario)
        self._step = 0
        self._switch = None

    def act(self, obs: np.ndarray) -> np.ndarray:
        if self._env is None or self._plan is None:
            raise RuntimeError("call reset(env) after env.reset() before act()")
        # the hands' contact after the last step, read from the state as the search reads it
        if self._switch is None and in_contact(self._env.row):
            self._switch = self._step
        if self._switch is None:
            a = self._plan.prefix[min(self._step, len(self._plan.prefix) - 1)]
        else:
            a = self._plan.suffix[min(self._step - self._switch, len(self._plan.suffix) - 1)]
        self._step += 1
        return np.array([a], dtype=np.float32)
