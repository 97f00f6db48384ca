"""``python -m fallenv.reproduce``: the paper's Figs. 4-9 from ``fallenv/data/paper_figures.yaml``.

Reads the figures' scenario sets, runs every curve with ``fallenv.simulate``, writes
``paper_figures.csv`` (a row per curve) and ``fig4.png`` ... ``fig9.png`` into the output folder.

The model's F_y is the force on both hands (body 2 carries both arms); the paper's figures speak of
the single hand, so plots show F_y / 2 and the CSV gives both.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fallenv.core.checks import check_extras, check_output_folder
from fallenv.physics.paper.kinematics import hand_velocity, shoulder_position
from fallenv.physics.paper.parameters import DYNAMICS, PAPER
from fallenv.physics.paper.scenario import check_scenario_value
from fallenv.simulate import Trajectory, simulate

DEFAULT_CONFIG = Path(__file__).resolve().parent / "data" / "paper_figures.yaml"
"""The figures' scenarios, shipped with the package so that an installed wheel finds them."""
DEFAULT_OUT = Path("runs") / "reproduce"
CSV_NAME = "paper_figures.csv"
LAYOUTS = ("histories_and_peaks", "history_grid", "peaks_vs_v0")
SCENARIO_KEYS = ("arm_angle_deg", "v0", "lam", "ground_stiffness", "ground_damping")
"""The parameters a curve may set, all passed to ``fallenv.simulate`` by name."""
_SCENARIO_DEFAULTS = {k: getattr(PAPER, k) for k in SCENARIO_KEYS}

CSV_COLUMNS = (
    "figure",
    "panel",
    "arm_angle_deg",
    "phi0_deg",
    "v0",
    "lam",
    "ground_stiffness",
    "ground_damping",
    "dynamics",
    "t_max",
    "peak_force_y_both_N",
    "peak_force_y_per_hand_N",
    "peak_body_weights",
    "peak_time_s",
    "touchdown_time_s",
)

Progress = Callable[[str], None]


# ---------------------------------------------------------------------------------------------
# Configuration


def load_config(path: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """The figures' configuration (``DEFAULT_CONFIG`` unless ``path``), checked.

    Raises ``FileNotFoundError`` if the file is missing and ``ValueError`` if a figure, panel or
    curve is malformed, naming the offending entry.
    """
    import yaml  # not a runtime dependency of fallenv: only the figures need it

    path = Path(path) if path is not None else DEFAULT_CONFIG
    if not path.is_file():
        raise FileNotFoundError(
            f"figure configuration not found: {path} "
            "(run from a checkout of the repository or pass --config PATH)"
        )
    try:
        with path.open(encoding="utf-8") as f:
            config = yaml.safe_load(f)
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: not valid YAML: {e}") from None
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text (YAML) file") from None
    _check_config(config, str(path))
    return config


def _check_config(config: Any, where: str) -> None:
    if not isinstance(config, dict) or not isinstance(config.get("figures"), dict):
        raise ValueError(f"{where}: expected a mapping with a 'figures' mapping")
    _check_params(config.get("defaults", {}), f"{where}: defaults")
    if config.get("dynamics", "paper") not in DYNAMICS:
        raise ValueError(f"{where}: dynamics must be one of {DYNAMICS}")
    for name, fig in config["figures"].items():
        here = f"{where}: figures.{name}"
        if not isinstance(fig, dict):
            raise ValueError(f"{here}: expected a mapping (title, layout, t_max, panels)")
        if fig.get("layout") not in LAYOUTS:
            raise ValueError(f"{here}: layout must be one of {LAYOUTS}, not {fig.get('layout')!r}")
        t_max = _number(fig.get("t_max"), f"{here}.t_max")
        if not t_max > 0.0:
            raise ValueError(f"{here}.t_max must be positive (s), not {t_max}")
        panels = fig.get("panels")
        if not isinstance(panels, list) or not panels:
            raise ValueError(f"{here}: 'panels' must be a non-empty list")
        if fig["layout"] == "history_grid" and len(panels) != 4:
            raise ValueError(f"{here}: a history_grid has 4 panels, not {len(panels)}")
        for i, panel in enumerate(panels):
            if not isinstance(panel, dict):
                raise ValueError(f"{here}.panels[{i}]: expected a mapping (label, fixed, curves)")
            _check_params(panel.get("fixed", {}), f"{here}.panels[{i}].fixed")
            curves = panel.get("curves")
            if not isinstance(curves, list) or not curves:
                raise ValueError(f"{here}.panels[{i}]: 'curves' must be a non-empty list")
            for j, curve in enumerate(curves):
                _check_params(curve, f"{here}.panels[{i}].curves[{j}]")


def _check_params(params: Any, where: str) -> None:
    if not isinstance(params, dict):
        raise ValueError(f"{where}: expected a mapping of scenario parameters")
    for key, value in params.items():
        if key not in SCENARIO_KEYS:
            raise ValueError(f"{where}: unknown parameter {key!r} (known: {SCENARIO_KEYS})")
        try:  # the accepted range, before any curve is simulated
            check_scenario_value(key, _number(value, f"{where}.{key}"))
        except ValueError as e:
            raise ValueError(f"{where}.{key}: {e}") from None


def _number(value: Any, where: str) -> float:
    # PyYAML reads "1e3" as a string: say so rather than fail deep inside the simulation.
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{where}: expected a number, got {value!r} (write 1.0e+3, not 1e3)")
    return float(value)


# ---------------------------------------------------------------------------------------------
# Running the scenarios


@dataclass(frozen=True)
class CurveResult:
    """One curve of one figure: its scenario (SI units, angles in degrees) and its trajectory."""

    figure: str
    panel: str
    arm_angle_deg: float
    """deg, phi_Arm as configured."""
    v0: float
    """m/s."""
    lam: float
    """1/s."""
    ground_stiffness: float
    """N/m."""
    ground_damping: float
    """N s/m."""
    dynamics: str
    t_max: float
    """s, the simulated time."""
    trajectory: Trajectory

    @property
    def phi0_deg(self) -> float:
        """deg, the final shoulder angle of (20) that phi_Arm maps to."""
        return math.degrees(self.trajectory.scenario.phi0)

    @property
    def peak_force_y_both(self) -> float:
        """N, both hands: the model's Fy,max over [0, t_max]."""
        return self.trajectory.peak_force_y

    @property
    def peak_force_y_per_hand(self) -> float:
        """N, the figures' single hand: half the model's force."""
        return self.trajectory.peak_force_y_per_hand

    @property
    def peak_body_weights(self) -> float:
        """Fy,max (both hands) in body weights (m1 + m2) g."""
        return self.trajectory.peak_body_weights

    @property
    def peak_time(self) -> float:
        """s, when Fy,max occurs."""
        return self.trajectory.peak_time

    @property
    def touchdown_time(self) -> float:
        """s, first touchdown (NaN if the hand never lands)."""
        return self.trajectory.touchdown_time

    @property
    def liftoff_time(self) -> float:
        """s, first lift-off after the first touchdown (NaN if none)."""
        return self.trajectory.liftoff_time

    @property
    def impact_speed(self) -> float:
        """m/s, the hand's downward speed at the first touchdown (NaN if it never lands)."""
        i = self._touchdown_index()
        if i is None:
            return math.nan
        tr = self.trajectory
        _, dy = hand_velocity(
            tr.scenario.model.body, tr.phi1[i], tr.dphi1[i], tr.phi2[i], tr.dphi2[i]
        )
        return -float(dy)

    @property
    def arm_angle_at_touchdown_deg(self) -> float:
        """deg, the arm's angle from the vertical at the first touchdown (forward positive)."""
        i = self._touchdown_index()
        if i is None:
            return math.nan
        tr = self.trajectory
        sx, sy = shoulder_position(tr.scenario.model.body, tr.phi1[i])
        hx, hy = tr.hand[i]
        return math.degrees(math.atan2(hx - sx, sy - hy))

    def _touchdown_index(self) -> int | None:
        tr = self.trajectory
        if not math.isfinite(tr.touchdown_time):
            return None
        # The trajectory repeats the touchdown state twice (before and after the switch).
        return int(np.flatnonzero(tr.t == tr.touchdown_time)[0])

    def csv_row(self) -> dict[str, str]:
        values = {
            "figure": self.figure,
            "panel": self.panel,
            "arm_angle_deg": self.arm_angle_deg,
            "phi0_deg": self.phi0_deg,
            "v0": self.v0,
            "lam": self.lam,
            "ground_stiffness": self.ground_stiffness,
            "ground_damping": self.ground_damping,
            "dynamics": self.dynamics,
            "t_max": self.t_max,
            "peak_force_y_both_N": self.peak_force_y_both,
            "peak_force_y_per_hand_N": self.peak_force_y_per_hand,
            "peak_body_weights": self.peak_body_weights,
            "peak_time_s": self.peak_time,
            "touchdown_time_s": self.touchdown_time,
        }
        return {k: f"{v:.6g}" if isinstance(v, float) else str(v) for k, v in values.items()}


def figure_curves(
    fig: dict[str, Any], defaults: dict[str, Any]
) -> Iterator[tuple[dict[str, Any], dict[str, float]]]:
    """(panel, scenario parameters) of every curve of one figure of the configuration."""
    for panel in fig["panels"]:
        for curve in panel["curves"]:
            merged = {**_SCENARIO_DEFAULTS, **defaults, **panel.get("fixed", {}), **curve}
            yield panel, {key: float(merged[key]) for key in SCENARIO_KEYS}


def run_figures(
    config: dict[str, Any], *, dynamics: str | None = None, progress: Progress | None = None
) -> list[CurveResult]:
    """Simulate every curve of every figure of ``config`` (as ``load_config`` returns it).

    ``dynamics`` overrides the configuration's; ``progress`` receives one line per figure.
    Results are in the configuration's order: figure, panel, curve.
    """
    dynamics = dynamics or config.get("dynamics", "paper")
    if dynamics not in DYNAMICS:
        raise ValueError(f"dynamics must be one of {DYNAMICS}, not {dynamics!r}")
    defaults = config.get("defaults", {})
    results: list[CurveResult] = []
    for name, fig in config["figures"].items():
        start = time.perf_counter()
        t_max = float(fig["t_max"])
        n = 0
        for panel, params in figure_curves(fig, defaults):
            trajectory = simulate(**params, dynamics=dynamics, t_max=t_max)
            results.append(
                CurveResult(
                    figure=name,
                    panel=str(panel["label"]),
                    **params,
                    dynamics=dynamics,
                    t_max=t_max,
                    trajectory=trajectory,
                )
            )
            n += 1
        if progress is not None:
            progress(f"{name}: {n} curves simulated in {time.perf_counter() - start:.2f} s")
    return results


def write_csv(results: Sequence[CurveResult], path: str | os.PathLike[str]) -> None:
    """One row per curve, columns ``CSV_COLUMNS`` (SI units, angles in degrees)."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_COLUMNS)
        writer.writeheader()
        for result in results:
            writer.writerow(result.csv_row())


# ---------------------------------------------------------------------------------------------
# Drawing

DPI = 90
PER_HAND = r"$F_y$ per hand (N)"
PER_HAND_NOTE = "force per hand = model force / 2 (body 2 holds both arms)"
_LABELS = {
    "arm_angle_deg": (r"$\phi_{Arm}$", "°"),
    "v0": (r"$v_0$", " m/s"),
    "lam": (r"$\lambda$", " 1/s"),
    "ground_stiffness": ("k", " N/m"),
    "ground_damping": ("b", " N s/m"),
}


def draw_figures(
    config: dict[str, Any], results: Sequence[CurveResult], out: Path, progress: Progress | None
) -> list[Path]:
    """Draw every figure of ``config`` from ``results`` into ``out/<figure>.png``."""
    paths = []
    for name, fig in config["figures"].items():
        mine = [r for r in results if r.figure == name]
        path = out / f"{name}.png"
        _DRAW[fig["layout"]](fig, mine, path)
        paths.append(path)
        if progress is not None:
            progress(f"{name}: drawn to {path}")
    return paths


def _new_figure(size: tuple[float, float]):
    # The object-oriented API needs no pyplot and no GUI backend, so headless machines work.
    from matplotlib.figure import Figure

    return Figure(figsize=size, dpi=DPI, layout="constrained")


def _groups(fig: dict[str, Any], results: Sequence[CurveResult]) -> list[list[CurveResult]]:
    """``results`` split by panel, in the configuration's order."""
    return [[r for r in results if r.panel == str(p["label"])] for p in fig["panels"]]


def _varying(results: Sequence[CurveResult]) -> list[str]:
    return [k for k in SCENARIO_KEYS if len({getattr(r, k) for r in results}) > 1]


def _shared(results: Sequence[CurveResult]) -> list[str]:
    return [k for k in SCENARIO_KEYS if len({getattr(r, k) for r in results}) == 1]


def _describe(result: CurveResult, keys: Sequence[str]) -> str:
    parts = []
    for key in keys:
        symbol, unit = _LABELS[key]
        parts.append(f"{symbol} = {getattr(result, key):g}{unit}")
    return ", ".join(parts)


def _histories(ax, results: Sequence[CurveResult], t_max: float) -> None:
    keys = _varying(results)
    for r in results:
        tr = r.trajectory
        ax.plot(tr.t, tr.force_y / 2.0, lw=1.2, label=_describe(r, keys) or None)
    ax.set_xlim(0.0, t_max)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(PER_HAND)
    ax.grid(alpha=0.3)
    if keys:
        ax.legend(fontsize=7)


def _draw_histories_and_peaks(fig: dict[str, Any], results: Sequence[CurveResult], path: Path):
    figure = _new_figure((10.0, 4.0))
    ax_t, ax_b = figure.subplots(1, 2, width_ratios=(3, 2))
    _histories(ax_t, results, fig["t_max"])
    ax_t.set_title("(a) time histories", fontsize=9)
    keys = _varying(results)
    labels = [_describe(r, keys) for r in results]
    peaks = [r.peak_force_y_per_hand for r in results]
    colours = [f"C{i}" for i in range(len(results))]
    bars = ax_b.bar(range(len(results)), peaks, color=colours)
    ax_b.bar_label(bars, fmt="%.0f", fontsize=7)
    ax_b.set_xticks(range(len(results)), labels, rotation=20, ha="right", fontsize=7)
    ax_b.set_ylabel(r"$F_{y,max}$ per hand (N)")
    ax_b.set_title(r"(b) maximum values $F_{y,max}$", fontsize=9)
    ax_b.grid(axis="y", alpha=0.3)
    figure.suptitle(
        f"{fig['title']}\n{_describe(results[0], _shared(results))}; {PER_HAND_NOTE}", fontsize=9
    )
    figure.savefig(path)


def _draw_history_grid(fig: dict[str, Any], results: Sequence[CurveResult], path: Path):
    figure = _new_figure((10.0, 7.0))
    axes = figure.subplots(2, 2).ravel()
    for ax, panel, group in zip(axes, fig["panels"], _groups(fig, results), strict=True):
        _histories(ax, group, fig["t_max"])
        ax.set_title(
            f"({panel['label']}) {_describe(group[0], list(panel.get('fixed', {})))}", fontsize=9
        )
    figure.suptitle(f"{fig['title']}\n{PER_HAND_NOTE}", fontsize=9)
    figure.savefig(path)


def _draw_peaks_vs_v0(fig: dict[str, Any], results: Sequence[CurveResult], path: Path):
    figure = _new_figure((7.0, 4.5))
    ax = figure.subplots()
    for panel, group in zip(fig["panels"], _groups(fig, results), strict=True):
        ax.plot(
            [r.v0 for r in group],
            [r.peak_force_y_per_hand for r in group],
            "o-",
            ms=4,
            label=_describe(group[0], list(panel.get("fixed", {}))),
        )
    ax.set_xlabel(r"initial velocity $v_0$ (m/s)")
    ax.set_ylabel(r"$F_{y,max}$ per hand (N)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    figure.suptitle(f"{fig['title']}\n{PER_HAND_NOTE}", fontsize=9)
    figure.savefig(path)


_DRAW = {
    "histories_and_peaks": _draw_histories_and_peaks,
    "history_grid": _draw_history_grid,
    "peaks_vs_v0": _draw_peaks_vs_v0,
}


# ---------------------------------------------------------------------------------------------
# Command line


EXTRAS = {"matplotlib": "matplotlib", "yaml": "PyYAML"}
"""What the command imports beyond fallenv's own dependencies (import name: pip name)."""


def main(argv: Sequence[str | os.PathLike[str]] | None = None) -> int:
    """``fallenv-reproduce``: load the configuration, run it, write the CSV, draw the figures."""
    parser = argparse.ArgumentParser(
        prog="fallenv-reproduce", description="Reproduce the paper's Figs. 4-9 with fallenv."
    )
    parser.add_argument(
        "--out", type=Path, default=DEFAULT_OUT, help=f"output folder (default: {DEFAULT_OUT})"
    )
    parser.add_argument(
        "--config",
        type=Path,
        default=None,
        help="figure configuration (default: the package's data/paper_figures.yaml)",
    )
    parser.add_argument(
        "--dynamics",
        choices=DYNAMICS,
        default=None,
        help="equations to integrate (default: the configuration's, 'paper')",
    )
    args = parser.parse_args(None if argv is None else [os.fspath(a) for a in argv])
    try:  # before any work: the extra it draws with, and a folder it can write
        check_extras(EXTRAS, "figures")
        check_output_folder(args.out)
    except (ImportError, ValueError) as exc:
        parser.error(str(exc))

    def progress(line: str) -> None:
        print(f"[reproduce] {line}", file=sys.stderr, flush=True)

    start = time.perf_counter()
    try:
        config = load_config(args.config)
    except (FileNotFoundError, ValueError) as exc:
        parser.error(str(exc))
    results = run_figures(config, dynamics=args.dynamics, progress=progress)
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(results, args.out / CSV_NAME)
    progress(f"{len(results)} rows written to {args.out / CSV_NAME}")
    draw_figures(config, results, args.out, progress)
    progress(f"done in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
