"""The figures of an evaluation: force traces, peak against v0, learning curves, and a GIF of
one fall under two agents. Plots draw no peak or trace of a fall that was not arrested."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from train.common.metrics import FRACTURE_LOAD
from train.common.runner import Episode, make_env


def plot_traces(episodes: dict[str, list[Episode]], path: Path, picks=(0.0, 0.5, 1.0)) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    any_eps = next(iter(episodes.values()))
    v0s = np.array([e.v0 for e in any_eps])
    idx = [int(np.argmin(abs(v0s - p))) for p in picks]
    fig, axes = plt.subplots(1, len(idx), figsize=(5 * len(idx), 3.6), sharey=True)
    for ax, i in zip(np.atleast_1d(axes), idx, strict=True):
        landed, missed = [], []
        for name, eps in episodes.items():
            e = eps[i]
            if not e.arrested:  # no trace: a trunk impact must not look like a gentle landing
                missed.append(name)
                ax.plot([], [], label=f"{name}: not arrested", lw=0)
                continue
            ax.plot(e.t, e.force_y, label=name, lw=1.2)
            landed += [t for t, f in zip(e.t, e.force_y, strict=True) if f != 0.0][:1]
        if missed:
            ax.text(0.02, 0.97, "not arrested: " + ", ".join(missed), transform=ax.transAxes,
                    va="top", fontsize=7)  # fmt: skip
        # From 0.3 s before the first touchdown to 0.6 s after it: the impacts, not the flight.
        first = min(landed, default=0.3)
        ax.set_xlim(max(first - 0.3, 0.0), first + 0.6)
        ax.set_title(f"v0 = {v0s[i]:.2f} m/s")
        ax.set_xlabel("t (s)")
    np.atleast_1d(axes)[0].set_ylabel("F_y, both hands (N)")
    np.atleast_1d(axes)[-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_peak_vs_v0(episodes: dict[str, list[Episode]], path: Path, n_bins: int = 6) -> None:
    """Median peak per v0 bin with the interquartile range as the interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    edges = np.linspace(0, 1, n_bins + 1)
    for name, eps in episodes.items():
        arrested = [e for e in eps if e.arrested]  # peaks of arrested falls only
        if not arrested:
            ax.plot([], [], lw=0, label=f"{name}: no arrested fall")
            continue
        v0 = np.array([e.v0 for e in arrested])
        pk = np.array([e.peak_force_y for e in arrested])
        ax.scatter(v0, pk, s=6, alpha=0.35)
        centres, med, lo, hi = [], [], [], []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            sel = (v0 >= a) & (v0 <= b)
            if sel.any():
                centres.append((a + b) / 2)
                q = np.percentile(pk[sel], [25, 50, 75])
                lo.append(q[0])
                med.append(q[1])
                hi.append(q[2])
        line = ax.plot(centres, med, marker="o", label=name)[0]
        ax.fill_between(centres, lo, hi, color=line.get_color(), alpha=0.15)
    ax.axhline(2 * FRACTURE_LOAD, color="k", ls=":", lw=1, label="2 x 2142 N")
    ax.set_xlabel("v0 (m/s)")
    ax.set_ylabel("peak F_y of arrested falls, both hands (N)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_learning_curves(runs: list[Path], path: Path) -> None:
    """Training episodes (monitor.csv, rolling mean) and the periodic evaluations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
    rate_ax = ax1.twinx()
    rate_ax.set_ylabel("arrest rate (dotted)")
    rate_ax.set_ylim(0, 1.05)
    for i, run in enumerate(runs):
        steps, peak, arrested = _monitor(run / "monitor.csv")
        if arrested.size > 1:
            # peaks of arrested training falls only: a trunk impact has no hand force to count
            color = f"C{i % 10}"
            sel = arrested.astype(bool)
            w = max(1, min(200, int(sel.sum()) // 20))
            if sel.sum() >= w:
                kernel = np.ones(w) / w
                ax1.plot(steps[sel][w - 1 :], np.convolve(peak[sel], kernel, "valid"),
                         label=f"run {i}", color=color)  # fmt: skip
            w = max(1, min(200, arrested.size // 20))
            rate = np.convolve(arrested, np.ones(w) / w, "valid")
            rate_ax.plot(steps[w - 1 :], rate, ls=":", color=color)
        ev = run / "evaluations.npz"
        if ev.is_file():
            d = np.load(ev)
            r = d["results"]
            ax2.plot(d["timesteps"], r.mean(axis=1), marker="o", label=f"run {i}")
    ax1.set_xlabel("environment steps")
    ax1.set_ylabel("training: peak F_y of arrested falls (N), rolling mean")
    ax2.set_xlabel("environment steps")
    ax2.set_ylabel("eval return (= -peak/W - penalties)")
    for ax in (ax1, ax2):
        if ax.get_legend_handles_labels()[0]:  # no arrested fall, no evaluation: no legend
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _monitor(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(cumulative steps, peak_force_y, arrested as 0/1) of a monitor.csv, empty if none."""
    if not path.is_file():
        return np.zeros(0), np.zeros(0), np.zeros(0)
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    steps = np.cumsum([int(r["l"]) for r in rows]) if rows else np.zeros(0)
    peak = np.array([float(r["peak_force_y"]) for r in rows])
    arrested = np.array([r["arrested"] == "True" for r in rows], dtype=float)
    return steps, peak, arrested


def make_gif(
    env_id: str, env_kwargs: dict, scenarios: list[dict], policies: list, names: tuple[str, str],
    path: Path,
) -> None:  # fmt: skip
    """The middle scenario under two agents side by side (``names``: PPO's and another's)."""
    from PIL import Image

    from fallenv.render import Renderer

    renderer = Renderer()
    options = scenarios[len(scenarios) // 2]
    by_name = dict(policies)
    strips = []
    for name in names:
        env = make_env(env_id, **env_kwargs)
        obs, _ = env.reset(seed=0, options=options)
        policy = by_name[name]
        policy.reset(env)
        label = f"{name}, v0 = {env.scenario.v0:.2f} m/s"
        frames = [renderer.rgb_array(env.frame(label))]
        done = False
        while not done:
            obs, _, term, trunc, _ = env.step(policy.act(obs))
            done = term or trunc
            frames.append(renderer.rgb_array(env.frame(label)))
        strips.append(frames[::2])
    n = max(len(s) for s in strips)
    strips = [s + [s[-1]] * (n - len(s)) for s in strips]
    images = [Image.fromarray(np.concatenate([a, b], axis=1)) for a, b in zip(*strips, strict=True)]
    images[0].save(path, save_all=True, append_images=images[1:], duration=40, loop=0)
