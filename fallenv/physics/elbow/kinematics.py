"""Points of the three-link chain and their velocities and accelerations.

Feet at the origin, x forward, y up, as in the paper. Generalised coordinates:

- phi1, body 1's angle from the +x axis (standing: pi/2), as in the paper;
- phi2, the shoulder angle from body 1 to the upper arms, as in the paper (arms along the body:
  0; raising them forward: positive);
- phi3, the elbow angle from the upper arms to the forearms: 0 straight, FLEXION POSITIVE, in
  the same sense as phi2 (counter-clockwise in the paper's figure, the person facing +x): with
  the arm hanging (phi2 = 0), phi3 = pi/2 points the forearm forward, along +x.

Absolute angles from the +x axis: theta1 = phi1, theta2 = phi1 + phi2 - pi (the paper's
alpha = pi - theta1 - phi2 gives theta2 = -alpha), theta3 = theta2 + phi3. Each body's points lie
along its axis e_k = (cos theta_k, sin theta_k): shoulder l1 e1, elbow + l2 e2, hand (wrist)
+ l3 e3. With phi3 = 0 the hand is the paper's (4) with l2 = l2 + l3. Points of body 1 off its
axis (the chest, the face) are (d, e) in body 1's frame: d along the axis from the feet, e
forward, along (sin theta1, -cos theta1), which is +x when standing.

``tr`` below is ``trig(phi1, phi2, phi3)`` = (sin theta1, cos theta1, ..., cos theta3), computed
once per evaluation; c is a ``fallenv.physics.elbow.segments.Chain``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fallenv.physics.elbow.segments import Chain

import numpy as np

from fallenv.core.jit import kernel

Trig = tuple[float, float, float, float, float, float]


@kernel
def trig(phi1: float, phi2: float, phi3: float) -> Trig:
    """(sin, cos) of the absolute angles theta1, theta2, theta3, flattened."""
    th2 = phi1 + phi2 - np.pi
    th3 = th2 + phi3
    return np.sin(phi1), np.cos(phi1), np.sin(th2), np.cos(th2), np.sin(th3), np.cos(th3)


@kernel
def absolute_rates(dphi1: float, dphi2: float, dphi3: float) -> tuple[float, float, float]:
    """rad/s, (theta1', theta2', theta3')."""
    return dphi1, dphi1 + dphi2, dphi1 + dphi2 + dphi3


@kernel
def shoulder_point(c: Chain, tr: Trig) -> tuple[float, float]:
    """m, the shoulder joint, the paper's (3)."""
    return c.l1 * tr[1], c.l1 * tr[0]


@kernel
def elbow_point(c: Chain, tr: Trig) -> tuple[float, float]:
    """m, the elbow joint."""
    return c.l1 * tr[1] + c.l2 * tr[3], c.l1 * tr[0] + c.l2 * tr[2]


@kernel
def hand_point(c: Chain, tr: Trig) -> tuple[float, float]:
    """m, the hand's contact point (the wrist, both hands)."""
    return (
        c.l1 * tr[1] + c.l2 * tr[3] + c.l3 * tr[5],
        c.l1 * tr[0] + c.l2 * tr[2] + c.l3 * tr[4],
    )


@kernel
def hand_point_velocity(c: Chain, tr: Trig, w1: float, w2: float, w3: float) -> tuple[float, float]:
    """m/s, velocity of the hand from the absolute rates (w1, w2, w3) = theta'."""
    return (
        -(c.l1 * w1 * tr[0] + c.l2 * w2 * tr[2] + c.l3 * w3 * tr[4]),
        c.l1 * w1 * tr[1] + c.l2 * w2 * tr[3] + c.l3 * w3 * tr[5],
    )


@kernel
def hand_point_acceleration(
    c: Chain, tr: Trig, w1: float, w2: float, w3: float, al1: float, al2: float, al3: float
) -> tuple[float, float]:
    """m/s^2, acceleration of the hand from the absolute rates and accelerations theta''."""
    ax = -(c.l1 * (al1 * tr[0] + w1 * w1 * tr[1]))
    ax -= c.l2 * (al2 * tr[2] + w2 * w2 * tr[3]) + c.l3 * (al3 * tr[4] + w3 * w3 * tr[5])
    ay = c.l1 * (al1 * tr[1] - w1 * w1 * tr[0])
    ay += c.l2 * (al2 * tr[3] - w2 * w2 * tr[2]) + c.l3 * (al3 * tr[5] - w3 * w3 * tr[4])
    return ax, ay


@kernel
def body1_point(tr: Trig, d: float, e: float) -> tuple[float, float]:
    """m, the point (d along body 1's axis, e forward of it) of body 1."""
    return d * tr[1] + e * tr[0], d * tr[0] - e * tr[1]


@kernel
def body1_point_velocity(tr: Trig, w1: float, d: float, e: float) -> tuple[float, float]:
    """m/s, velocity of ``body1_point``; also, per unit w1, its partial derivative in phi1."""
    return w1 * (-d * tr[0] + e * tr[1]), w1 * (d * tr[1] + e * tr[0])


@kernel
def centres_of_mass(c: Chain, tr: Trig) -> tuple[float, float, float, float, float, float]:
    """m, (x1, y1, x2, y2, x3, y3): the centres of mass of bodies 1, 2 and 3."""
    x1, y1 = c.a1 * tr[1], c.a1 * tr[0]
    xs, ys = c.l1 * tr[1], c.l1 * tr[0]
    x2, y2 = xs + c.a2 * tr[3], ys + c.a2 * tr[2]
    xe, ye = xs + c.l2 * tr[3], ys + c.l2 * tr[2]
    return x1, y1, x2, y2, xe + c.a3 * tr[5], ye + c.a3 * tr[4]


def hand_position(c: Chain, phi1: float, phi2: float, phi3: float) -> tuple[float, float]:
    """m, the hand at the given angles (a convenience for Python callers)."""
    return hand_point(c, trig(phi1, phi2, phi3))


def hand_velocity(
    c: Chain, phi1: float, dphi1: float, phi2: float, dphi2: float, phi3: float, dphi3: float
) -> tuple[float, float]:
    """m/s, the hand's velocity at the given state (a convenience for Python callers)."""
    return hand_point_velocity(c, trig(phi1, phi2, phi3), *absolute_rates(dphi1, dphi2, dphi3))
