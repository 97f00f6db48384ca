"""``optimal``: a per-scenario open-loop torque history found by the cross-entropy method.

The environment is deterministic given its scenario, so an open-loop torque history is as good as
any feedback policy on that scenario: the best history found bounds from below what PPO can reach
(up to the search's own gap), which gives PPO an optimality gap.

Parametrisation: the action is piecewise linear in time between ``n_knots`` knots spread evenly
over [0, ``horizon``] s and held at the last knot's value after it. The cross-entropy method
(CEM) samples ``population`` knot vectors from a diagonal Gaussian, scores each by the episode
return of ``ForwardFall-v0`` (the same reward PPO maximises: -peak F_y / W, the trunk-impact
penalty and the torque cost), refits the Gaussian to the best ``elite_fraction`` and repeats for
``iterations``. The first mean is the torque history of the ``exponential`` policy on the scenario
and of a few other exponential profiles, whichever scores best on the scenario (so the search
starts at least as well as the paper's profile), and the best candidate so far is always kept.
All candidates of all scenarios are stepped together in one ``fallenv.envs.batch.FallBatch``.

Any registered environment with a batched engine: an action of A values is A histories on the
same knots (ForwardFall-v0: A = 1, the shoulder torque; ForwardFallElbow-v0: the two net
activations or the four excitations). The exponential warm starts are the paper model's; in
another model the search starts from what the other agents played (``warm``), or from zero.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agents.base import PAPER_IDS
from agents.planned import PlannedPolicy, load_arrays
from agents.strategies import ELBOW_IDS
from fallenv.core.rows import flag
from fallenv.envs import ForwardFallEnv
from fallenv.envs.arguments import Config
from fallenv.envs.batch import FallBatch
from fallenv.envs.paper import EnvConfig
from fallenv.envs.spec import FallScenario


@dataclass(frozen=True)
class CEMConfig:
    """Settings of the search (its cost per fall: the README's "Learning fall arrest").

    The defaults spend most of the search in the second stage, whose weighted refits move a
    plan further per environment step: against the settings before 0.3 (40 knot iterations, 10
    of the second stage, its elite averaged equally; ``LEGACY``) they play 3.1 times fewer
    environment steps per fall for an optimum within 0.5 % of theirs (``python
    train/search_cost.py``; the numbers: the README's "The optimum's cost").
    """

    n_knots: int = 31
    """knots of the piecewise-linear torque history (every 50 ms)."""
    horizon: float = 1.5
    """s, time of the last knot; the action is held after it."""
    population: int = 128
    """candidate histories per scenario and iteration."""
    iterations: int = 5
    """CEM iterations (enough to choose the basin; the second stage does the rest)."""
    elite_fraction: float = 0.125
    """share of the population the Gaussian is refitted to."""
    init_std: float = 0.3
    """standard deviation of the first Gaussian (actions are in [-1, 1])."""
    min_std: float = 0.02
    """floor of the standard deviation, so the search never collapses."""
    seed: int = 0
    """seed of the sampling."""
    fine_population: int = 64
    """candidates per scenario and iteration of the second, per-control-step stage."""
    fine_iterations: int = 20
    """iterations of the second stage (0: none)."""
    fine_std: float = 0.05
    """standard deviation of its smooth perturbations (31 knots, interpolated) at the start."""
    fine_weights: str = "log"
    """how the second stage refits its mean and spread to the elite: "log", weights falling with
    the logarithm of the rank as in CMA-ES (Hansen 2016, arXiv:1604.00772, eq. 49); "equal",
    the elite's plain mean and spread (the search before 0.3)."""
    exchange_every: int = 0
    """second-stage iterations between exchanges of the best plans among the falls searched
    together (0: none). In an exchange every fall plays every other fall's best plan and
    takes it where it scores higher, its search then centred there; with exchanges, one comes
    before the first iteration and one after the last. Each costs one episode per other fall."""

    def __post_init__(self) -> None:
        """Every setting in its range, before any search (a NaN init_std failed mid-search and
        elite_fraction=5 was accepted)."""
        bounds = {
            "n_knots": (2, None), "population": (2, None), "iterations": (1, None),
            "fine_population": (2, None), "fine_iterations": (0, None), "seed": (0, 2**32 - 1),
            "exchange_every": (0, None),
        }  # fmt: skip
        for name, (low, high) in bounds.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise ValueError(f"cem {name} must be an integer, got {value!r}")
            if value < low or (high is not None and value > high):
                top = "" if high is None else f", <= {high}"
                raise ValueError(f"cem {name} must be >= {low}{top}, got {value}")
        positive = {"horizon": None, "elite_fraction": 1.0, "init_std": 2.0, "min_std": 2.0,
                    "fine_std": 2.0}  # fmt: skip
        for name, high in positive.items():
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0.0 and (high is None or value <= high)):
                top = "" if high is None else f" and <= {high:g}"
                raise ValueError(f"cem {name} must be finite, > 0{top}, got {value!r}")
        if self.fine_weights not in FINE_WEIGHTS:
            allowed = ", ".join(FINE_WEIGHTS)
            raise ValueError(
                f"cem fine_weights must be one of {allowed}, got {self.fine_weights!r}"
            )


FINE_WEIGHTS = ("log", "equal")
LEGACY = {"iterations": 40, "fine_iterations": 10, "fine_weights": "equal"}
"""The settings before 0.3 (with the other defaults): ``CEMConfig(**LEGACY)``."""


def elite_weights(n_elite: int, kind: str) -> np.ndarray:
    """Recombination weights of the ``n_elite`` best candidates, best first, summing to 1."""
    if kind == "equal":
        return np.full(n_elite, 1.0 / n_elite)
    w = np.log(n_elite + 0.5) - np.log(np.arange(1, n_elite + 1))
    return w / w.sum()


def _cached_plans(path: Path, n: int) -> list[Plan] | None:
    """The plans of a cache file, or None if there is none, it is damaged or it is not of n."""
    d = load_arrays(path, ("knots", "knot_times", "returns", "steps"))
    if d is None or not {"knots", "knot_times", "returns"} <= set(d):
        return None
    knots, times, returns = d["knots"], d["knot_times"], d["returns"]
    steps = d.get("steps", np.zeros(len(returns), np.int64))
    if len(knots) != n or len(returns) != n:
        return None
    return [Plan(k, times, float(r), int(n)) for k, r, n in zip(knots, returns, steps, strict=True)]


@dataclass(frozen=True)
class Search:
    """One batch search still to run (``OptimalPolicy.search_for``): what ``optimise`` takes,
    and the cache file its plans go to. It pickles, so it can run in another process or on
    another machine (``train.common.cluster``)."""

    config: Config
    scenarios: list
    cem: CEMConfig
    warm: list | None
    path: Path | None

    def run(self, progress: Callable[[int], None] | None = None) -> list[Plan]:
        """The plans, by ``optimise``."""
        return optimise(self.config, self.scenarios, self.cem, self.warm, progress)


@dataclass(frozen=True)
class Plan:
    """The best action history found for one scenario."""

    knots: np.ndarray
    """actions at the knot times: (n_knots, A) for an action of A values."""
    knot_times: np.ndarray
    """s, times of the knots."""
    episode_return: float
    """return of the plan (higher is better)."""
    steps: int = 0
    """environment steps the search played for this fall (its cost; 0 if not known)."""

    def action(self, t: float) -> np.ndarray:
        """The A values of the action at time t (s), interpolated as the search played them."""
        return _actions_at(self.knots.reshape(1, len(self.knot_times), -1), self.knot_times, t)[0]


def action_size(config: Config) -> int:
    """Values of an action in the environment of ``config``."""
    return config.engine().action_size


def _outputs(config: Config):
    return type(config).spec.engine.outputs


def _actions_at(knots: np.ndarray, knot_times: np.ndarray, t: float) -> np.ndarray:
    """Actions of every candidate (rows of ``knots``, each (n_knots, A)) at time t, by linear
    interpolation."""
    if t >= knot_times[-1]:
        return knots[:, -1]
    j = int(np.searchsorted(knot_times, t, side="right")) - 1
    w = (t - knot_times[j]) / (knot_times[j + 1] - knot_times[j])
    return (1.0 - w) * knots[:, j] + w * knots[:, j + 1]


def episode_returns(
    config: Config,
    scenarios: Sequence[FallScenario],
    knots: np.ndarray,
    knot_times: np.ndarray,
    steps: np.ndarray | None = None,
) -> np.ndarray:
    """Returns of candidate histories: ``knots[s, j]`` is candidate j of scenario s, its
    actions at the knot times, (n_knots,) or (n_knots, A). ``steps[s]`` (if given) gains the
    environment steps played for scenario s."""
    n_s, n_c, n_k = knots.shape[:3]
    Out = _outputs(config)
    batch = FallBatch(config, n_s * n_c)
    for s, scenario in enumerate(scenarios):
        batch.start(range(s * n_c, (s + 1) * n_c), scenario)
    flat = knots.reshape(n_s * n_c, n_k, -1)
    total = np.zeros(n_s * n_c)
    running = np.arange(n_s * n_c)  # the candidates still falling, as the batch's rows
    length = np.zeros(n_s * n_c, dtype=np.int64)
    for k in range(config.max_episode_steps):
        # rounded as a policy hands them over, so that playing the plan replays these actions
        batch.step(as_played(_actions_at(flat, knot_times, k * config.control_dt)))
        length[running] += 1
        out = batch.out
        total[running] += out[:, Out.REWARD]
        ended = flag(out[:, Out.TERMINATED]) | flag(out[:, Out.TRUNCATED])
        if ended.all():
            break
        if ended.any():
            # Candidates whose fall has ended are stepped no more (they were 60 % of a
            # search's row-steps); the others go on in a batch of their own, each row as before.
            keep = ~ended
            batch, flat, running = batch.subset(keep), flat[keep], running[keep]
    if steps is not None:
        steps += length.reshape(n_s, n_c).sum(axis=1)
    return total.reshape(n_s, n_c)


WARM_STARTS = ((13.5, 4.0), (0.0, 12.0), (10.0, 8.0), (30.0, 4.0))
"""(phi_Arm in deg, lam in 1/s) of the exponential profiles the search starts from."""


def _warm_start(
    config: EnvConfig,
    scenario: FallScenario,
    knot_times: np.ndarray,
    arm_angle_deg: float,
    lam: float,
) -> np.ndarray:
    """An ``exponential`` policy's actions on the scenario, sampled at the knot times."""
    from agents.exponential import ExponentialPolicy

    env = ForwardFallEnv(**config.kwargs())
    obs, _ = env.reset(seed=0, options=scenario.options())
    policy = ExponentialPolicy(arm_angle_deg=arm_angle_deg, lam=lam)
    policy.reset(env)
    times, actions = [], []
    for _ in range(config.max_episode_steps):
        times.append(env.state.t)
        a = policy.act(obs)
        actions.append(float(a[0]))
        obs, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            break
    return np.interp(knot_times, times, actions)


def step_times(config: Config) -> np.ndarray:
    """s, the time of every control step of an episode: knots there replay actions exactly."""
    return np.arange(config.max_episode_steps) * config.control_dt


def as_step_plan(actions: Sequence, config: Config) -> np.ndarray:
    """An episode's actions (one per control step, as played: floats, or lists of A values) as
    knots at ``step_times``, (n_steps,) or (n_steps, A), the last action held to ``t_max``."""
    a = np.asarray(actions, dtype=np.float64)
    if a.size == 0:
        raise ValueError("actions must hold at least one action")
    a = a.reshape(len(a), -1)
    n = config.max_episode_steps
    held = np.repeat(a[min(len(a), n) - 1][None], max(n - len(a), 0), axis=0)
    plan = np.concatenate([a[:n], held])
    return plan[:, 0] if plan.shape[1] == 1 else plan


def _interp(times: np.ndarray, knot_times: np.ndarray, plan: np.ndarray) -> np.ndarray:
    """``plan`` (knots at ``knot_times``, trailing action values) at ``times``."""
    if plan.ndim == 1:
        return np.interp(times, knot_times, plan)
    return np.stack([np.interp(times, knot_times, plan[:, a]) for a in range(plan.shape[1])], 1)


def optimise(
    config: Config,
    scenarios: Sequence[FallScenario],
    cem: CEMConfig = CEMConfig(),
    warm: Sequence[Sequence[Sequence[float]]] | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[Plan]:
    """The best plan found for each scenario, all scenarios searched together.

    ``progress(1)`` is called after each of the search's ``search_steps(cem)`` batches of
    episodes (the warm starts', then every iteration's).

    Two stages: CEM over ``n_knots`` knots from the best of the exponential warm starts (and of
    ``warm`` sampled at the knots), then CEM at the resolution of the control step, around the
    best of the first stage's plan and the ``warm`` action sequences played exactly (``warm[s]``:
    sequences of per-step actions of scenario s, e.g. PPO's episodes), with smooth
    perturbations. The best candidate so far is always kept, so the result's return is at least
    that of every warm start.
    """
    if getattr(config, "mode", "action") != "action":
        raise ValueError("the optimal agent needs an action-mode environment")
    size = action_size(config)
    shape = () if size == 1 else (size,)  # the paper's plans keep their 1-D layout
    warm = [[] for _ in scenarios] if warm is None else [list(w) for w in warm]
    if len(warm) != len(scenarios):
        raise ValueError(f"warm must give sequences for {len(scenarios)} scenarios")
    rng = np.random.default_rng(cem.seed)
    knot_times = np.linspace(0.0, cem.horizon, cem.n_knots)
    n_s, n_c = len(scenarios), cem.population
    n_elite = max(2, round(cem.elite_fraction * n_c))
    fine_times = step_times(config)
    warm_plans = [[as_played(as_step_plan(a, config)) for a in w] for w in warm]
    profiles = WARM_STARTS if isinstance(config, EnvConfig) else ()
    n_starts = max(len(profiles) + max(len(w) for w in warm_plans), 1)
    zero = np.zeros((cem.n_knots, *shape))
    starts = np.stack(
        [
            _pad(
                [_warm_start(config, s, knot_times, *w) for w in profiles]
                + [_interp(knot_times, fine_times, p) for p in warm_plans[i]]
                or [zero],
                n_starts,
            )
            for i, s in enumerate(scenarios)
        ]
    )
    tick = progress or (lambda n: None)
    spent = np.zeros(n_s, dtype=np.int64)
    start_returns = episode_returns(config, scenarios, starts, knot_times, spent)
    tick(1)
    mean = starts[np.arange(n_s), np.argmax(start_returns, axis=1)]
    std = np.full_like(mean, cem.init_std)
    best = mean.copy()
    best_return = start_returns.max(axis=1)
    for _ in range(cem.iterations):
        z = rng.standard_normal((n_s, n_c, cem.n_knots, *shape))
        cand = mean[:, None] + std[:, None] * z
        cand[:, 0] = best  # the best so far is always among the candidates
        cand = as_played(cand)
        returns = episode_returns(config, scenarios, cand, knot_times, spent)
        order = _keep_best(cand, returns, best, best_return)
        elite = np.take_along_axis(cand, _along(order[:, :n_elite], cand), axis=1)
        mean = elite.mean(axis=1)
        std = np.maximum(elite.std(axis=1), cem.min_std)
        tick(1)
    if cem.fine_iterations <= 0 and not any(warm_plans) and not cem.exchange_every:
        return [Plan(best[s], knot_times, float(best_return[s]), int(spent[s])) for s in range(n_s)]
    # the second stage plays the warm sequences exactly (not at the knots): with no iterations too
    return _refine(config, scenarios, cem, rng, knot_times, best, best_return, warm_plans, tick,
                   spent)  # fmt: skip


def search_steps(cem: CEMConfig) -> int:
    """The batches of episodes ``optimise`` plays (its ``progress`` calls)."""
    return 1 + cem.iterations + max(cem.fine_iterations, 0) + n_exchanges(cem)


def n_exchanges(cem: CEMConfig) -> int:
    """The exchanges of the second stage (``CEMConfig.exchange_every``): before every
    ``exchange_every``-th iteration from the first, and after the last."""
    if not cem.exchange_every:
        return 0
    return -(-max(cem.fine_iterations, 0) // cem.exchange_every) + 1


def _exchange(
    config: Config,
    scenarios: Sequence[FallScenario],
    best: np.ndarray,
    best_return: np.ndarray,
    times: np.ndarray,
    spent: np.ndarray,
) -> np.ndarray:
    """Every scenario plays every other scenario's best plan (per-step actions at ``times``);
    ``best`` and ``best_return`` take the highest-scoring one where it beats the scenario's
    own (in place). Returns which scenarios took one.

    Falls of one cell differ by little (a stumble speed), and a search often settles in a
    different landing for each (the elbow model's kneeling falls: a stiff arm at 1550 N for
    some, a yielding elbow at 700-1200 N for their neighbours); a neighbour's plan, played
    open loop as it is, is a candidate like any other and carries the better landing across."""
    n_s = len(scenarios)
    if n_s < 2:
        return np.zeros(n_s, dtype=bool)
    others = np.stack([np.delete(best, s, axis=0) for s in range(n_s)])
    returns = episode_returns(config, scenarios, others, times, spent)
    j = np.argmax(returns, axis=1)
    top = returns[np.arange(n_s), j]
    took = top > best_return
    best[took] = others[took, j[took]]
    best_return[took] = top[took]
    return took


def _keep_best(
    cand: np.ndarray, returns: np.ndarray, best: np.ndarray, best_return: np.ndarray
) -> np.ndarray:
    """Candidates of each scenario ranked by return (best first); ``best`` and ``best_return``
    take any candidate better than the best so far (in place)."""
    order = np.argsort(-returns, axis=1)
    idx = np.arange(cand.shape[0])
    improved = returns[idx, order[:, 0]] > best_return
    best[improved] = cand[idx[improved], order[improved, 0]]
    best_return[improved] = returns[idx[improved], order[improved, 0]]
    return order


def _along(order: np.ndarray, like: np.ndarray) -> np.ndarray:
    """``order`` (scenarios x candidates) with axes to index ``like`` along its axis 1."""
    return order.reshape(order.shape + (1,) * (like.ndim - 2))


def as_played(actions: np.ndarray) -> np.ndarray:
    """Actions clipped into [-1, 1] and rounded to float32, the type the policy hands the
    environment, so a plan's return is the return of playing it."""
    return np.clip(actions, -1.0, 1.0).astype(np.float32).astype(np.float64)


def _pad(rows: list[np.ndarray], n: int) -> list[np.ndarray]:
    """``rows`` repeated up to ``n`` (scenarios with fewer warm starts than others)."""
    return [rows[i % len(rows)] for i in range(n)]


def _refine(
    config: Config,
    scenarios: Sequence[FallScenario],
    cem: CEMConfig,
    rng: np.random.Generator,
    knot_times: np.ndarray,
    best_knots: np.ndarray,
    best_return: np.ndarray,
    warm_plans: list[list[np.ndarray]],
    tick: Callable[[int], None],
    spent: np.ndarray,
) -> list[Plan]:
    """The second stage: CEM on one action per control step around the best plan so far.

    Perturbations are smooth (Gaussian values at ``n_knots`` knots over the whole episode,
    interpolated to every step) so that a few dozen candidates move a 300-dimensional plan
    usefully; the mean and a per-knot spread are refitted to the elite.
    """
    times = step_times(config)
    n_s, n_c = len(scenarios), cem.fine_population
    n_elite = max(2, round(cem.elite_fraction * n_c))
    best = np.stack([_interp(times, knot_times, k) for k in best_knots])
    shape = best.shape[2:]
    for s, plans in enumerate(warm_plans):
        if plans:
            returns = episode_returns(config, [scenarios[s]], np.stack(plans)[None], times,
                                      spent[s : s + 1])[0]  # fmt: skip
            j = int(np.argmax(returns))
            if returns[j] > best_return[s]:
                best[s], best_return[s] = plans[j], returns[j]
    noise_times = np.linspace(0.0, times[-1], cem.n_knots)
    mean = best.copy()
    std = np.full((n_s, cem.n_knots, *shape), cem.fine_std)
    w = elite_weights(n_elite, cem.fine_weights)
    for k in range(cem.fine_iterations):
        if cem.exchange_every and k % cem.exchange_every == 0:
            took = _exchange(config, scenarios, best, best_return, times, spent)
            # the search goes on around the plan taken, with the first spread
            mean[took], std[took] = best[took], cem.fine_std
            tick(1)
        z = rng.standard_normal((n_s, n_c, cem.n_knots, *shape)) * std[:, None]
        noise = np.stack([[_interp(times, noise_times, zz) for zz in zs] for zs in z])
        cand = as_played(mean[:, None] + noise)
        cand[:, 0] = best
        returns = episode_returns(config, scenarios, cand, times, spent)
        order = _keep_best(cand, returns, best, best_return)
        elite = np.take_along_axis(cand, _along(order[:, :n_elite], cand), axis=1)
        elite_z = np.take_along_axis(z, _along(order[:, :n_elite], z), axis=1)
        if cem.fine_weights == "equal":  # as before 0.3, to the bit
            mean, spread = elite.mean(axis=1), elite_z.std(axis=1)
        else:  # the spread about zero, the perturbations' own centre
            wr = _along(w[None], elite)
            mean, spread = (wr * elite).sum(axis=1), np.sqrt((wr * elite_z**2).sum(axis=1))
        std = np.maximum(spread, 0.1 * cem.fine_std)
        tick(1)
    if cem.exchange_every:
        _exchange(config, scenarios, best, best_return, times, spent)
        tick(1)
    return [Plan(best[s], times, float(best_return[s]), int(spent[s])) for s in range(n_s)]


class OptimalPolicy(PlannedPolicy):
    """Plays the CEM plan of the current scenario open loop.

    Plans are cached by scenario (``agents.planned.PlannedPolicy``); ``prepare(config,
    scenarios)`` searches many scenarios in one batch before an evaluation, otherwise ``reset``
    searches the new scenario alone. Besides the ``warm`` sequences, the paper model's search
    starts from the exponential profiles.
    """

    name = "optimal"
    envs = PAPER_IDS + ELBOW_IDS

    def __init__(self, cem: CEMConfig | None = None, **cem_kwargs) -> None:
        super().__init__()
        self.cem = cem or CEMConfig(**cem_kwargs)
        self._plan: Plan | None = None
        self._env: ForwardFallEnv | None = None
        self._step = 0

    @property
    def search_steps(self) -> int:
        """The ``progress`` calls of one search (``search_steps``)."""
        return search_steps(self.cem)

    def _search(self, config: Config, todo: list, warm: list | None, path: Path | None) -> Search:
        return Search(config, todo, self.cem, warm, path)

    @staticmethod
    def _arrays(plans: Sequence[Plan]) -> dict[str, np.ndarray]:
        # plans of one file share their knot times: where a first-stage plan (on its knots)
        # meets per-step ones (``remember``), it is written at the control steps it plays
        times = max((p.knot_times for p in plans), key=len)
        return {
            "knots": np.stack(
                [
                    p.knots
                    if np.array_equal(p.knot_times, times)
                    else _interp(times, p.knot_times, p.knots)
                    for p in plans
                ]
            ),
            "knot_times": times,
            "returns": np.array([p.episode_return for p in plans]),
            "steps": np.array([p.steps for p in plans], dtype=np.int64),
        }

    _plans_of = staticmethod(_cached_plans)

    def adopt(
        self,
        config: Config,
        scenarios: Sequence[FallScenario],
        candidates: Sequence[Sequence[Sequence[float]]],
    ) -> list[int]:
        """Take, for each scenario, the best of ``candidates[i]`` (action sequences as played,
        one action per control step, e.g. another search's episodes on it) in place of its plan
        where it scores higher, so that the plan stays the best known for its fall; the plan's
        return is the candidate's, played here exactly. The plans must be known (``prepare``).
        Returns the indices of the scenarios whose plan was replaced."""
        if len(candidates) != len(scenarios):
            raise ValueError(f"candidates must give sequences for {len(scenarios)} scenarios")
        times = step_times(config)
        todo = [i for i, seqs in enumerate(candidates) if seqs]
        if not todo:
            return []
        n = max(len(candidates[i]) for i in todo)
        # all scenarios in one batch (each row steps as it would alone), padded to n candidates
        cand = np.stack([_pad([as_played(as_step_plan(a, config)) for a in candidates[i]], n)
                         for i in todo])  # fmt: skip
        returns = episode_returns(config, [scenarios[i] for i in todo], cand, times)
        adopted = []
        for row, i in enumerate(todo):
            plan, j = self.plan(scenarios[i]), int(np.argmax(returns[row]))
            best = float(returns[row, j])
            if best > plan.episode_return:
                self._plans[self._key(scenarios[i])] = Plan(cand[row, j], times, best, plan.steps)
                adopted.append(i)
        return adopted

    def reset(self, env: ForwardFallEnv) -> None:
        """Find (or recall) the plan of the episode ``env`` just began."""
        self._env = env
        self.prepare(env.config, [env.scenario])
        self._plan = self.plan(env.scenario)
        self._step = 0

    def act(self, obs: np.ndarray) -> np.ndarray:
        if self._env is None or self._plan is None:
            raise RuntimeError("call reset(env) after env.reset() before act()")
        # The step's nominal time, as the search evaluated the plan (the state's clock sums
        # substeps and may differ from it in the last bit).
        t = self._step * self._env.config.control_dt
        self._step += 1
        return self._plan.action(t).astype(np.float32)
