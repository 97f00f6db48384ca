"""train/evaluate.py: inputs checked first, and a fall that is not arrested never flatters."""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from agents.exponential import ExponentialPolicy
from fallenv.envs import ForwardFallEnv
from train import evaluate
from train.common import evaluation, metrics, plots, reports, runner, scenarios, seeds
from train.common.config import DEFAULT_CONFIG
from train.common.runner import Episode


class TrunkHitter:
    """Holds the arms back with full torque: the hands never land, the trunk hits."""

    name = "trunk_hitter"

    def reset(self, env) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.array([-1.0], np.float32)


@pytest.fixture(scope="module")
def played():
    kw = evaluation.default_env_kwargs("ForwardFall-v0")
    env = ForwardFallEnv(**kw)
    falls = scenarios.heldout_scenarios(4, kw)
    return {
        name: [runner.run_episode(env, pol, s, i, name) for i, s in enumerate(falls)]
        for name, pol in (("trunk_hitter", TrunkHitter()), ("exponential", ExponentialPolicy()))
    }, env.config.body.weight


def test_a_policy_that_lets_the_trunk_hit_has_no_peak(played, tmp_path):
    episodes, weight = played
    assert all(e.trunk_impact and not e.arrested for e in episodes["trunk_hitter"])
    assert all(e.peak_force_y == 0.0 for e in episodes["trunk_hitter"])  # what once read "0 N"
    row = metrics.summarise(episodes["trunk_hitter"], weight)
    assert row["arrest_rate"] == 0.0 and row["trunk_impact_rate"] == 1.0
    assert row["n_arrested"] == 0
    for key in ("median_N", "iqm_N", "median_lo", "median_bw", "over_fracture"):
        assert math.isnan(row[key]), key
    exp = metrics.summarise(episodes["exponential"], weight)
    assert exp["median_N"] > 0
    table = reports.markdown_table([row, exp], [])
    hitter = next(line for line in table.splitlines() if line.startswith("| trunk_hitter"))
    assert "| 0 % | 100 % | - [-, -] | - [-, -] | - | - | - | - |" in hitter
    # plots draw no trace and no peak for it (only a legend entry saying so)
    plots.plot_peak_vs_v0(episodes, tmp_path / "peak.png")
    plots.plot_traces(episodes, tmp_path / "traces.png", picks=(0.0, 1.0))
    assert (tmp_path / "peak.png").is_file() and (tmp_path / "traces.png").is_file()


def _ep(agent, i, peak, arrested=True):
    return Episode(agent, i, 0.1 * i, peak, 0.3, arrested, not arrested)


def test_the_value_of_seeing_the_ground_is_per_cell_over_falls_both_arrest():
    def ep(agent, i, peak, arrested=True):
        e = _ep(agent, i, peak, arrested)
        e.cell = "a" if i < 3 else "b"
        return e

    groups = {  # the blind optimum misses fall 1 and lands 1.2x / 1.5x harder elsewhere
        "optimal": [ep("o", i, 100.0) for i in range(6)],
        "blind_optimal": [ep("b", 0, 120.0), ep("b", 1, 0.0, False), ep("b", 2, 120.0),
                          ep("b", 3, 150.0), ep("b", 4, 150.0), ep("b", 5, 150.0)],
    }  # fmt: skip
    a, b, overall = metrics.seeing_the_ground(groups, ["a", "b"])
    assert (a["n"], a["both"], a["only_sighted"], a["blind_arrested"]) == (3, 2, 1, 2 / 3)
    assert a["median_ratio"] == pytest.approx(1.2) and b["median_ratio"] == pytest.approx(1.5)
    assert (overall["n"], overall["both"], overall["only_sighted"]) == (6, 5, 1)
    assert overall["median_ratio"] == pytest.approx(1.5)


def test_comparisons_are_over_falls_both_arrest():
    groups = {
        # PPO (two pooled runs) misses scenario 2 in one run; optimal misses scenario 0
        "ppo": [_ep("ppo", 0, 10.0), _ep("ppo", 1, 20.0), _ep("ppo", 2, 0.0, False),
                _ep("ppo", 0, 10.0), _ep("ppo", 1, 20.0), _ep("ppo", 2, 30.0)],
        "optimal": [_ep("o", 0, 0.0, False), _ep("o", 1, 10.0), _ep("o", 2, 15.0)],
        "exponential": [_ep("e", 0, 40.0), _ep("e", 1, 40.0), _ep("e", 2, 40.0)],
    }  # fmt: skip
    pa, po = metrics.paired(groups["ppo"], groups["optimal"])
    assert sorted(zip(pa, po, strict=True)) == [(20.0, 10.0), (20.0, 10.0), (30.0, 15.0)]
    lines = metrics.comparisons(groups)
    assert "over the 3 falls both arrest of PPO peak / optimal peak: 2.000" in lines[1]
    assert "ppo vs exponential, over the 5 falls both arrest" in lines[0]
    assert "50.0 % lower (20 vs 40 N)" in lines[0]
    groups["optimal"] = [_ep("o", i, 0.0, False) for i in range(3)]
    assert "no fall that both arrest" in metrics.comparisons(groups)[2]


def _fake_run(path: Path, model: bool = True) -> Path:
    import shutil

    path.mkdir(parents=True)
    shutil.copy(Path(DEFAULT_CONFIG), path / "config.yaml")
    (path / "config.yaml").write_text(
        (path / "config.yaml").read_text() + "run:\n  seed: 0\n  segment: 0\n"
    )
    if model:  # an untrained model's files, as train/ppo.py writes them
        from train.common.config import read_run_config
        from train.common.training import build, save

        cfg = read_run_config(path)[0]
        save(build(replace(cfg, n_envs=2), seed=0, n_eval_envs=1)[0], path)
    return path


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["{missing}"], "no such run folder"),
        (["{empty}"], "model.zip not found"),
        (["{run}", "--scenarios", "0"], "--scenarios: must be >= 1"),
        (["{run}", "--out", "{file}"], "exists and is not a folder"),
        (["{run}", "{other}"], "pool only runs of one training distribution"),
        (["{run}", "--which", "12"], "no checkpoint of"),
        (["{run}", "--which", "last"], "must be 'final', 'best' or the steps of a checkpoint"),
    ],
)
def test_inputs_are_checked_before_any_work(tmp_path, capsys, monkeypatch, argv, match):
    run = _fake_run(tmp_path / "run")
    empty = _fake_run(tmp_path / "empty", model=False)
    other = _fake_run(tmp_path / "other")
    (other / "config.yaml").write_text(
        (other / "config.yaml").read_text().replace("max_torque: 150.0", "max_torque: 100.0")
    )
    (tmp_path / "file").write_text("")
    names = {"missing": tmp_path / "missing", "empty": empty, "run": run, "file": tmp_path / "file",
             "other": other}  # fmt: skip
    monkeypatch.setattr(evaluate, "evaluate_runs", lambda *a, **k: pytest.fail("work started"))
    with pytest.raises(SystemExit) as exit_:
        evaluate.main([a.format(**names) for a in argv])
    assert exit_.value.code == 2
    assert match in capsys.readouterr().err
    assert not (tmp_path / "missing").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty", "file", "other", "run"]


def test_which_plays_a_checkpoint_of_the_run(tmp_path):
    from stable_baselines3 import PPO

    from agents.ppo import PPOPolicy
    from train.common.config import read_run_config
    from train.common.run_files import save_vecnormalize
    from train.common.training import build

    run = _fake_run(tmp_path / "run")
    # a checkpoint with other weights than the final model, named as train/ppo.py names them
    model = build(replace(read_run_config(run)[0], n_envs=2), seed=1, n_eval_envs=1)[0]
    (run / "checkpoints").mkdir()
    save_vecnormalize(model.get_vec_normalize_env(), run / "checkpoints" /
                      "ppo_vecnormalize_2048_steps.pkl")  # fmt: skip
    model.save(run / "checkpoints" / "ppo_2048_steps.zip")
    ckpt = PPOPolicy(run, which="2048").model.policy.state_dict()
    saved = PPO.load(run / "checkpoints" / "ppo_2048_steps.zip").policy.state_dict()
    final = PPOPolicy(run).model.policy.state_dict()
    assert all(np.array_equal(ckpt[k].numpy(), saved[k].numpy()) for k in saved)
    assert not all(np.array_equal(ckpt[k].numpy(), final[k].numpy()) for k in final)


# --- the envelope --------------------------------------------------------------------------------


def _in_ground(name: str, k: float, b: float) -> bool:
    """The issue's definitions of the grounds, inside Fig. 9's ranges (k 5000-25000, b 400-2000)."""
    inside = 5000.0 <= k <= 25000.0 and 400.0 <= b <= 2000.0
    return (
        inside
        and {
            "soft": k <= 10000.0 and b <= 800.0,
            "paper-like": 12000.0 <= k <= 20000.0 and 800.0 <= b <= 1200.0,
            "stiff or damped": k >= 20000.0 or b >= 1500.0,
        }[name]
    )


def test_envelope_cells_cover_every_combination_once_and_falls_stay_in_their_cell():
    cells = scenarios.envelope_scenarios(5)
    keys = [(c.v0, c.ground, c.dynamics, c.adhesive) for c, _ in cells]
    assert len(keys) == len(set(keys)) == 3 * 3 * 2 * 2
    assert {c.v0 for c, _ in cells} == {(0.0, 0.5), (0.5, 1.0), (1.0, 1.5)}
    assert {c.ground for c, _ in cells} == {"soft", "paper-like", "stiff or damped"}
    stiff = damped = 0
    for cell, falls in cells:
        assert len(falls) == 5
        for f in falls:
            lo, hi = cell.v0
            assert lo <= f["v0"] < hi or (hi == 1.5 and f["v0"] == 1.5)
            assert _in_ground(cell.ground, f["ground_stiffness"], f["ground_damping"])
            assert (f["dynamics"], f["adhesive"]) == (cell.dynamics, cell.adhesive)
            if cell.ground == "stiff or damped":
                stiff += f["ground_stiffness"] >= 20000.0
                damped += f["ground_damping"] >= 1500.0
    assert stiff and damped  # both halves of the L-shaped region are drawn


def test_envelope_falls_are_fixed_and_a_smaller_set_is_a_prefix():
    big, small = scenarios.envelope_scenarios(6), scenarios.envelope_scenarios(2)
    assert big == scenarios.envelope_scenarios(6)
    for (cell_a, falls_a), (cell_b, falls_b) in zip(big, small, strict=True):
        assert cell_a == cell_b and falls_a[:2] == falls_b
    # every fall of the set differs (continuous draws from 36 separate streams)
    values = [(f["v0"], f["ground_stiffness"]) for _, falls in big for f in falls]
    assert len(set(values)) == len(values)


def test_envelope_streams_are_disjoint_from_every_training_stream():
    """Training streams descend from SeedSequence(run seed), run seeds < 2**32 (train/ppo.py
    refuses others); the envelope's entropy is larger, so it is none of them."""
    from train import ppo

    assert scenarios.ENVELOPE_ENTROPY > seeds.MAX_SEED and scenarios.HELDOUT_SEED <= seeds.MAX_SEED
    with pytest.raises(SystemExit):
        ppo.parse_args(["--seed", str(scenarios.ENVELOPE_ENTROPY)])
    envelope = np.random.SeedSequence(scenarios.ENVELOPE_ENTROPY).spawn(36)
    states = {tuple(s.generate_state(4)) for s in envelope}
    for run_seed in range(5):
        train, evaluation = np.random.SeedSequence(run_seed).spawn(2)
        for seq in (*train.spawn(1)[0].spawn(32), *evaluation.spawn(8)):
            assert tuple(seq.generate_state(4)) not in states


@pytest.mark.slow
def test_envelope_evaluation_with_the_blind_optimum(tmp_path, monkeypatch):
    """Both optima on one fall per cell (tiny budgets): the blind one plays after the sighted
    one, whose plans are among its warm starts, and its plans are cached cell by cell."""
    import agents.blind_optimal
    from agents.blind_optimal import BlindCEM
    from agents.optimal import CEMConfig

    kwargs = {"optimal": {"cem": CEMConfig(population=8, iterations=1, n_knots=8,
                                           fine_population=8, fine_iterations=1)},
              "blind_optimal": {"cem": BlindCEM(companions=1, coarse_population=4,
                                                coarse_iterations=1, prefix_population=2,
                                                suffix_population=2, iterations=1)}}  # fmt: skip

    def envelope(name: str) -> list[dict]:
        return evaluation.evaluate_envelope([], out=tmp_path / name, falls_per_cell=1,
                                            optimal=True, blind_optimal=True, agent_kwargs=kwargs,
                                            cache=tmp_path / "cache", cluster="serial")  # fmt: skip

    rows = envelope("env")
    overall = {r["agent"]: r for r in rows if r["cell"] == "overall"}
    assert overall["blind_optimal"]["n"] == overall["optimal"]["n"] == 36
    assert len(list((tmp_path / "cache").glob("blind_optimal-*.npz"))) == 36
    assert "what seeing the ground is worth" in (tmp_path / "env" / "envelope.md").read_text()
    monkeypatch.setattr(
        agents.blind_optimal,
        "blind_optimise",
        lambda *a, **k: pytest.fail("the plans should come from the cache"),
    )
    again = envelope("env2")
    np.testing.assert_equal([r for r in again if r["agent"] == "blind_optimal"],
                            [r for r in rows if r["agent"] == "blind_optimal"])  # fmt: skip


def test_envelope_evaluation_of_the_baselines(tmp_path):
    """Passive, exponential and the tuned profile on one fall per cell: tables add up."""
    import csv

    rows = evaluation.evaluate_envelope([], out=tmp_path / "env", falls_per_cell=1)
    by_agent: dict[str, list[dict]] = {}
    for r in rows:
        by_agent.setdefault(r["agent"], []).append(r)
    assert {"passive", "exponential", "exponential_tuned"} <= set(by_agent)
    assert "optimal" not in by_agent  # only with optimal=True
    with open(tmp_path / "env" / "envelope_episodes.csv") as f:
        falls = list(csv.DictReader(f))
    weight = ForwardFallEnv().config.body.weight
    for f in falls:  # what the fall ran on, read back from the environment's scenario
        glue = "adhesive" if f["adhesive"] == "True" else "non-adhesive"
        assert f["cell"].endswith(f"| {f['dynamics']} | {glue}"), f
    for agent, agent_rows in by_agent.items():
        cells, overall = agent_rows[:-1], agent_rows[-1]
        assert len(cells) == 36 and overall["cell"] == "overall" and overall["n"] == 36
        assert sum(r["n_arrested"] for r in cells) == overall["n_arrested"]
        mine = [f for f in falls if f["agent"] == agent]
        arrested = np.array([float(f["peak_force_y"]) for f in mine if f["arrested"] == "True"])
        impacts = [float(f["trunk_impact_speed"]) for f in mine if f["trunk_impact"] == "True"]
        assert overall["arrest_rate"] == len(arrested) / 36
        assert overall["trunk_impact_rate"] == len(impacts) / 36
        if arrested.size:
            assert overall["median_N"] == pytest.approx(np.median(arrested))
            assert overall["median_bw"] == pytest.approx(np.median(arrested) / weight)
            q = np.sort(arrested)
            k = int(0.25 * q.size)
            assert overall["iqm_N"] == pytest.approx(q[k : q.size - k].mean())
            assert overall["iqm_per_hand_N"] == pytest.approx(overall["iqm_N"] / 2)
            assert overall["over_fracture"] == pytest.approx(np.mean(arrested / 2 > 2142.0))
        if impacts:
            assert overall["median_impact_speed"] == pytest.approx(np.median(impacts))
        failed = [float(f["trunk_impact_speed"]) for f in mine
                  if f["trunk_impact"] == "True" and f["arrested"] == "False"]  # fmt: skip
        if failed:
            assert overall["median_failed_impact_speed"] == pytest.approx(np.median(failed))
    passive = by_agent["passive"][-1]
    assert passive["arrest_rate"] == 0.0 and passive["trunk_impact_rate"] == 1.0
    text = (tmp_path / "env" / "envelope.md").read_text()
    for agent in by_agent:
        assert f"## {agent}, by cell" in text
    assert "| v0 [1.0, 1.5], stiff or damped, consistent, non-adhesive |" in text
    assert "arms absorb" not in text  # the paper's model reports no such energy
    _assert_tables_are_rectangular(text)


def _assert_tables_are_rectangular(text: str) -> None:
    """Every row of every Markdown table has its header's number of columns."""
    width = None
    for line in text.splitlines():
        if not line.startswith("|"):
            width = None
            continue
        cells = line.count("|")
        width = cells if width is None else width
        assert cells == width, line


def test_elbow_envelope_plays_the_strategies_on_every_cell(tmp_path):
    """The elbow model's envelope (its own config: four excitations, both starts, both
    surfaces): the strategies and the profile on every cell, each fall on its cell's start and
    surface (read back from the environment's scenario)."""
    import csv

    from train.common.config import ROOT
    from train.common.scenarios import elbow_envelope_cells

    rows = evaluation.evaluate_envelope(
        [], out=tmp_path / "env", falls_per_cell=1, env_id="ForwardFallElbow-v0",
        config=ROOT / "configs" / "elbow.yaml",
    )  # fmt: skip
    agents_ = {r["agent"] for r in rows}
    assert {"passive", "exponential", "natural", "stiff_arm", "soft"} == agents_
    n_cells = len(elbow_envelope_cells())
    assert len(rows) == len(agents_) * (n_cells + 1)
    with open(tmp_path / "env" / "envelope_episodes.csv") as f:
        falls = list(csv.DictReader(f))
    for f in falls:
        assert f["cell"].startswith(f"{f['start']} | {f['surface']} | v0 "), f
    # What the arms absorb: over the falls whose hands landed, as the episodes say.
    for agent in agents_:
        overall = next(r for r in rows if r["agent"] == agent and r["cell"] == "overall")
        landed = [f for f in falls if f["agent"] == agent and f["touchdown_time"] != "nan"]
        for key, column in (("median_arm_energy_J", "arm_energy_absorbed"),
                            ("median_hand_energy_J", "hand_energy_absorbed")):  # fmt: skip
            values = [float(f[column]) for f in landed]
            if values:
                assert overall[key] == pytest.approx(np.median(values))
            else:
                assert math.isnan(overall[key])
    stiff = next(r for r in rows if r["agent"] == "stiff_arm" and r["cell"] == "overall")
    assert stiff["median_hand_energy_J"] > 0.0  # the contact takes energy from a landing
    text = (tmp_path / "env" / "envelope.md").read_text()
    _assert_tables_are_rectangular(text)
    assert "8 cells (starts x surfaces x v0 bins)" in text
    assert "arms absorb (J, median)" in text


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--envelope", "--out", "{out}", "--falls-per-cell", "0"], "--falls-per-cell: must be"),
        (["{run}", "--optimal"], "options of --envelope"),
        (["{run}", "--blind-optimal"], "options of --envelope"),
        (["--envelope"], "at least one run folder"),
    ],
)
def test_envelope_command_line_errors(tmp_path, capsys, monkeypatch, argv, match):
    run = _fake_run(tmp_path / "run")
    monkeypatch.setattr(evaluate, "evaluate_envelope", lambda *a, **k: pytest.fail("work"))
    with pytest.raises(SystemExit) as exit_:
        evaluate.main([a.format(run=run, out=tmp_path / "out") for a in argv])
    assert exit_.value.code == 2 and match in capsys.readouterr().err


def test_cem_settings_from_the_command_line():
    from train.common.evaluation import parse_cem

    assert parse_cem([]) is None
    cem = parse_cem(["population=64", "iterations=15", "fine_std=0.1", "fine_weights=equal"])
    assert (cem.population, cem.iterations, cem.fine_std) == (64, 15, 0.1)
    assert cem.fine_weights == "equal"
    for bad, match in ((["pop=3"], "KEY=VALUE"), (["population=x"], "population must be int"),
                       (["population=1"], "out of range"),
                       (["fine_weights=mean"], "fine_weights must be one of")):  # fmt: skip
        with pytest.raises(ValueError, match=match):
            parse_cem(bad)


def test_blind_optimum_settings_from_the_command_line(tmp_path, capsys, monkeypatch):
    from agents.blind_optimal import BlindCEM
    from train.common.evaluation import parse_cem

    cem = parse_cem(["iterations=60", "std=0.1"], BlindCEM, "--blind-cem")
    assert cem == BlindCEM(iterations=60, std=0.1)
    with pytest.raises(ValueError, match="--blind-cem: blind_optimal companions must be >= 1"):
        parse_cem(["companions=0"], BlindCEM, "--blind-cem")
    seen = {}
    monkeypatch.setattr(evaluate, "evaluate_envelope", lambda *a, **k: seen.update(k))
    evaluate.main(["--envelope", "--out", str(tmp_path / "o"), "--blind-optimal",
                   "--blind-cem", "iterations=7"])  # fmt: skip
    assert seen["blind_optimal"] and seen["agent_kwargs"] == {
        "blind_optimal": {"cem": BlindCEM(iterations=7)}
    }


def test_the_held_out_optimum_plans_the_falls_the_episodes_play(tmp_path, monkeypatch):
    """ForwardFallElbow-v0's held-out options give v0 alone; the start and the surface are drawn
    per episode from the config's choices. The optimal agent searches once, for the falls as the
    episodes draw them, so playing its plans searches nothing more (it had searched every
    played fall again, alone and without warm starts: 264 s in the main job, and an optimum
    that arrested fewer falls than the stiff arm)."""
    import agents.optimal as optimal_module
    from train.common.config import ROOT

    searched = []
    real = optimal_module.optimise

    def counting(config, scenarios, *args, **kwargs):
        searched.append(len(scenarios))
        return real(config, scenarios, *args, **kwargs)

    monkeypatch.setattr(optimal_module, "optimise", counting)
    text = (ROOT / "configs" / "elbow.yaml").read_text()
    config = tmp_path / "elbow.yaml"
    config.write_text(text.replace("  env_kwargs:\n", "  env_kwargs:\n    t_max: 0.6\n", 1))
    tiny = {"population": 2, "iterations": 1, "n_knots": 3, "horizon": 0.6,
            "fine_population": 2, "fine_iterations": 1}  # fmt: skip
    evaluation.evaluate_runs([], out=tmp_path / "out", n_scenarios=4, gif=False,
                             env_id="ForwardFallElbow-v0", config=config,
                             agent_kwargs={"optimal": tiny})  # fmt: skip
    assert searched == [4]
    with open(tmp_path / "out" / "episodes.csv") as f:
        played = {(r["start"], r["surface"]) for r in csv.DictReader(f) if r["agent"] == "optimal"}
    assert len(played) > 1  # the draws differ between falls: the test can tell
