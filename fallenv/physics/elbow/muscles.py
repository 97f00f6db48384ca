"""Muscle torque generators at the shoulder and the elbow, their activation, and the joint ranges.

Each joint has a flexor and an extensor torque generator (both arms together), after the
torque-actuator models of Anderson, Madigan & Nussbaum (2007, J Biomech 40:3105-3113) and of
Lo & Ashton-Miller (2008, J Biomech Eng 130:041015):

    tau = a  T0  f_theta(theta)  f_omega(omega),   net joint torque = tau_flexor - tau_extensor,

with a the activation (0..1), T0 the peak isometric torque, theta the joint angle (flexion
positive for both joints, ``kinematics``) and omega the generator's shortening velocity (+theta'
for a flexor, -theta' for an extensor).

- f_theta = exp(-(w (theta - theta_opt))^2): the peak angle theta_opt and the width w play the
  parts of Anderson's c3 and c2 (RBDL ``TorqueMuscleFunctionFactory.h``, verified secondary);
  the bell itself is this module's choice (ASSUMPTION: Anderson's formulas were not retrieved;
  unlike a clipped cosine it is smooth and positive at every angle, so it adds no kink that a
  fixed step would have to locate).
- f_omega: Hill's hyperbola for shortening, x = omega / omega_max in [0, 1]:
  f = (1 - x) / (1 + x / kappa), 0 beyond omega_max (Hill 1938, as RBDL fits its concentric side;
  the integrator locates the instant a generator reaches omega_max, where f has a kink);
  for lengthening (x < 0) f = F_ecc - (F_ecc - 1) / (1 - x / kappa_e), rising to the eccentric
  plateau F_ecc, with kappa_e = (F_ecc - 1) / (1 + 1 / kappa) so that f and its slope are
  continuous at omega = 0 (ASSUMPTION, chosen so that the right-hand side stays smooth for RK4;
  real muscle is stiffer in lengthening).
- Activation, Thelen (2003) as in OpenSim's ``Thelen2003Muscle`` (verified secondary):
  a' = (u - a) / tau, tau = tau_act (0.5 + 1.5 a) while the excitation u exceeds a, else
  tau_deact / (0.5 + 1.5 a); tau_act = 15 ms, tau_deact = 50 ms. An optional neuromuscular
  delay holds each excitation back (``fallenv.physics.elbow.integrator``).

Eccentric plateau (``ECCENTRIC``): "voluntary" uses the per-generator values of the presets
(dynamometry: maximal voluntary effort; Pain et al. 2013 report voluntary knee values 0.9-1.2,
a review 1.2-1.4); "intrinsic" uses F_ecc = 1.5 for all, inside Pain et al.'s electrically
stimulated 1.4-1.7 and in-vitro 1.5-1.9 (OpenSim's Thelen default Flen = 1.4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import NamedTuple

import numpy as np

from fallenv.core.checks import check_choice, check_non_negative, check_positive, check_range
from fallenv.core.jit import inline_kernel, kernel
from fallenv.core.physiology import RANGE_OF_MOTION_DEG, STOP_DAMPING, STOP_STIFFNESS

GENERATORS = ("shoulder_flexion", "shoulder_extension", "elbow_flexion", "elbow_extension")
"""The four torque generators, in the order of activations and excitations everywhere."""

STRENGTH_PRESETS = ("young_male", "young_female", "older_female")
ECCENTRIC = ("voluntary", "intrinsic")
INTRINSIC_ECCENTRIC_RATIO = 1.5
"""F_ecc of stimulated muscle: Pain et al. (2013), 1.4-1.7 stimulated, 1.5-1.9 in vitro."""

ACTIVATION_TIME = 0.015
"""s, Thelen (2003) activation time constant (OpenSim ``Thelen2003Muscle``)."""
DEACTIVATION_TIME = 0.050
"""s, Thelen (2003) deactivation time constant (OpenSim ``Thelen2003Muscle``)."""

ELBOW_RANGE_OF_MOTION_DEG = (0.0, 145.0)
"""deg, elbow from straight (no hyperextension) to 145 deg flexion: Green & Wolf's mean 145 deg
(Norkin & White, Table A.1; verified secondary); Zwerus et al. (2019) 146 deg active."""
ELBOW_STOP_STIFFNESS = 5000.0
"""N m/rad, ASSUMPTION: a soft end stop 1.1 deg deep under 100 N m."""
ELBOW_STOP_DAMPING = 1000.0
"""N m s/rad^2, ASSUMPTION: Hunt-Crossley damping of the end stop (50 N m s/rad 0.05 rad deep,
near critical for the forearms' inertia about the elbow)."""

# --- the published numbers the presets are built from (per arm) --------------------------------
_SHOULDER_FLEXION_0 = 89.9
"""N m, young men, static at 0 deg (dynamometry abstract, 26 men, KIN-COM at 50 deg/s; verified,
authors an unverified lead; see docs/extended-model-sources.md, section 2)."""
_SHOULDER_FLEXION_45 = 68.6
"""N m, the same, static at 45 deg."""
_SHOULDER_FLEXION_45_CONCENTRIC = 46.9
"""N m, the same, concentric at 45 deg and 50 deg/s."""
_SHOULDER_FLEXION_45_ECCENTRIC = 75.3
"""N m, the same, eccentric at 45 deg and 50 deg/s."""
_FEMALE_TO_MALE = 0.5
"""The same study: "female subjects produced, on average, half of the torque output of males"."""
_ELBOW_FLEXION_YOUNG_FEMALE = 40.5
"""N m, isometric elbow flexion of young women, Pediatr Exerc Sci 2009;21:354-364 (verified)."""
_ELBOW_FLEXION_TO_EXTENSION = 1.19
"""Elbow flexion / extension torque of 199 young men, concentric, Lategan & Krueger (2003)
(verified)."""
_GYMNAST = {  # RBDL Millard2016TorqueMuscle "Gymnast" (verified secondary): T0 (N m), omega_max
    # (rad/s), t_v at maximal lengthening, t_v at half omega_max.
    "shoulder_flexion": (91.14, 19.08, 1.230, 0.250),
    "shoulder_extension": (127.40, 16.25, 1.10, 0.250),
    "elbow_flexion": (101.38, 18.1, 1.372, 0.190),
    "elbow_extension": (69.87, 18.45, 1.317, 0.190),
}
_OLDER_TO_YOUNG = 0.70
"""Klein, Rice & Marsh (2001): elbow flexor and extensor MVC ~30 % lower in men of 81 y than of
23 y (verified); Hurley (1995): 12-15 % per decade from the fifth decade (men; verified), i.e.
0.70 after 2.5 decades at 13.5 %. Applied to women: ASSUMPTION (Hurley: women's decline starts
earlier and is slightly slower)."""


class Generator(NamedTuple):
    """One ``TorqueGenerator`` for the compiled kernels."""

    T0: float
    theta_opt: float
    width: float
    omega_max: float
    kappa: float
    ecc: float
    kappa_e: float


class Muscles(NamedTuple):
    """``MuscleParameters`` for the compiled kernels."""

    shoulder_flexion: Generator
    shoulder_extension: Generator
    elbow_flexion: Generator
    elbow_extension: Generator
    tau_act: float
    tau_deact: float


@dataclass(frozen=True)
class TorqueGenerator:
    """A flexor or extensor torque generator of both arms (SI units)."""

    T0: float
    """N m, peak isometric torque (both arms)."""
    theta_opt: float
    """rad, joint angle of the peak isometric torque (flexion positive)."""
    width: float
    """1/rad, w of f_theta = exp(-(w (theta - theta_opt))^2)."""
    omega_max: float
    """rad/s, shortening velocity at which the torque vanishes."""
    kappa: float
    """Hill's curvature a / F0 of the concentric hyperbola."""
    ecc: float
    """F_ecc, the eccentric plateau as a multiple of the isometric torque."""

    def __post_init__(self) -> None:
        check_non_negative("T0", self.T0)
        check_range("theta_opt", self.theta_opt, -math.pi, math.pi)
        for name in ("width", "omega_max", "kappa"):
            check_positive(name, getattr(self, name))
        check_range("ecc", self.ecc, 1.0, 2.5, low_open=True)

    @property
    def kappa_e(self) -> float:
        """The eccentric curvature that makes f_omega's slope continuous at omega = 0."""
        return (self.ecc - 1.0) / (1.0 + 1.0 / self.kappa)

    def scaled(self, factor: float) -> TorqueGenerator:
        """The same generator with T0 multiplied by ``factor``."""
        return replace(self, T0=self.T0 * check_non_negative("factor", factor))

    def record(self) -> Generator:
        """The kernels' ``Generator`` record."""
        values = {f.name: float(getattr(self, f.name)) for f in fields(self)}
        return Generator(**values, kappa_e=float(self.kappa_e))


def hill_fit(
    omega: float, concentric: float, eccentric: float, omega_max: float
) -> tuple[float, float]:
    """(kappa, F_ecc) of ``f_omega`` through f(+omega) = concentric and f(-omega) = eccentric.

    The concentric side fixes kappa; with kappa_e tied to kappa (continuous slope at zero), the
    eccentric ratio fixes F_ecc (closed form).
    """
    x = check_positive("omega", omega) / check_positive("omega_max", omega_max)
    check_range("concentric", concentric, 0.0, 1.0 - x, low_open=True, high_open=True)
    check_range("eccentric", eccentric, 1.0, 2.5, low_open=True)
    kappa = x / ((1.0 - x) / concentric - 1.0)
    xs = x * (1.0 + 1.0 / kappa)
    d = eccentric - 1.0
    if d >= xs:
        raise ValueError(f"eccentric must be below {1.0 + xs:.4g} for this curvature")
    return kappa, 1.0 + d * xs / (xs - d)


def _kappa_from_half_speed(tv_half: float) -> float:
    """Hill's kappa with f(omega_max / 2) = tv_half: 0.5 / (1 + 0.5 / kappa) = tv_half."""
    return 0.5 / (0.5 / tv_half - 1.0)


_DEG = math.pi / 180.0
_SF_OMEGA_MAX = _GYMNAST["shoulder_flexion"][1]
_SF_KAPPA, _SF_ECC = hill_fit(
    50.0 * _DEG,
    _SHOULDER_FLEXION_45_CONCENTRIC / _SHOULDER_FLEXION_45,
    _SHOULDER_FLEXION_45_ECCENTRIC / _SHOULDER_FLEXION_45,
    _SF_OMEGA_MAX,
)
_SF_WIDTH = math.sqrt(-math.log(_SHOULDER_FLEXION_45 / _SHOULDER_FLEXION_0)) / (45.0 * _DEG)
_ELBOW_WIDTH = math.sqrt(math.log(2.0)) / (90.0 * _DEG)
_ELBOW_OPT = 90.0 * _DEG
_SE_OPT = 0.5 * (RANGE_OF_MOTION_DEG[0] + RANGE_OF_MOTION_DEG[1]) * _DEG


def _young_male() -> dict[str, TorqueGenerator]:
    """Per-arm young-male generators, doubled for both arms. Sources and assumptions:

    - shoulder flexion: T0 = 89.9 N m at theta_opt = 0 (ASSUMPTION: the peak at the smallest
      measured angle), the width from the measured 68.6 / 89.9 at 45 deg (w = 0.66 /rad: a
      quarter of the peak at 107 deg); omega_max = 19.08 rad/s (RBDL gymnast); kappa = 0.116 and
      F_ecc = 1.13 fitted to the measured 46.9 (concentric) and 75.3 (eccentric) N m against
      68.6 N m static, all at 45 deg and 50 deg/s (``hill_fit``).
    - shoulder extension: T0 = 89.9 x 127.40 / 91.14 = 125.7 N m (DERIVED: the gymnast's
      extension/flexion ratio; Cahalan et al. 1991 found extension the strongest shoulder
      action, verified); peak at mid-range of ForwardFall-v0's -50..165 deg and the flexors'
      width (ASSUMPTIONS); shape from the gymnast (omega_max 16.25 rad/s, t_v(omega_max / 2)
      = 0.25, F_ecc = 1.10).
    - elbow flexion: T0 = 40.5 / 0.5 = 81.0 N m (DERIVED: young women's isometric 40.5 N m and
      "half of the torque output of males" of the shoulder study; cross-check: Lategan &
      Krueger's 0.78 N m/kg concentric). Extension: 81.0 / 1.19 = 68.1 N m (DERIVED: Lategan &
      Krueger's concentric ratio applied to isometric torque; the gymnast's 69.87 N m agrees).
      Both peak at 90 deg flexion with half the peak at 0 and 180 deg (ASSUMPTIONS: no torque-
      angle data retrieved); shape from the gymnast (omega_max 18.1 / 18.45 rad/s,
      t_v(omega_max / 2) = 0.19, F_ecc = 1.372 / 1.317).
    """
    g = _GYMNAST
    se_T0 = _SHOULDER_FLEXION_0 * g["shoulder_extension"][0] / g["shoulder_flexion"][0]
    ef_T0 = _ELBOW_FLEXION_YOUNG_FEMALE / _FEMALE_TO_MALE
    per_arm = {
        "shoulder_flexion": TorqueGenerator(
            _SHOULDER_FLEXION_0, 0.0, _SF_WIDTH, _SF_OMEGA_MAX, _SF_KAPPA, _SF_ECC
        ),
        "shoulder_extension": TorqueGenerator(
            se_T0, _SE_OPT, _SF_WIDTH, g["shoulder_extension"][1],
            _kappa_from_half_speed(g["shoulder_extension"][3]), g["shoulder_extension"][2],
        ),
        "elbow_flexion": TorqueGenerator(
            ef_T0, _ELBOW_OPT, _ELBOW_WIDTH, g["elbow_flexion"][1],
            _kappa_from_half_speed(g["elbow_flexion"][3]), g["elbow_flexion"][2],
        ),
        "elbow_extension": TorqueGenerator(
            ef_T0 / _ELBOW_FLEXION_TO_EXTENSION, _ELBOW_OPT, _ELBOW_WIDTH,
            g["elbow_extension"][1], _kappa_from_half_speed(g["elbow_extension"][3]),
            g["elbow_extension"][2],
        ),
    }  # fmt: skip
    return {name: gen.scaled(2.0) for name, gen in per_arm.items()}


def _young_female() -> dict[str, TorqueGenerator]:
    """Young male x 0.5 (the shoulder study's ratio; for shoulder extension an ASSUMPTION), the
    elbow flexion at the measured 40.5 N m, the extension 40.5 / 1.19 (ASSUMPTION: the men's
    ratio). Shapes as for men (ASSUMPTION)."""
    male = _young_male()
    female = {
        n: male[n].scaled(_FEMALE_TO_MALE) for n in ("shoulder_flexion", "shoulder_extension")
    }
    female["elbow_flexion"] = replace(male["elbow_flexion"], T0=2.0 * _ELBOW_FLEXION_YOUNG_FEMALE)
    female["elbow_extension"] = replace(
        male["elbow_extension"], T0=2.0 * _ELBOW_FLEXION_YOUNG_FEMALE / _ELBOW_FLEXION_TO_EXTENSION
    )
    return female


def _older_female() -> dict[str, TorqueGenerator]:
    """Young female x 0.70 (``_OLDER_TO_YOUNG``). Thelen (2003) models older adults with
    prolonged deactivation and a lower maximal velocity (verified), but its values were not
    retrieved: shapes and time constants stay the young ones (ASSUMPTION)."""
    return {n: g.scaled(_OLDER_TO_YOUNG) for n, g in _young_female().items()}


_YOUNG_MALE = _young_male()

_PRESETS = {
    "young_male": _young_male,
    "young_female": _young_female,
    "older_female": _older_female,
}


@dataclass(frozen=True)
class MuscleParameters:
    """The four torque generators and their activation dynamics. Defaults: ``young_male``."""

    shoulder_flexion: TorqueGenerator = _YOUNG_MALE["shoulder_flexion"]
    shoulder_extension: TorqueGenerator = _YOUNG_MALE["shoulder_extension"]
    elbow_flexion: TorqueGenerator = _YOUNG_MALE["elbow_flexion"]
    elbow_extension: TorqueGenerator = _YOUNG_MALE["elbow_extension"]
    tau_act: float = ACTIVATION_TIME
    """s, activation time constant."""
    tau_deact: float = DEACTIVATION_TIME
    """s, deactivation time constant."""
    delay: float = 0.0
    """s, neuromuscular delay between an excitation command and its effect on activation.
    Typical: short-latency responses 20-30 ms after touchdown (Dietz et al. 1981), an
    electromechanical delay of 52 ms in young women (Pediatr Exerc Sci 2009); 0 by default."""

    def __post_init__(self) -> None:
        for name in GENERATORS:
            if not isinstance(getattr(self, name), TorqueGenerator):
                raise ValueError(f"{name} must be a TorqueGenerator, got {getattr(self, name)!r}")
        check_positive("tau_act", self.tau_act)
        check_positive("tau_deact", self.tau_deact)
        check_range("delay", self.delay, 0.0, 0.5)

    @classmethod
    def preset(cls, name: str = "young_male", eccentric: str = "voluntary") -> MuscleParameters:
        """A strength preset (``STRENGTH_PRESETS``) with the eccentric plateau ``eccentric``."""
        check_choice("name", name, STRENGTH_PRESETS)
        check_choice("eccentric", eccentric, ECCENTRIC)
        gens = _PRESETS[name]()
        if eccentric == "intrinsic":
            gens = {n: replace(g, ecc=INTRINSIC_ECCENTRIC_RATIO) for n, g in gens.items()}
        return cls(**gens)

    def generator(self, name: str) -> TorqueGenerator:
        """The generator ``name`` (one of ``GENERATORS``)."""
        return getattr(self, check_choice("name", name, GENERATORS))

    def record(self) -> Muscles:
        """The kernels' ``Muscles`` record."""
        return Muscles(
            *(self.generator(n).record() for n in GENERATORS), self.tau_act, self.tau_deact
        )


class Stops(NamedTuple):
    """``JointRanges`` for the compiled kernels (radians)."""

    shoulder_low: float
    shoulder_high: float
    shoulder_stiffness: float
    shoulder_damping: float
    elbow_low: float
    elbow_high: float
    elbow_stiffness: float
    elbow_damping: float


@dataclass(frozen=True)
class JointRanges:
    """Passive ranges of shoulder and elbow with soft end stops (Hunt-Crossley form, as the
    paper's torque drive's (``fallenv.physics.paper.shoulder``) but smooth through a turnaround:
    see ``integrator._stop``)."""

    shoulder_deg: tuple[float, float] = RANGE_OF_MOTION_DEG
    """deg, the shoulder's range, as in ForwardFall-v0 (50 deg extension, 165 deg flexion)."""
    shoulder_stiffness: float = STOP_STIFFNESS
    """N m/rad, as in ForwardFall-v0."""
    shoulder_damping: float = STOP_DAMPING
    """N m s/rad^2, as in ForwardFall-v0."""
    elbow_deg: tuple[float, float] = ELBOW_RANGE_OF_MOTION_DEG
    """deg, the elbow's range."""
    elbow_stiffness: float = ELBOW_STOP_STIFFNESS
    """N m/rad."""
    elbow_damping: float = ELBOW_STOP_DAMPING
    """N m s/rad^2."""

    def __post_init__(self) -> None:
        for name, (low, high) in (("shoulder_deg", self.shoulder_deg),
                                  ("elbow_deg", self.elbow_deg)):  # fmt: skip
            check_range(f"{name}[0]", low, -180.0, 180.0)
            check_range(f"{name}[1]", high, low, 180.0, low_open=True)
        for name in ("shoulder_stiffness", "shoulder_damping", "elbow_stiffness", "elbow_damping"):
            check_non_negative(name, getattr(self, name))

    @classmethod
    def free(cls) -> JointRanges:
        """No end stops (zero stiffness and damping): the plain chain."""
        return cls(shoulder_stiffness=0.0, shoulder_damping=0.0, elbow_stiffness=0.0,
                   elbow_damping=0.0)  # fmt: skip

    def record(self) -> Stops:
        """The kernels' ``Stops`` record."""
        return Stops(
            math.radians(self.shoulder_deg[0]), math.radians(self.shoulder_deg[1]),
            float(self.shoulder_stiffness), float(self.shoulder_damping),
            math.radians(self.elbow_deg[0]), math.radians(self.elbow_deg[1]),
            float(self.elbow_stiffness), float(self.elbow_damping),
        )  # fmt: skip


@kernel
def angle_factor(g: Generator, theta: float) -> float:
    """f_theta = exp(-(w (theta - theta_opt))^2)."""
    z = g.width * (theta - g.theta_opt)
    return np.exp(-z * z)


@kernel
def velocity_branch(g: Generator, omega: float, fast: bool) -> float:
    """f_omega on a branch: ``fast`` (shortening at omega_max or faster): 0; otherwise Hill's
    hyperbola for omega >= 0 (continued past omega_max) and the eccentric curve below."""
    if fast:
        return 0.0
    x = omega / g.omega_max
    if x >= 0.0:
        return (1.0 - x) / (1.0 + x / g.kappa)
    return g.ecc - (g.ecc - 1.0) / (1.0 - x / g.kappa_e)


@kernel
def velocity_factor(g: Generator, omega: float) -> float:
    """f_omega at the shortening velocity omega (rad/s; negative: lengthening)."""
    return velocity_branch(g, omega, omega >= g.omega_max)


@kernel
def generator_torque(
    g: Generator, activation: float, theta: float, omega: float, fast: bool
) -> float:
    """N m, a T0 f_theta(theta) f_omega(omega) (>= 0; the caller applies the direction) on the
    velocity branch ``fast`` (``velocity_branch``)."""
    if activation == 0.0:
        return 0.0
    return activation * g.T0 * angle_factor(g, theta) * velocity_branch(g, omega, fast)


@inline_kernel
def joint_torques_branch(
    m: Muscles, phi2: float, dphi2: float, phi3: float, dphi3: float,
    a_sf: float, a_se: float, a_ef: float, a_ee: float, fast: tuple,
) -> tuple[float, float]:  # fmt: skip
    """``joint_torques`` with each generator's velocity branch given (``fast``: 4 flags)."""
    shoulder = generator_torque(m.shoulder_flexion, a_sf, phi2, dphi2, fast[0])
    shoulder -= generator_torque(m.shoulder_extension, a_se, phi2, -dphi2, fast[1])
    elbow = generator_torque(m.elbow_flexion, a_ef, phi3, dphi3, fast[2])
    elbow -= generator_torque(m.elbow_extension, a_ee, phi3, -dphi3, fast[3])
    return shoulder, elbow


@kernel
def joint_torques(
    m: Muscles, phi2: float, dphi2: float, phi3: float, dphi3: float,
    a_sf: float, a_se: float, a_ef: float, a_ee: float,
) -> tuple[float, float]:  # fmt: skip
    """N m, the muscles' net (shoulder, elbow) torques, flexion positive."""
    fast = (dphi2 >= m.shoulder_flexion.omega_max, -dphi2 >= m.shoulder_extension.omega_max,
            dphi3 >= m.elbow_flexion.omega_max, -dphi3 >= m.elbow_extension.omega_max)  # fmt: skip
    return joint_torques_branch(m, phi2, dphi2, phi3, dphi3, a_sf, a_se, a_ef, a_ee, fast)


@kernel
def activation_rate(
    tau_act: float, tau_deact: float, excitation: float, activation: float
) -> float:
    """1/s, da/dt of Thelen's first-order activation dynamics (time constants in s)."""
    if excitation > activation:
        return (excitation - activation) / (tau_act * (0.5 + 1.5 * activation))
    return (excitation - activation) * (0.5 + 1.5 * activation) / tau_deact
