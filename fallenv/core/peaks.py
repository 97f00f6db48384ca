"""The running peak of a sampled force, refined between samples (both models' integrators).

A fixed step samples F_y at its ends only; where the middle of three samples is the largest, the
vertex of the parabola through them estimates the maximum in between, so a peak inside a step is
not under-reported.
"""

from __future__ import annotations

import numpy as np

from fallenv.core.jit import kernel


@kernel
def parabola_vertex(
    ta: float, fa: float, tb: float, fb: float, t: float, f: float
) -> tuple[bool, float, float]:
    """(found, time, value) of the maximum of the parabola through (ta, fa), (tb, fb), (t, f)
    when (tb, fb) is the largest of three ordered samples and the parabola opens downwards and
    peaks between ta and t; found False otherwise (NaN samples never qualify)."""
    if not (fb >= fa and fb >= f and t > tb > ta):
        return False, 0.0, 0.0
    d1 = (fb - fa) / (tb - ta)
    d2 = (f - fb) / (t - tb)
    curv = (d2 - d1) / (t - ta)
    if curv < 0.0:
        tv = 0.5 * (ta + tb) - d1 / (2.0 * curv)
        if ta <= tv <= t:
            return True, tv, fb + (tv - tb) * (d1 + curv * (tv - ta))
    return False, 0.0, 0.0


@kernel
def note_peak(row: np.ndarray, t: float, fy: float, fields: tuple) -> None:
    """Raise the row's running peak to ``fy`` at ``t`` if it is higher. ``fields`` are the row's
    indices of (peak, peak time, sample a time, sample a value, sample b time, sample b value)."""
    if fy > row[fields[0]]:
        row[fields[0]] = fy
        row[fields[1]] = t


@kernel
def shift_contact_samples(row: np.ndarray, t: float, fy: float, fields: tuple) -> None:
    """Keep (t, fy) as the newest of the two samples of the contact phase, and in the peak."""
    row[fields[2]], row[fields[3]] = row[fields[4]], row[fields[5]]
    row[fields[4]], row[fields[5]] = t, fy
    note_peak(row, t, fy, fields)


@kernel
def note_contact_sample(row: np.ndarray, t: float, fy: float, fields: tuple) -> None:
    """Track the samples of F_y of the current contact phase (the last two in the row), refining
    an interior maximum by ``parabola_vertex``."""
    ta, fa, tb, fb = row[fields[2]], row[fields[3]], row[fields[4]], row[fields[5]]
    found, tv, fv = parabola_vertex(ta, fa, tb, fb, t, fy)
    if found:
        note_peak(row, tv, fv, fields)
    shift_contact_samples(row, t, fy, fields)


@kernel
def start_contact_samples(row: np.ndarray, t: float, fy: float, fields: tuple) -> None:
    """A new contact phase (or a kink in F_y(t)): forget the samples, keep the peak."""
    row[fields[2]] = np.nan
    row[fields[3]] = np.nan
    row[fields[4]] = t
    row[fields[5]] = fy
    note_peak(row, t, fy, fields)
