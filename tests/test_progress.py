"""Progress of long work (``fallenv.progress``): a bar on a terminal, nothing in a log."""

from __future__ import annotations

import io
import time

import pytest

from agents.optimal import CEMConfig, optimise, search_steps
from fallenv.envs.paper import EnvConfig
from fallenv.envs.paper import ForwardFallScenario as Scenario
from fallenv.progress import Stage


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_terminal_gets_a_bar_with_rate_and_time_left():
    stream = Terminal()
    with Stage("optimal: search 1/1 (2 falls)", total=4, unit="batch", stream=stream) as bar:
        for _ in range(4):
            time.sleep(0.11)  # tqdm redraws at most every 0.1 s
            bar.advance()
    out = stream.getvalue()
    assert "optimal: search 1/1 (2 falls)" in out and "4/4" in out
    assert "batch/s" in out and "<" in out  # tqdm's rate and [elapsed<left]
    assert bar.done == 4


def test_a_log_gets_no_bar():
    stream = io.StringIO()
    with Stage("bench: runs", total=3, stream=stream) as bar:
        for _ in range(3):
            bar.advance()
    assert stream.getvalue() == "" and bar.done == 3


def test_the_search_reports_every_batch_it_plays():
    cem = CEMConfig(population=8, iterations=2, n_knots=6, fine_iterations=2, fine_population=4)
    calls = []
    optimise(EnvConfig.from_kwargs(), [Scenario(v0=0.3)], cem, progress=calls.append)
    assert calls == [1] * search_steps(cem) and search_steps(cem) == 5


@pytest.mark.parametrize(
    ("fine_iterations", "every", "batches"), [(0, 1, 4), (3, 2, 9), (4, 2, 10)]
)
def test_the_search_reports_its_exchanges_too(fine_iterations, every, batches):
    # exchanges before iterations 0, every, 2 every, ... and after the last one
    cem = CEMConfig(population=4, iterations=2, n_knots=6, fine_iterations=fine_iterations,
                    fine_population=4, exchange_every=every)  # fmt: skip
    calls = []
    falls = [Scenario(v0=0.3), Scenario(v0=0.35)]
    optimise(EnvConfig.from_kwargs(), falls, cem, progress=calls.append)
    assert calls == [1] * search_steps(cem) and search_steps(cem) == batches
