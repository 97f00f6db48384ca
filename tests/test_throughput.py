"""train/throughput.py: pairs of training runs of two checkouts, the ratio of their rates."""

from pathlib import Path

import pytest

from train import throughput

FAKE_PPO = """import sys
args = sys.argv[1:]
assert args[args.index("--timesteps") + 1] == "5000", args
assert ("--no-eval" in args) != ("--no-comparison" in args), args
assert "gamma=0.9" in args, args
open(args[args.index("--out") + 1], "w").close()
print("ForwardFall-v0; threads: torch 1, numba 2")
print("trained to 5000 steps in {seconds} s; saved to somewhere")
"""


def _checkout(root: Path, seconds: str) -> Path:
    (root / "train").mkdir(parents=True)
    (root / "train" / "ppo.py").write_text(FAKE_PPO.format(seconds=seconds))
    return root


def test_the_ratio_is_this_checkouts_rate_over_the_peers(tmp_path, monkeypatch, capsys):
    # A fake peer at 5000 steps in 4 s (1250 steps/s) and a fake "here" at 2.5 s (2000 steps/s).
    peer = _checkout(tmp_path / "peer", "4")
    here = _checkout(tmp_path / "here", "2.5")
    monkeypatch.setattr(throughput, "HERE", here)
    assert throughput.main(["--against", str(peer), "--pairs", "3", "--timesteps", "5000",
                            "gamma=0.9"]) == 0  # fmt: skip
    out = capsys.readouterr().out
    assert "| 1,250 |" in out and "| 2,000 |" in out
    assert "B / A, median of the pairs: 1.60 (pairs: 1.60, 1.60, 1.60)" in out
    assert "--no-comparison" in out.splitlines()[0]


def test_a_failing_run_is_reported_with_its_error(tmp_path, monkeypatch):
    peer = _checkout(tmp_path / "peer", "4")
    (peer / "train" / "ppo.py").write_text("import sys; sys.exit('no such key: n_envz')")
    with pytest.raises(RuntimeError, match="no such key: n_envz"):
        throughput.steps_per_second(peer, ["--timesteps", "5"], tmp_path / "out")


@pytest.mark.parametrize(
    ("argv", "match"),
    [(["--against", "/nonexistent-checkout"], "holds no train/ppo.py"),
     (["--against", ".", "--pairs", "0"], "must be >= 1")],
)  # fmt: skip
def test_throughput_refuses_what_it_cannot_compare(argv, match, capsys, monkeypatch):
    monkeypatch.chdir(Path(throughput.__file__).resolve().parent.parent)
    with pytest.raises(SystemExit):
        throughput.main(argv)
    assert match in capsys.readouterr().err
