"""``train/robustness.py``: the errors it adds to an agent's actions, and the study."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from train import robustness
from train.common.runner import make_env, run_episode
from train.robustness import PERTURBATIONS, Perturbation, Perturbed

TINY_CEM = ["population=4", "iterations=1", "n_knots=3", "fine_iterations=0"]


class Still:
    """Always the same action; counts its resets."""

    name = "still"

    def __init__(self, value: float = 0.0) -> None:
        self.value, self.resets = value, 0

    def reset(self, env) -> None:
        self.resets += 1

    def act(self, obs):
        return np.full(4, self.value, np.float32)


def errors(perturbation: Perturbation, steps: int, seed=(1, 2), dt: float = 0.002) -> np.ndarray:
    p = Perturbed(Still(), perturbation, dt)
    p.seed = list(seed)
    p.reset(None)
    return np.array([p.act(None) for _ in range(steps)], np.float64)


def test_each_error_has_its_stated_size_and_correlation():
    bias = errors(Perturbation("bias", -0.05), 10)
    assert np.allclose(bias, -0.05, atol=1e-7)
    white = errors(Perturbation("white", 0.1), 20000)
    assert white.std() == pytest.approx(0.1, rel=0.03)
    lag1 = np.corrcoef(white[1:, 0], white[:-1, 0])[0, 1]
    assert abs(lag1) < 0.03
    drift = errors(Perturbation("drift", 0.05), 200000)
    rho = math.exp(-0.002 / robustness.DRIFT_TIME)
    assert np.corrcoef(drift[1:, 0], drift[:-1, 0])[0, 1] == pytest.approx(rho, abs=0.005)
    assert drift.std() == pytest.approx(0.05, rel=0.1)  # correlated: fewer independent draws
    assert np.all(errors(Perturbation("none", 0.0), 5) == 0.0)


def test_errors_are_clipped_to_the_action_space_and_paired_by_seed():
    assert np.all(errors(Perturbation("bias", 3.0), 3) == 1.0)
    assert np.all(np.abs(errors(Perturbation("white", 5.0), 1000)) <= 1.0)
    # one fall, one perturbation: every agent gets the same stream, again at every reset
    a = errors(Perturbation("white", 0.1), 50, seed=(7, 1, 3))
    assert np.array_equal(a, errors(Perturbation("white", 0.1), 50, seed=(7, 1, 3)))
    assert not np.array_equal(a, errors(Perturbation("white", 0.1), 50, seed=(7, 1, 4)))
    p = Perturbed(Still(), Perturbation("drift", 0.05), 0.002)
    p.seed = [7, 2, 3]
    p.reset(None)
    first = [p.act(None) for _ in range(20)]
    p.reset(None)
    assert np.array_equal(first, [p.act(None) for _ in range(20)])
    assert p.policy.resets == 2


@pytest.mark.parametrize(("kind", "size", "word"), [("gust", 0.1, "kind"),
                                                    ("white", -0.1, "size"),
                                                    ("bias", math.nan, "size")])  # fmt: skip
def test_a_bad_perturbation_is_named(kind, size, word):
    with pytest.raises(ValueError, match=word):
        Perturbation(kind, size)


def test_no_error_plays_the_agent_exactly():
    env = make_env("ForwardFallElbow-v0", actuation="excitations")
    import agents

    stiff = agents.make("stiff_arm")
    options = {"v0": 0.3}
    alone = run_episode(env, stiff, options, 0, "stiff_arm")
    wrapped = run_episode(env, Perturbed(stiff, Perturbation("bias", 0.0), 0.002), options, 0, "s")
    assert wrapped.peak_force_y == alone.peak_force_y
    assert wrapped.arrested == alone.arrested


def test_the_study_plays_every_agent_under_every_perturbation(tmp_path, capsys):
    rows = robustness.main(["--falls", "2", "--cem", *TINY_CEM, "--cache", str(tmp_path / "c"),
                            "--out", str(tmp_path)])  # fmt: skip
    names = {r["agent"] for r in rows}
    assert {"optimal", "stiff_arm", "natural"} <= names
    assert len(rows) == len(names) * len(PERTURBATIONS) * 2
    with open(tmp_path / "robustness.csv") as f:
        assert len(list(csv.DictReader(f))) == len(rows)
    table = capsys.readouterr().out
    for name in names:
        base = [r for r in rows if r["agent"] == name and r["perturbation"] == "none"]
        if any(r["arrested"] for r in base):  # an agent keeps every arrest it had
            assert f"| {name} | none | " in table
            line = next(x for x in table.splitlines() if x.startswith(f"| {name} | none |"))
            assert f"100 % of {sum(r['arrested'] for r in base)}" in line
            assert line.endswith("| - |")  # no arrest is lost to no error
    assert "torso impact of the arrests lost" in table


def test_bad_falls_are_named(capsys):
    with pytest.raises(SystemExit):
        robustness.main(["--falls", "0"])
    assert "--falls" in capsys.readouterr().err
