"""The paper's claims C1-C5 (Sect. 3; see the model notes) as quantified checks on Figs. 4-9.

Every scenario comes from ``fallenv/data/paper_figures.yaml`` through ``fallenv.reproduce``;
forces are per hand (the model's F_y / 2). The thresholds are set from what the printed model
gives, with a margin, and so that a broken ingredient (damping ignored, arm mapping turned
round, v0 not fed into (26)) fails them. Claims the printed model does not reproduce are strict
xfails whose reason gives the measured numbers.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from fallenv import reproduce
from fallenv.reproduce import CurveResult


@pytest.fixture(scope="module")
def results() -> list[CurveResult]:
    return reproduce.run_figures(reproduce.load_config())


def curves(results: list[CurveResult], figure: str, panel: str | None = None) -> list[CurveResult]:
    chosen = [r for r in results if r.figure == figure and (panel is None or r.panel == panel)]
    assert chosen, f"no curves for {figure} {panel or ''}"
    return chosen


def sorted_by(group: list[CurveResult], key: str) -> list[CurveResult]:
    return sorted(group, key=lambda r: getattr(r, key))


def peaks(group: list[CurveResult]) -> np.ndarray:
    """N, Fy,max per hand."""
    return np.array([r.peak_force_y_per_hand for r in group])


def spread(values: np.ndarray) -> float:
    """Relative spread (max - min) / mean."""
    return float(np.ptp(values) / np.mean(values))


def strictly_increasing(values) -> bool:
    return bool(np.all(np.diff(values) > 0.0))


def strictly_decreasing(values) -> bool:
    return bool(np.all(np.diff(values) < 0.0))


# ---------------------------------------------------------------------------------------------
# Preconditions of the comparisons


def test_every_peak_is_the_first_impact(results):
    """The figures' t_max stop before the printed model's spin-through second contacts, so each
    Fy,max is that of the first contact (between the first touchdown and the first lift-off)."""
    for r in results:
        assert np.isfinite(r.touchdown_time), (r.figure, r.panel)
        assert r.touchdown_time <= r.peak_time <= r.t_max, (r.figure, r.panel)
        if np.isfinite(r.liftoff_time):
            assert r.peak_time <= r.liftoff_time, (r.figure, r.panel, r.v0, r.lam)


def test_arm_angle_at_touchdown_is_phi_arm(results):
    """With v0 = 0 the arm has reached phi0 long before touchdown, so the arm's angle from the
    vertical at touchdown is the configured phi_Arm (the interpretation of phi_Arm)."""
    for r in curves(results, "fig4"):
        assert r.arm_angle_at_touchdown_deg == pytest.approx(r.arm_angle_deg, abs=0.5)


# ---------------------------------------------------------------------------------------------
# C1 (Fig. 4; v0 = 0, lambda = 4): phi_Arm has little influence on Fy,max; a larger phi_Arm gives
# a slightly larger Fy,max and a shorter fall. Model: 2175-2346 N, spread 7.5 %; touchdown
# 1.457 -> 1.416 s.

C1_MAX_SPREAD = 0.10


def test_c1_arm_angle_has_little_influence(results):
    group = sorted_by(curves(results, "fig4"), "arm_angle_deg")
    assert len(group) >= 3
    f = peaks(group)
    assert spread(f) < C1_MAX_SPREAD
    assert strictly_increasing(f)
    assert strictly_decreasing([r.touchdown_time for r in group])


# ---------------------------------------------------------------------------------------------
# C2 (Fig. 5; v0 = 0, phi_Arm = 13.5): a larger lambda shortens the fall without significantly
# changing Fy,max. Model: touchdown 1.650 -> 1.116 s (x 0.68) over lambda 2 -> 10; Fy,max
# 2267-2333 N, spread 2.9 %.

C2_MAX_SPREAD = 0.05
C2_MAX_TOUCHDOWN_RATIO = 0.8


def test_c2_lambda_shortens_the_fall_not_the_force(results):
    group = sorted_by(curves(results, "fig5"), "lam")
    assert len(group) >= 3
    touchdown = np.array([r.touchdown_time for r in group])
    assert strictly_decreasing(touchdown)
    assert touchdown[-1] / touchdown[0] < C2_MAX_TOUCHDOWN_RATIO
    assert spread(peaks(group)) < C2_MAX_SPREAD


# ---------------------------------------------------------------------------------------------
# C3 (Fig. 6 against Fig. 5): at v0 = 2 m/s lambda influences Fy,max more than at v0 = 0.
# Model: spread over the same lambda set 15.2 % (7341-8567 N) at v0 = 2, 2.9 % at v0 = 0.

C3_MIN_SPREAD = 0.10
C3_MIN_RATIO = 3.0


def test_c3_lambda_matters_more_at_high_speed(results):
    slow, fast = curves(results, "fig5"), curves(results, "fig6")
    assert {r.lam for r in slow} == {r.lam for r in fast}
    assert {r.v0 for r in fast} == {2.0}
    fast_spread = spread(peaks(fast))
    assert fast_spread > C3_MIN_SPREAD
    assert fast_spread > C3_MIN_RATIO * spread(peaks(slow))


# ---------------------------------------------------------------------------------------------
# C4 (Figs. 7-8): a higher v0 (with lambda raised along) gives a faster fall and a larger Fy,max,
# and phi_Arm matters more. Model, Fig. 8: Fy,max 2175-2346 N at v0 = 0, 8260-8452 N at v0 = 2
# (x 3.6); the hand's impact speed rises from 4.3-4.7 m/s to 16.0-16.5 m/s.

C4_MIN_FORCE_RATIO = 3.0


@pytest.mark.parametrize("figure", ["fig7", "fig8"])
def test_c4_faster_fall_and_larger_force_with_v0(results, figure):
    panels = {r.panel for r in curves(results, figure)}
    assert len(panels) == 4
    for panel in panels:
        group = sorted_by(curves(results, figure, panel), "v0")
        assert strictly_increasing([r.lam for r in group]), "lambda is tied to v0"
        f = peaks(group)
        assert strictly_increasing(f), panel
        assert f[-1] / f[0] > C4_MIN_FORCE_RATIO, panel
        assert strictly_decreasing([r.touchdown_time for r in group]), panel
        assert strictly_increasing([r.impact_speed for r in group]), panel


def _arm_spread_by_v0(results) -> dict[float, float]:
    """v0 -> relative spread of Fy,max over Fig. 8's arm angles."""
    group = curves(results, "fig8")
    return {
        v0: spread(peaks([r for r in group if r.v0 == v0])) for v0 in sorted({r.v0 for r in group})
    }


@pytest.mark.xfail(
    strict=True,
    reason="printed model: phi_Arm matters less, not more, at high v0. The relative spread of "
    "Fy,max over phi_Arm 5-15 deg falls from 7.5 % at v0 = 0 (2175-2346 N) to 2.3 % at "
    "v0 = 2 m/s (8260-8452 N); in newtons it goes 171, 106, 97, 136, 192 N at v0 = 0, 0.5, 1, "
    "1.5, 2 m/s, so it is not monotonic either. Not an effect of tying lambda to v0: with "
    "lambda held at 4 the relative spread also falls, 7.5 % -> 2.0 %",
)
def test_c4_arm_angle_matters_more_at_high_speed(results):
    by_v0 = _arm_spread_by_v0(results)
    v0s = sorted(by_v0)
    assert by_v0[v0s[-1]] > by_v0[v0s[0]]


# ---------------------------------------------------------------------------------------------
# C5 (Fig. 9; phi_Arm = 13.5, v0 = 2, lambda = 8): ground damping b has the largest effect on
# Fy,max, stiffness k does not essentially affect it. Compared as the relative spread over b
# (500-2000 N s/m, x 4) against that over k (5000-25000 N/m, x 5), in panel pairs that share
# a curve. Model: (a) 0.89 vs (b) 0.13 (ratio 6.9); (c) 1.17 vs (d) 0.66 (ratio 1.8).

C5_MIN_RATIO = 3.0
C5_MIN_DAMPING_SPREAD = 0.5


def _ground_spreads(results, b_panel: str, k_panel: str) -> tuple[float, float]:
    over_b = curves(results, "fig9", b_panel)
    over_k = curves(results, "fig9", k_panel)
    assert len({r.ground_damping for r in over_b}) == len(over_b) >= 3
    assert len({r.ground_stiffness for r in over_k}) == len(over_k) >= 3
    return spread(peaks(over_b)), spread(peaks(over_k))


def test_c5_damping_dominates_on_the_papers_ground(results):
    """Panels (a) (k = 16000, b varies) and (b) (b = 1000, k varies), the paper's ground."""
    over_b, over_k = _ground_spreads(results, "a", "b")
    assert over_b > C5_MIN_DAMPING_SPREAD
    assert over_b > C5_MIN_RATIO * over_k


@pytest.mark.xfail(
    strict=True,
    reason="printed model: on the soft ground of panels (c)-(d) k matters almost as much as b. "
    "Fy,max per hand over b = 500-2000 at k = 5000 spreads 117 % (4352-16396 N), over "
    "k = 5000-25000 at b = 500 it spreads 66 % (4352-8458 N): a ratio of 1.8, not >= 3. With "
    "b = 500 the touchdown jump b |y'| is small and the stiffness term sets the peak",
)
def test_c5_damping_dominates_on_soft_ground(results):
    """Panels (c) (k = 5000, b varies) and (d) (b = 500, k varies)."""
    over_b, over_k = _ground_spreads(results, "c", "d")
    assert over_b > C5_MIN_DAMPING_SPREAD
    assert over_b > C5_MIN_RATIO * over_k


# ---------------------------------------------------------------------------------------------
# The command line


@pytest.mark.slow
def test_main_writes_figures_and_csv(tmp_path, results):
    assert reproduce.main(["--out", tmp_path]) == 0
    for n in range(4, 10):
        png = tmp_path / f"fig{n}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png.name
    with (tmp_path / reproduce.CSV_NAME).open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(results)
    assert tuple(rows[0]) == reproduce.CSV_COLUMNS
    assert {row["figure"] for row in rows} == {f"fig{n}" for n in range(4, 10)}
    first = rows[0]
    assert float(first["peak_force_y_per_hand_N"]) == pytest.approx(
        float(first["peak_force_y_both_N"]) / 2.0, rel=1e-5
    )


def test_main_reports_a_missing_config(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        reproduce.main(["--config", tmp_path / "missing.yaml", "--out", tmp_path])
    assert exc.value.code == 2
    assert "not found" in capsys.readouterr().err


def test_config_rejects_a_float_written_as_1e3(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "figures:\n  fig4:\n    layout: histories_and_peaks\n    t_max: 1.0\n"
        "    panels:\n      - label: a\n        curves:\n          - {ground_damping: 1e3}\n"
    )
    with pytest.raises(ValueError, match="1.0e"):
        reproduce.load_config(bad)
