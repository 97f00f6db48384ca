"""Documented arrest strategies for the elbow model: the excitations as pure functions of the row.

DeGoede & Ashton-Miller (2002, J Biomech 35:843-848) had young men arrest forward falls in three
ways: "arrest the fall naturally", a "stiff-arm landing", and the instructed "minimize the peak
hand forces" (the soft landing), and found the peak force correlated with the elbow angle at
impact, the wrist's impact velocity and the triceps' activity before impact. Each strategy here
is a ``Strategy``, and ``controls`` turns it and a state row into the six controls of
``fallenv.physics.elbow.integrator.advance`` (four excitations, two external torques, here 0).

What every strategy shares:

- a passive start: no excitation for ``REACTION_TIME`` after the release;
- the shoulder aims the arm along the direction of the fall: a proportional-derivative law on
  the excitations of the shoulder flexors and extensors drives phi2 to the angle at which the
  line from shoulder to wrist is perpendicular to body 1, i.e. along the shoulder's velocity
  while body 1 rotates about its pivot (``shoulder_target``). Giddins & Giddins (2020, Injury,
  ePub; 50 skateboarders' falls filmed) describe the "upper limb falling reflex" as aligning the
  upper limb with the direction of falling, the elbow mostly but not fully extended;
  proportional-derivative joint controllers on agonist and antagonist torque generators are
  how Lo & Ashton-Miller (2008, J Biomech Eng 130:041015) drove their forward-fall model;
- the elbow holds a target angle with a proportional-derivative law on its flexors and
  extensors, on top of a co-contraction of both that starts when the hand is predicted to land
  within ``CO_CONTRACTION_LEAD`` (time to contact = height / speed of descent of the wrist) and
  lasts to the end: biceps-triceps co-activation "occurs about 100 ms prior to impact"
  (Borrelli, Creath & Rogers 2019, J Biomech 99:109569), triceps activity "started about
  130 msec before impact" (Dietz, Noth & Schmidtbleicher 1981, J Physiol 311:113-125).

The three strategies (``STRATEGIES``; ``strategy(name)``):

- ``natural``: the elbow held at ``NATURAL_ELBOW_DEG`` = 30 deg, the mean elbow flexion at
  impact of Giddins & Giddins' (2020) falls (range 0-80 deg), with co-contraction
  ``NATURAL_CO_CONTRACTION``, the same law after touchdown (the elbow gives only as far as the
  load overcomes the muscles).
- ``stiff_arm``: the elbow locked straight, ``ElbowModelParameters(elbow="locked")`` (the
  model's exact 2-DOF reduction, phi3 = 0 at every instant): the limit of a stiff-arm landing,
  stiffer than any co-contraction (``model_for`` returns the locked model). The shoulder law is
  the natural one.
- ``soft``: the two changes DeGoede & Ashton-Miller (2002) found to go with lower forces that a
  subject can make without changing the fall itself: half the natural co-contraction before
  impact (less triceps activity), and from touchdown on an elbow that yields: its target moves
  from 30 deg to ``SOFT_YIELD_TO_DEG`` = 90 deg (the end of the push-up-like descent of Sran et
  al. 2010) over ``SOFT_YIELD_TIME``. Lo & Ashton-Miller (2008) predicted that arm retraction
  after contact cuts the peak wrist force by 28 %.

ASSUMPTIONS (no source gives them; chosen once, before any comparison, and not tuned to a row
of ``fallenv.validate``): ``REACTION_TIME``, the co-contraction levels, ``SOFT_YIELD_TIME`` and
the controller gains. The gains only make the laws track their targets (about 20 deg of error
saturates an excitation); ``tests/test_validate.py`` checks that they do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from fallenv.core.checks import check_choice, check_range
from fallenv.physics.elbow.kinematics import hand_position, hand_velocity
from fallenv.physics.elbow.model import ElbowModelParameters
from fallenv.physics.elbow.segments import Chain
from fallenv.physics.elbow.state import Field

STRATEGIES = ("stiff_arm", "natural", "soft")
"""DeGoede & Ashton-Miller's (2002) three landings, stiffest first."""

REACTION_TIME = 0.1
"""s, no excitation before this: ASSUMPTION, the order of the 73-114 ms muscle latencies after a
release from a forward lean (Thelen et al. 2000, J Electromyogr Kinesiol 10:93-101)."""

CO_CONTRACTION_LEAD = 0.1
"""s, elbow co-contraction starts when the wrist is predicted to land within this: "about 100 ms
prior to impact" (Borrelli et al. 2019)."""

NATURAL_ELBOW_DEG = 30.0
"""deg, elbow flexion held before impact: the mean at impact in Giddins & Giddins (2020)."""

NATURAL_CO_CONTRACTION = 0.3
"""Excitation of both elbow generators during co-contraction, natural landing: ASSUMPTION."""

SOFT_CO_CONTRACTION = 0.15
"""The soft landing's co-contraction, half the natural (DeGoede & Ashton-Miller 2002: force
correlated with pre-impact triceps EMG): ASSUMPTION, the factor."""

SOFT_YIELD_TO_DEG = 90.0
"""deg, where the soft landing's elbow target goes after touchdown: the 90 deg of elbow flexion
at the end of the descents of Sran et al. (2010) (ASSUMPTION that a soft landing aims there)."""

SOFT_YIELD_TIME = 0.25
"""s, the target moves to ``SOFT_YIELD_TO_DEG`` in this time after touchdown (240 deg/s):
ASSUMPTION, well inside the up to 1000 deg/s of elbow motion in forward falls (Dietz et al.
1981)."""

SHOULDER_GAIN = 3.0
"""excitation per rad of shoulder error (ASSUMPTION, a tracking gain: 19 deg saturates)."""
SHOULDER_DAMPING = 0.3
"""excitation per rad/s of shoulder rate (ASSUMPTION)."""
ELBOW_GAIN = 3.0
"""excitation per rad of elbow error (ASSUMPTION)."""
ELBOW_DAMPING = 0.3
"""excitation per rad/s of elbow rate (ASSUMPTION)."""


@dataclass(frozen=True)
class Strategy:
    """One arrest strategy: the elbow's targets and co-contraction, and the model it needs."""

    name: str
    elbow: str
    """``ElbowModelParameters.elbow`` the strategy runs on: ``locked`` for the stiff arm."""
    elbow_deg: float
    """deg, elbow target before touchdown (flexion positive)."""
    co_contraction: float
    """0..1, excitation of both elbow generators once the landing is near."""
    yield_to_deg: float
    """deg, elbow target reached ``yield_time`` after touchdown (= ``elbow_deg``: no yield)."""
    yield_time: float
    """s, duration of the yield (any positive value when there is none)."""

    def __post_init__(self) -> None:
        check_choice("elbow", self.elbow, ("free", "locked"))
        check_range("elbow_deg", self.elbow_deg, 0.0, 145.0)
        check_range("co_contraction", self.co_contraction, 0.0, 1.0)
        check_range("yield_to_deg", self.yield_to_deg, 0.0, 145.0)
        check_range("yield_time", self.yield_time, 0.0, 10.0, low_open=True)


_STRATEGIES = {
    "stiff_arm": Strategy("stiff_arm", "locked", 0.0, NATURAL_CO_CONTRACTION, 0.0, 1.0),
    "natural": Strategy("natural", "free", NATURAL_ELBOW_DEG, NATURAL_CO_CONTRACTION,
                        NATURAL_ELBOW_DEG, 1.0),
    "soft": Strategy("soft", "free", NATURAL_ELBOW_DEG, SOFT_CO_CONTRACTION, SOFT_YIELD_TO_DEG,
                     SOFT_YIELD_TIME),
}  # fmt: skip


def strategy(name: str) -> Strategy:
    """The documented strategy ``name`` (``STRATEGIES``)."""
    return _STRATEGIES[check_choice("name", name, STRATEGIES)]


def model_for(s: Strategy, p: ElbowModelParameters) -> ElbowModelParameters:
    """``p`` with the elbow mode the strategy needs (the stiff arm locks it)."""
    return replace(p, elbow=s.elbow)


def shoulder_target(c: Chain, phi3: float) -> float:
    """rad, the phi2 that puts the shoulder-to-wrist line perpendicular to body 1, forward.

    The wrist lies at the angle beta = atan2(l3 sin phi3, l2 + l3 cos phi3) from the upper
    arm, so the line is at theta2 + beta = phi1 + phi2 - pi + beta; perpendicular to body 1 and
    pointing forward (phi1 - pi/2, the direction the shoulder moves in while phi1 decreases)
    gives phi2 = pi/2 - beta, whatever phi1 is.
    """
    return 0.5 * math.pi - math.atan2(c.l3 * math.sin(phi3), c.l2 + c.l3 * math.cos(phi3))


def elbow_target(s: Strategy, t: float, touchdown_time: float) -> float:
    """rad, the elbow's target at time t (s): ``elbow_deg``, then the yield from touchdown."""
    start, end = math.radians(s.elbow_deg), math.radians(s.yield_to_deg)
    if math.isnan(touchdown_time) or t <= touchdown_time:
        return start
    return start + (end - start) * min((t - touchdown_time) / s.yield_time, 1.0)


def time_to_contact(c: Chain, row: np.ndarray) -> float:
    """s, the wrist's height over its speed of descent (inf while it rises or stands still);
    0 once it is on or below the floor."""
    phi1, phi2, phi3 = row[Field.PHI1], row[Field.PHI2], row[Field.PHI3]
    _, y = hand_position(c, phi1, phi2, phi3)
    if y <= 0.0:
        return 0.0
    _, vy = hand_velocity(c, phi1, row[Field.DPHI1], phi2, row[Field.DPHI2], phi3,
                          row[Field.DPHI3])  # fmt: skip
    return y / -vy if vy < 0.0 else math.inf


def _antagonists(drive: float, tone: float) -> tuple[float, float]:
    """(agonist, antagonist) excitations for a signed drive on top of a common tone, 0..1."""
    return min(tone + max(drive, 0.0), 1.0), min(tone + max(-drive, 0.0), 1.0)


def elbow_excitations(s: Strategy, c: Chain, row: np.ndarray) -> tuple[float, float]:
    """(flexors, extensors): the elbow's excitations of the strategy at the row's state, its
    target held under the co-contraction that starts as the landing nears (``controls``)."""
    phi3, dphi3 = row[Field.PHI3], row[Field.DPHI3]
    touched = not math.isnan(row[Field.TOUCHDOWN_TIME])
    near = touched or time_to_contact(c, row) < CO_CONTRACTION_LEAD
    tone = s.co_contraction if near else 0.0
    # Positive: the elbow is more flexed than its target (or flexing): the extensors push back.
    elbow = ELBOW_GAIN * (phi3 - elbow_target(s, row[Field.T], row[Field.TOUCHDOWN_TIME]))
    elbow += ELBOW_DAMPING * dphi3
    extensors, flexors = _antagonists(elbow, tone)
    return flexors, extensors


def controls(s: Strategy, c: Chain, row: np.ndarray) -> np.ndarray:
    """The six controls of ``advance`` for the strategy at the row's state: excitations of
    shoulder flexors, shoulder extensors, elbow flexors, elbow extensors, then zero external
    torques. ``c``: the model's ``Chain`` (``ChainParameters.record()``)."""
    u = np.zeros(6)
    if row[Field.T] < REACTION_TIME:
        return u
    shoulder = SHOULDER_GAIN * (shoulder_target(c, row[Field.PHI3]) - row[Field.PHI2])
    shoulder -= SHOULDER_DAMPING * row[Field.DPHI2]
    u[0], u[1] = _antagonists(shoulder, 0.0)
    u[2], u[3] = elbow_excitations(s, c, row)
    return u
