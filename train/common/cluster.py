"""Where the embarrassingly parallel work runs: Dask distributed.

``Engine(cluster)`` maps a function over independent tasks (the ``optimal`` agent's searches,
one per group of falls) and returns the results in order:

- ``cluster=None`` (the default): the scheduler named by Dask's own ``DASK_SCHEDULER_ADDRESS``
  if it is set, else a local cluster started for the work (one worker process per task, up to
  one per core, the cores shared out as numba threads) and stopped after it;
- ``"local"``: that local cluster, whatever the environment says;
- ``"serial"``: in this process, one task after the other (the reference path);
- ``tcp://HOST:PORT`` or a scheduler file (``*.json``, ``dask scheduler --scheduler-file``):
  that cluster's workers, each running as many tasks at once as it has threads.

A single task always runs in this process: a search batches its falls into one compiled call
that already uses every core, so a cluster would only add its start-up. The tasks are pure
functions of their inputs (each search seeds its own generator), so where they run does not
change a bit of their results (``tests/test_cluster.py``). Dask rather than Ray: the tasks are a
few coarse, independent Python calls, for which Dask's pure-Python wheel, its ``LocalCluster``
and its ``dask scheduler`` / ``dask worker`` commands (Slurm: ``srun``) are all we need; Ray
brings a larger runtime of its own. Rather than plain multiprocessing: the same code reaches
other machines.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from fallenv.progress import Stage

T = TypeVar("T")
R = TypeVar("R")

CONNECT_TIMEOUT = "30s"
"""How long to wait for a cluster's scheduler before the engine gives up (a ClusterError)."""
ADDRESS_VARIABLE = "DASK_SCHEDULER_ADDRESS"
"""Dask's own environment variable for the scheduler (``dask.config`` key scheduler-address)."""
ADDRESS_FORMS = (
    f"local (default, or ${ADDRESS_VARIABLE}), serial, tcp://HOST:PORT or a Dask scheduler file"
)
"""The ``--cluster`` values the front ends accept, for their help."""


class ClusterError(ValueError):
    """A ``--cluster`` that cannot be used (the message names it)."""


def cores() -> int:
    """The cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def check_cluster(cluster: str | None) -> str | None:
    """``cluster`` if it names something ``Engine`` takes, else a ClusterError."""
    if cluster is None or cluster in ("local", "serial") or cluster.endswith(".json"):
        return cluster
    if "://" in cluster:
        return cluster
    raise ClusterError(
        f"--cluster {cluster!r}: expected local, serial, a scheduler address such as "
        f"tcp://HOST:8786, or a scheduler file (*.json)"
    )


def _thread_budget(threads: int) -> None:
    """Run on a local worker: its numba batches use ``threads`` threads (its share of the
    machine), however many the worker process was started with."""
    import numba

    # A compile re-reads numba's settings from the environment and refuses a NUMBA_NUM_THREADS
    # other than the pool's once the pool has started: the worker's environment must agree with
    # the pool it has (a fresh clone's first search compiles on the workers).
    os.environ["NUMBA_NUM_THREADS"] = str(numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))


def _run(fn: Callable[[T], R], item: T, threads: int | None) -> R:
    if threads is not None:
        _thread_budget(threads)
    return fn(item)


class Engine:
    """Runs independent tasks where ``cluster`` says (see the module's docstring)."""

    def __init__(self, cluster: str | None = None) -> None:
        self.cluster = check_cluster(cluster)

    def where(self) -> str:
        """What ``map`` would use for more than one task."""
        if self.cluster == "serial":
            return "serial"
        if self.cluster is None and os.environ.get(ADDRESS_VARIABLE):
            return os.environ[ADDRESS_VARIABLE]
        return "local" if self.cluster in (None, "local") else self.cluster

    def map(
        self,
        fn: Callable[[T], R],
        items: Sequence[T],
        desc: str,
        unit: str = "task",
        done: Callable[[int, R], None] | None = None,
    ) -> list[R]:
        """``[fn(item) for item in items]``, the tasks spread over the engine's workers, with a
        progress bar on the tasks done; ``done(i, result)`` is called here as each task ends
        (to keep its result at once: an interrupted map loses only the tasks still running)."""
        items = list(items)
        where = self.where()
        done = done or (lambda i, r: None)
        if len(items) <= 1 or where == "serial":
            results = []
            with Stage(desc, total=len(items), unit=unit) as bar:
                for i, item in enumerate(items):
                    results.append(fn(item))
                    done(i, results[-1])
                    bar.advance()
            return results
        from distributed import Client, LocalCluster, as_completed

        cluster = client = None
        threads = None
        try:
            if where == "local":
                workers = min(len(items), cores())
                threads = max(1, cores() // workers)
                env = {"NUMBA_NUM_THREADS": str(threads), "OMP_NUM_THREADS": str(threads)}
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None, env=env)  # fmt: skip
                client = Client(cluster)
            elif where.endswith(".json"):
                client = _connect(
                    lambda: Client(scheduler_file=where, timeout=CONNECT_TIMEOUT), where
                )
            else:
                client = _connect(lambda: Client(where, timeout=CONNECT_TIMEOUT), where)
            futures = [client.submit(_run, fn, item, threads, pure=False) for item in items]
            index = {f.key: i for i, f in enumerate(futures)}
            results: list[Any] = [None] * len(items)
            with Stage(f"{desc} on {where}", total=len(items), unit=unit) as bar:
                for future in as_completed(futures):
                    i = index[future.key]
                    results[i] = future.result()
                    done(i, results[i])
                    bar.advance()
            return results
        finally:
            if client is not None:
                client.close()
            if cluster is not None:
                cluster.close()


def _connect(make: Callable[[], Any], where: str) -> Any:
    try:
        return make()
    except (OSError, TimeoutError) as e:
        raise ClusterError(f"--cluster {where!r}: cannot connect: {e}") from None
