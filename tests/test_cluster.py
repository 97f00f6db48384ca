"""The parallel work on Dask (``train.common.cluster``): the same results wherever it runs."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("distributed")

from distributed import LocalCluster  # noqa: E402

from agents.optimal import CEMConfig, OptimalPolicy  # noqa: E402
from fallenv.envs.paper import EnvConfig  # noqa: E402
from fallenv.envs.paper import ForwardFallScenario as Scenario  # noqa: E402
from train.common import cluster  # noqa: E402
from train.common.runner import _run_search  # noqa: E402

CEM = CEMConfig(population=8, iterations=2, n_knots=6, fine_iterations=1, fine_population=4)


def _searches(tmp_path):
    agent = OptimalPolicy(CEM)
    config = EnvConfig.from_kwargs()
    groups = [[Scenario(v0=0.2), Scenario(v0=0.7, ground_stiffness=18000.0)],
              [Scenario(v0=0.4, ground_damping=850.0)], [Scenario(v0=0.9)]]  # fmt: skip
    return agent, [agent.search_for(config, g, cache=tmp_path) for g in groups]


def _same(a, b):
    for plans_a, plans_b in zip(a, b, strict=True):
        for pa, pb in zip(plans_a, plans_b, strict=True):
            assert np.array_equal(pa.knots, pb.knots) and pa.episode_return == pb.episode_return


def test_a_two_worker_cluster_finds_the_serial_plans_bit_for_bit(tmp_path):
    agent, searches = _searches(tmp_path)
    serial = cluster.Engine("serial").map(_run_search, searches, "serial")
    seen = {}
    local = cluster.Engine("local").map(_run_search, searches, "local", done=seen.__setitem__)
    _same(serial, local)
    assert sorted(seen) == [0, 1, 2] and all(seen[i] is local[i] for i in seen)  # as they end
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as started:  # fmt: skip
        remote = cluster.Engine(started.scheduler_address).map(_run_search, searches, "remote")
    _same(serial, remote)
    for search, plans in zip(searches, remote, strict=True):  # and they cache like prepare's
        agent.store(search, plans)
        assert search.path.is_file()
    fresh, again = _searches(tmp_path)
    assert again == [None, None, None] and fresh._plans.keys() == agent._plans.keys()


def test_the_scheduler_variable_is_the_default(monkeypatch):
    monkeypatch.delenv(cluster.ADDRESS_VARIABLE, raising=False)
    assert cluster.Engine().where() == "local"
    monkeypatch.setenv(cluster.ADDRESS_VARIABLE, "tcp://10.0.0.1:8786")
    assert cluster.Engine().where() == "tcp://10.0.0.1:8786"
    assert cluster.Engine("serial").where() == "serial"
    assert cluster.Engine("local").where() == "local"


def test_bad_addresses_are_named(monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", "2s")
    with pytest.raises(cluster.ClusterError, match="--cluster 'nowhere'"):
        cluster.Engine("nowhere")
    engine = cluster.Engine("tcp://127.0.0.1:9")  # nothing listens on the discard port
    with pytest.raises(cluster.ClusterError, match="cannot connect"):
        engine.map(_run_search, [None, None], "x")


def test_a_worker_compiles_after_its_thread_budget_whatever_its_environment_says():
    """A local worker's numba may start its pool before the cluster's NUMBA_NUM_THREADS reaches
    its environment; a compile re-reads the environment and used to fail on the disagreement
    (a fresh clone's first ``--optimal`` search compiles on the workers). Here: numba started
    with 2 threads, the environment then says 1, as on such a worker."""
    import os
    import subprocess
    import sys

    code = (
        "import os, numba\n"
        "from train.common.cluster import _thread_budget\n"
        "os.environ['NUMBA_NUM_THREADS'] = '1'\n"
        "_thread_budget(1)\n"
        "assert numba.get_num_threads() == 1\n"
        "print(numba.njit(lambda v: v + 1)(1))\n"
    )
    env = {**os.environ, "NUMBA_NUM_THREADS": "2"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "2"
