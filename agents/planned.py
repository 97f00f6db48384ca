"""What the agents that plan each fall by a search share: plans searched for a batch of falls,
kept by fall, cached on disk (``optimal``, ``blind_optimal``)."""

from __future__ import annotations

import hashlib
import zipfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fallenv.envs.spec import FallScenario
from train.common.run_files import atomic_write


def load_arrays(path: Path, names: Sequence[str]) -> dict[str, np.ndarray] | None:
    """Those of the arrays ``names`` that a cache file holds, or None if there is no file or it
    is damaged (truncated by a kill, say: then the search runs again and rewrites it)."""
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in names if k in data}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None
    return arrays


def _cache_file(cache: Path, prefix: str, key: tuple) -> Path:
    """The cache file of ``prefix`` for ``key`` (everything its plans depend on)."""
    return Path(cache) / f"{prefix}-{hashlib.sha256(repr(key).encode()).hexdigest()[:20]}.npz"


class PlannedPolicy:
    """Plans by fall: ``prepare(config, scenarios)`` searches many falls in one batch before an
    evaluation (``search_for`` then ``store``, to run the search elsewhere), otherwise ``reset``
    searches its fall alone. A subclass gives ``name`` (the cache files' prefix), ``cem`` (its
    search settings), ``_search`` (the search still to run), ``_arrays`` (plans as arrays) and
    ``_plans_of`` (arrays as plans)."""

    name: str
    cem: Any

    def __init__(self) -> None:
        self._plans: dict[tuple, Any] = {}

    @staticmethod
    def _key(scenario: FallScenario) -> tuple:
        if hasattr(scenario, "ground"):  # the paper's: what action mode depends on
            g = scenario.ground
            return (scenario.v0, g.kx, g.ky, g.bx, g.by, g.adhesive, scenario.dynamics)
        return tuple(scenario.options().items())

    def _search(self, config: Any, todo: list, warm: list | None, path: Path | None) -> Any:
        raise NotImplementedError

    @staticmethod
    def _arrays(plans: Sequence[Any]) -> dict[str, np.ndarray]:
        raise NotImplementedError

    @staticmethod
    def _plans_of(path: Path, n: int) -> list | None:
        raise NotImplementedError

    def prepare(
        self,
        config: Any,
        scenarios: Sequence[FallScenario],
        cache: Path | None = None,
        warm: Sequence[Sequence[Sequence[float]]] | None = None,
        progress: Callable[[int], None] | None = None,
    ) -> None:
        """Search the plans of ``scenarios`` in one batch (``progress(1)`` after each of the
        search's batches of episodes; not called for plans already known or cached).

        ``warm[i]``: action sequences (one action per control step, as played) that scenario i's
        search starts from, e.g. PPO's episodes on it; the plan found is then at least as good
        as each of them. With ``cache`` (a folder), plans are stored there under a hash of the
        environment configuration, the search settings, the scenarios, the warm starts and the
        package's sources, and reused.
        """
        search = self.search_for(config, scenarios, cache, warm)
        if search is not None:
            self.store(search, search.run(progress))

    def search_for(
        self,
        config: Any,
        scenarios: Sequence[FallScenario],
        cache: Path | None = None,
        warm: Sequence[Sequence[Sequence[float]]] | None = None,
    ) -> Any:
        """The search ``prepare`` would run (to run anywhere, then ``store``), or None when every
        plan is known or cached (cached plans are taken in)."""
        if warm is not None and len(warm) != len(scenarios):
            raise ValueError(f"warm must give sequences for {len(scenarios)} scenarios")
        todo_i = [i for i, s in enumerate(scenarios) if self._key(s) not in self._plans]
        if not todo_i:
            return None
        todo = [scenarios[i] for i in todo_i]
        todo_warm = None if warm is None else [warm[i] for i in todo_i]
        path = None
        if cache is not None:
            from fallenv.core.jit import sources_digest

            warm_digest = hashlib.sha256()
            for seqs in todo_warm or []:
                for a in seqs:
                    warm_digest.update(np.asarray(a, dtype=np.float64).tobytes() + b"|")
                warm_digest.update(b"#")
            key = (config, self.cem, [self._key(s) for s in todo], sources_digest(),
                   warm_digest.hexdigest() if todo_warm else None)  # fmt: skip
            path = _cache_file(cache, self.name, key)
        search = self._search(config, todo, todo_warm, path)
        plans = self._plans_of(path, len(todo)) if path is not None else None
        if plans is None:
            return search
        self.store(search, plans, write=False)
        return None

    def _best_path(self, config: Any, scenarios: Sequence[FallScenario], cache: Path) -> Path:
        from fallenv.core.jit import sources_digest

        key = (config, self.cem, [self._key(s) for s in scenarios], sources_digest())
        return _cache_file(cache, f"{self.name}-best", key)

    def recall(self, config: Any, scenarios: Sequence[FallScenario], cache: Path) -> bool:
        """Take in the best plans any evaluation found for exactly these falls (``remember``),
        whatever it warm-started from; False (nothing taken) if there are none in ``cache``."""
        plans = self._plans_of(self._best_path(config, scenarios, cache), len(scenarios))
        if plans is None:
            return False
        for s, plan in zip(scenarios, plans, strict=True):
            self._plans[self._key(s)] = plan
        return True

    def remember(self, config: Any, scenarios: Sequence[FallScenario], cache: Path) -> None:
        """Keep in ``cache``, per fall of ``scenarios``, the higher-return plan of the one known
        here and the one remembered before, for ``recall`` (the plans must be known)."""
        path = self._best_path(config, scenarios, cache)
        plans = [self.plan(s) for s in scenarios]
        before = self._plans_of(path, len(scenarios))
        if before is not None:
            pairs = list(zip(plans, before, strict=True))
            mine = [p.episode_return >= q.episode_return for p, q in pairs]
            if not any(mine):
                return  # nothing here as good as what is kept
            plans = [p if m else q for (p, q), m in zip(pairs, mine, strict=True)]
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = self._arrays(plans)
        atomic_write(path, lambda tmp: np.savez(tmp, **arrays))

    def plan(self, scenario: FallScenario) -> Any:
        """The plan of ``scenario`` (KeyError before ``prepare`` or ``store`` gave it one)."""
        return self._plans[self._key(scenario)]

    def forget(self, scenarios: Sequence[FallScenario]) -> None:
        """Drop the plans of ``scenarios`` (the next ``search_for`` searches them again)."""
        for s in scenarios:
            self._plans.pop(self._key(s), None)

    def store(self, search: Any, plans: Sequence[Any], write: bool = True) -> None:
        """Take in the plans of ``search`` (and write its cache file, if it has one)."""
        if write and search.path is not None:
            search.path.parent.mkdir(parents=True, exist_ok=True)
            arrays = self._arrays(plans)
            atomic_write(search.path, lambda tmp: np.savez(tmp, **arrays))
        for s, plan in zip(search.scenarios, plans, strict=True):
            self._plans[self._key(s)] = plan
