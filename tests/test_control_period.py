"""``train/control_period.py`` and the elbow envelope's falls it plays."""

from __future__ import annotations

import csv

from train import control_period
from train.common.scenarios import elbow_envelope_cells, elbow_envelope_falls


def test_falls_cover_every_cell_evenly_and_reproducibly():
    cells = elbow_envelope_cells()
    falls = elbow_envelope_falls(len(cells) * 3)
    assert falls == elbow_envelope_falls(len(cells) * 3)
    for cell in cells:
        mine = [f for f in falls if (f["start"], f["surface"]) == (cell.start, cell.surface)
                and cell.v0[0] <= f["v0"] <= cell.v0[1]]  # fmt: skip
        assert len(mine) >= 3
    assert elbow_envelope_falls(5) == falls[:5]  # a smaller study plays the first falls


def test_the_study_compares_every_agent_and_period_with_one_ms(tmp_path, capsys):
    control_period.main(["--falls", "2", "--out", str(tmp_path)])
    with open(tmp_path / "control_period.csv") as f:
        rows = list(csv.DictReader(f))
    periods = len(control_period.PERIODS) + 1
    assert len(rows) == len(control_period.AGENTS) * 2 * periods
    table = capsys.readouterr().out
    for name in control_period.AGENTS:
        # the reference agrees with itself: a row that could not say 100 % is a broken table
        assert f"| {name} | 1 ms | 100.0 % |" in table
