"""``ForwardFall-v0`` and ``-v1``: the paper's model as an environment, specified once.

The arguments, the scenario a reset draws, the engine (the kernels of ``task`` for one
configuration, the one function that writes a scenario into a row, the drawing), the info keys
and the class docstring; ``ForwardFallEnv`` and ``ForwardFallVectorEnv`` are the generic front
ends bound to them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from fallenv.core.contact import Ground, GroundParameters
from fallenv.core.physiology import MAX_TORQUE, RANGE_OF_MOTION_DEG
from fallenv.core.table1 import Body, BodyParameters
from fallenv.envs.arguments import (
    ARREST_BODY_RATE,
    ARREST_HOLD,
    ARREST_RATE,
    CONTROL_DT,
    EFFORT_COST_WEIGHT,
    GROUND_NOISE,
    IMPACT_PENALTY,
    INITIAL_LEAN_DEG,
    OBSERVE_GROUND,
    PHYSICS_DT,
    T_MAX,
    V0,
    Argument,
    Choice,
    Choices,
    Config,
    Number,
    Pair,
    Range,
    by_name,
    make_config,
)
from fallenv.envs.info import InfoTable
from fallenv.envs.observation import Observation
from fallenv.envs.paper import task as tk
from fallenv.envs.single import FallEnv
from fallenv.envs.spec import Engine, FallScenario, FallSpec
from fallenv.envs.vector import FallVectorEnv
from fallenv.physics.paper.arm_profile import arm_angle_from_phi0, phi0_from_arm_angle
from fallenv.physics.paper.integrator import Drive
from fallenv.physics.paper.kinematics import hand_position, shoulder_position
from fallenv.physics.paper.parameters import DYNAMICS, PAPER, Model, model
from fallenv.physics.paper.scenario import (
    SCENARIO_LIMITS,
    Scenario,
    fill_initial_row,
    prescribed_drive_spec,
    torque_drive_spec,
)
from fallenv.physics.paper.state import PhysicalState, physical_state
from fallenv.render import Frame

MODES = ("baseline", "action")
BODY = BodyParameters()
"""Table 1's body: the environment does not vary it."""


def _limits(name: str, **kw: Any) -> Range:
    low, high, low_open = SCENARIO_LIMITS[name]
    return Range(low, high, low_open=low_open, **kw)


ARGUMENTS = (
    Argument("mode", "action", Choice(MODES),
             '"action": the agent sets the shoulder torque; "baseline": the arms follow (20)'),
    Argument("dynamics", PAPER.dynamics, Choices(DYNAMICS),
             '"paper": (14)-(15) as printed; "consistent": corrected (see the README)'),
    Argument("arm_angle_deg", PAPER.arm_angle_deg, _limits("arm_angle_deg", optional=True),
             "deg, phi_Arm of the figures: sets phi0 of (20); None: 13.5"),
    Argument("phi0", None, _limits("phi0", optional=True),
             "rad, phi0 of (20), replaces arm_angle_deg"),
    Argument("lam", PAPER.lam, _limits("lam"), "1/s, speed of (20)"),
    replace(V0, kind=_limits("v0")),
    Argument("ground_stiffness", PAPER.ground_stiffness, _limits("ground_stiffness"),
             "N/m, k = k_x = k_y of (22)-(23)"),
    Argument("ground_damping", PAPER.ground_damping, _limits("ground_damping"),
             "N s/m, b = b_x = b_y of (22)-(23)"),
    Argument("max_torque", MAX_TORQUE, Number(0.0, 2000.0, low_open=True),
             "N m at action 1, both arms (2 x 75 N m; Hurley 1995)"),
    T_MAX,
    CONTROL_DT,
    PHYSICS_DT,
    replace(INITIAL_LEAN_DEG, doc="deg, forward lean at t = 0 in action mode"),
    Argument("range_of_motion_deg", RANGE_OF_MOTION_DEG,
             Pair(Number(-180.0, 0.0), Number(0.0, 180.0, low_open=True)),
             "deg, the shoulder's end stops (Gill et al. 2020; AAOS)"),
    IMPACT_PENALTY,
    Argument("impact_penalty_per_speed", 0.0, Number(0.0, 1e6),
             "body weights per m/s of trunk impact speed over 0.5 m/s (v1: 4)"),
    EFFORT_COST_WEIGHT,
    Argument("trunk_clearance", 0.15, Number(0.0, 1.0),
             "m, shoulder height that counts as a trunk impact"),
    ARREST_HOLD,
    replace(ARREST_BODY_RATE, default=0.1),
    replace(ARREST_RATE, doc="rad/s, the shoulder slower than this is at rest"),
    Argument("adhesive", True, Choices((True, False)),
             "(23) as printed: F_y may pull; False clips F_y at zero"),
    OBSERVE_GROUND,
    GROUND_NOISE,
)  # fmt: skip
"""ForwardFall-v0's arguments, in the constructor's order."""

RENAMED = {
    "torque_cost_weight": "effort_cost_weight",
    "arrest_dphi1": "arrest_body_rate",
    "arrest_dphi2": "arrest_rate",
}
"""Names of earlier releases (one name per concept across models since 0.2.0)."""


class _Config(Config):
    """What only ForwardFall-v0's configuration derives: the body, the drive, the task."""

    @property
    def body(self) -> BodyParameters:
        """Table 1's body (the environment does not vary it)."""
        return BODY

    def training_error(self) -> str | None:
        return "mode: training needs mode 'action'" if self.mode != "action" else None

    def drive(self) -> Drive:
        """Baseline mode: the arm follows (20); action mode: the shoulder torque is the action."""
        if self.mode == "baseline":
            return prescribed_drive_spec()
        return torque_drive_spec(self.range_of_motion_deg)

    def task(self) -> tk.Task:
        """The task's constants for the kernels: the arguments of ``tk.Task``'s names."""
        derived = {"n_sub": self.n_sub, "body_weight": BODY.weight}
        return by_name(tk.Task, self, **derived)


EnvConfig = make_config("EnvConfig", ARGUMENTS, _Config, __name__, RENAMED)
"""Validated arguments of ``ForwardFallEnv`` (see its Arguments table)."""

RESET_OPTIONS = tuple(a.name for a in EnvConfig.drawn())
"""The keys ``reset(options=...)`` accepts: the scenario's values for one episode."""


@dataclass(frozen=True)
class ForwardFallScenario(FallScenario):
    """One fall of ForwardFall-v0: the values its reset drew (SI units). The defaults are the
    paper's figure scenario (``fallenv.PAPER``)."""

    v0: float = PAPER.v0
    """m/s, speed at the stumble, (26)."""
    phi0: float = field(default_factory=lambda: phi0_from_arm_angle(PAPER.arm_angle_deg, BODY))
    """rad, phi0 of (20)."""
    lam: float = PAPER.lam
    """1/s, speed of (20)."""
    ground_stiffness: float = PAPER.ground_stiffness
    """N/m, k = k_x = k_y of (22)-(23)."""
    ground_damping: float = PAPER.ground_damping
    """N s/m, b = b_x = b_y."""
    dynamics: str = PAPER.dynamics
    """which equations, ``DYNAMICS``."""
    adhesive: bool = True
    """whether F_y may pull, (23)."""

    @property
    def ground(self) -> GroundParameters:
        """The ground of (22)-(24)."""
        return GroundParameters.isotropic(self.ground_stiffness, self.ground_damping, self.adhesive)

    @property
    def body(self) -> BodyParameters:
        return BODY

    @property
    def model(self) -> Model:
        """The kernels' ``Model`` (body, ground, equations)."""
        return model(BODY, self.ground, self.dynamics)

    @property
    def arm_angle_deg(self) -> float:
        """deg, the figures' phi_Arm that ``phi0`` maps to."""
        return arm_angle_from_phi0(self.phi0, BODY)

    def physics(self) -> Scenario:
        """The validated physics ``Scenario`` (for ``fallenv.physics.paper.reference``)."""
        return Scenario(self.v0, self.phi0, self.lam, self.ground, BODY, self.dynamics)


class ForwardFallEngine(Engine):
    """The paper's model and ForwardFall-v0's task compiled for one configuration."""

    rows = tk.TaskField
    outputs = tk.Out
    info_table = InfoTable(
        values={
            "t": tk.TaskField.T,
            "force_x": tk.TaskField.FX,
            "force_y": tk.TaskField.FY,
            "peak_force_y": tk.TaskField.PEAK_FY,
            "peak_time": tk.TaskField.PEAK_TIME,
            "touchdown_time": tk.TaskField.TOUCHDOWN_TIME,
            "shoulder_torque": tk.TaskField.M2Z,
            "shoulder_stop_torque": tk.TaskField.STOP_TORQUE,
            "phi1": tk.TaskField.PHI1,
            "phi2": tk.TaskField.PHI2,
        },
        times=("peak_time", "touchdown_time"),
        flags={
            "in_contact": tk.TaskField.CONTACT,
            "arrested": tk.TaskField.ARRESTED,
            "trunk_impact": tk.TaskField.TRUNK_IMPACT,
        },
        outputs={
            "reward_peak": tk.Out.REWARD_PEAK,
            "reward_impact": tk.Out.REWARD_IMPACT,
            "reward_effort": tk.Out.REWARD_EFFORT,
            "hand_x": tk.Out.HAND_X,
            "hand_y": tk.Out.HAND_Y,
        },
        peak=tk.TaskField.PEAK_FY,
        impact=(tk.TaskField.TRUNK_IMPACT_SPEED, "trunk_impact"),
        aliases={"reward_torque": "reward_effort"},
    )
    ground_flag = Observation("ground_adhesive", "1 if the ground may pull (adhesive), else 0",
                              "-", 0, 1)  # fmt: skip

    def __init__(self, config: Config) -> None:
        super().__init__(config)
        self.body: Body = BODY.record()
        self.drive = config.drive()
        self.task = config.task()
        self.consts = tk.pack(self.body, self.drive, self.task)
        self.body_weight = BODY.weight
        self.label = f"ForwardFall ({config.mode} mode)"
        self._lean = math.radians(config.initial_lean_deg) if config.mode == "action" else 0.0

    def ground_flag_value(self, scenario: FallScenario) -> float:
        return float(scenario.adhesive)

    def default_range(self, name: str) -> tuple[float, float] | None:
        # arm_angle_deg=None: the figures' arm angle (phi0 or it sets the arm)
        return (PAPER.arm_angle_deg,) * 2 if name == "arm_angle_deg" else None

    def scenario(self, values: dict[str, Any], options: dict[str, Any]) -> ForwardFallScenario:
        phi0 = values["phi0"]
        if phi0 is None or "arm_angle_deg" in options and "phi0" not in options:
            phi0 = phi0_from_arm_angle(values["arm_angle_deg"], BODY)
        return ForwardFallScenario(
            v0=values["v0"], phi0=phi0, lam=values["lam"],
            ground_stiffness=values["ground_stiffness"], ground_damping=values["ground_damping"],
            dynamics=values["dynamics"], adhesive=values["adhesive"],
        )  # fmt: skip

    def start(self, scenario: ForwardFallScenario, row: np.ndarray, params: np.ndarray) -> None:
        s = scenario
        k, b = s.ground_stiffness, s.ground_damping
        fill_initial_row(
            row, BODY, self.drive, v0=s.v0, phi0=s.phi0, lam=s.lam,
            ground=Ground(k, k, b, b, s.adhesive), consistent=s.dynamics == "consistent",
            lean=self._lean, loads=False,
        )  # fmt: skip
        tk.loads_packed(self.consts, row)  # the same loads, without typing two records

    def refresh(
        self, row: np.ndarray, params: np.ndarray, obs: np.ndarray, out: np.ndarray
    ) -> None:
        tk.task_reset_packed(self.consts, row, obs, out)

    def step(
        self, row: np.ndarray, params: np.ndarray, action: float, obs: np.ndarray, out: np.ndarray
    ) -> None:
        tk.task_step_packed(self.consts, row, action, obs, out)

    def step_batch(
        self,
        rows: np.ndarray,
        params: np.ndarray,
        actions: np.ndarray,
        obs: np.ndarray,
        out: np.ndarray,
    ) -> None:
        tk.task_step_batch(self.consts, rows, actions, obs, out)

    def frame(self, row: np.ndarray, params: np.ndarray, label: str) -> Frame:
        s = physical_state(row)
        b = self.body
        return Frame(
            joints=(shoulder_position(b, s.phi1), hand_position(b, s.phi1, s.phi2)),
            force_x=s.force_x, force_y=s.force_y, t=s.t, in_contact=s.in_contact,
            peak_force_y=s.peak_force_y, body_weight=self.body_weight,
            torques=(("shoulder", s.shoulder_torque),), label=label,
        )  # fmt: skip


DOC = """Forward fall on outstretched hands: arrest the fall with the least peak hand force.

## Description
The 2-DOF planar model of Grzelczyk, Mrozowski and Awrejcewicz (see References): body 1
(legs, trunk, head; m1 = 61 kg) pivots at the feet, body 2 (both arms; m2 = 7.4 kg) at the
shoulder, and the hands meet a spring-damper ground (22)-(24). The person stumbles at
walking speed ``v0`` and falls forward. In **action mode** (default) the agent sets the
shoulder torque M2z; in **baseline mode** the arms follow the paper's prescribed profile
phi2(t) = phi0 (1 - exp(-lam t)) (20), the action is ignored, and an episode reproduces
``fallenv.simulate`` exactly.

## Action Space
``Box(-1, 1, (1,), float32)``: the shoulder torque M2z = action x ``max_torque`` (N m,
both arms; positive raises the arms forward). Values outside [-1, 1] are clipped; NaN raises.

## Observation Space
``Box(float32)``, each value clipped into its bounds:

{observations}

The running peak and the time make the reward and the time limit Markov.

## Rewards
Per step: ``reward = reward_peak + reward_impact + reward_effort`` with
``reward_peak = -(peak_t - peak_{t-1}) / W`` (increments of the running maximum of F_y,
W = (m1 + m2) g = 671 N, so an episode's sum is -peak F_y / W), ``reward_impact`` on the
step the trunk reaches the ground (action mode), and ``reward_effort = -effort_cost_weight
* action^2`` (action mode). The terms are in ``info``.

``reward_impact = -(impact_penalty + impact_penalty_per_speed * max(v - 0.5, 0))``, v the
trunk's impact speed (``info["trunk_impact_speed"]``, m/s) and 0.5 m/s the speed above which
DeGoede and Ashton-Miller (2003) count a torso impact as a failed arrest. ForwardFall-v0:
``impact_penalty_per_speed = 0``, a flat 20 body weights. ForwardFall-v1: 4 body weights per
m/s, so a hands-off impact costs 20 + 4 x 4.9 = 40 BW at v0 = 0 (the shoulder hits at
5.4 m/s) and 79 BW at v0 = 1.5 m/s (15.3 m/s), while slowing the trunk with the hands costs
1-2 BW of peak force per m/s in the falls that cannot be arrested.

## Starting State
phi1 = pi/2 (minus ``initial_lean_deg`` in action mode, so that a fall with v0 = 0 starts),
phi1' from (26) with Table 1's I and r, arms along the body (phi2 = 0); in baseline mode
phi2' = phi0 lam as (20) implies, in action mode the arms start at rest. Scenario
parameters given as (low, high) are drawn uniformly at each reset from ``self.np_random``;
``dynamics`` and ``adhesive`` given as a tuple of choices (``("paper", "consistent")``,
``(True, False)``) draw one choice each, with equal probability, after the ranges (a single
value draws nothing, so existing seeds give the same scenarios). ``reset(options={...})``
overrides any of ``v0, arm_angle_deg, phi0, lam, ground_stiffness, ground_damping`` (a number
or a range) and ``dynamics, adhesive`` (a choice or a tuple of them) for one episode
(``fallenv.envs.paper.RESET_OPTIONS``). ``env.scenario`` is the episode's
``ForwardFallScenario`` (the values drawn; ``env.scenario.options()`` replays it).

## Episode End
Action mode: terminated when the fall is **arrested** (hand on the ground, |phi1'| <
``arrest_body_rate`` and |phi2'| < ``arrest_rate`` for ``arrest_hold`` s) or at **trunk
impact** (the shoulder comes within ``trunk_clearance`` of the ground; the trunk's impact
speed is the shoulder's downward speed l1 cos(phi1) |phi1'| at that moment, located inside
the step by cubic Hermite interpolation of the shoulder's height). Both modes:
truncated at ``t_max`` (the environment truncates itself, so a ``t_max`` argument is
honoured). Baseline mode runs to ``t_max``; arrest and trunk impact are only reported.
After an episode ended, ``step`` raises Gymnasium's ``ResetNeeded`` until ``reset``.

## Errors
Bad arguments raise ValueError naming them and their range; an action of the wrong shape
or NaN raises ValueError; a step whose state becomes non-finite or diverges raises
FloatingPointError with the time and the scenario, and leaves the state as it was before
that step (``fallenv.envs.contracts``).

## Arguments
{arguments}

``dynamics`` and ``adhesive`` also take a tuple of choices, one drawn per reset (Starting
State): ``dynamics=("paper", "consistent")``, ``adhesive=(True, False)``. The names
``torque_cost_weight``, ``arrest_dphi1`` and ``arrest_dphi2`` of earlier releases are
accepted with a DeprecationWarning (``effort_cost_weight``, ``arrest_body_rate``,
``arrest_rate``).

## Info
``force_x, force_y`` (N, both hands), ``peak_force_y`` (N, running maximum including the
touchdown instant), ``touchdown_time`` (s, +inf before), ``shoulder_torque`` (N m: the
muscle torque; in baseline mode the torque (21) requires), ``phi1, phi2``, ``arrested``,
``trunk_impact``, ``trunk_impact_speed`` (m/s, NaN without a trunk impact; see Episode
End), ``reward_peak, reward_impact, reward_effort``, and ``t, hand_x, hand_y,
in_contact, peak_time, peak_force_y_per_hand, peak_body_weights, shoulder_stop_torque``.
``reward_torque`` repeats ``reward_effort`` under its name of earlier releases (deprecated).
A time that has not happened yet is +inf (a float), in the vector environments too: not
NaN, which would fail Gymnasium's check_env (it compares infos with ==). The NaN of
``trunk_impact_speed`` is a ``fallenv.envs.info.NoImpactSpeed``, a NaN that is == to itself
for that check (vector infos: a plain NaN in a float64 array).

## State
``env.state`` is a read-only ``fallenv.physics.paper.state.PhysicalState`` of the current
step (time, angles and rates, accelerations, ground force, torques, contact mode, anchor
x0): what a model-based controller may read besides its observation.

## Time
One step is ``control_dt`` (``env.dt``); ``metadata["render_fps"]`` is 1 / control_dt, so
human rendering and recorded videos play in real time. ``gym.make`` adds a ``TimeLimit`` of
300 steps, t_max / control_dt at the defaults (``max_episode_steps`` in the spec, for
wrappers such as ``TimeAwareObservation``); the environment truncates itself at ``t_max``,
so a shorter ``t_max`` just works, and a longer one needs ``gym.make(...,
max_episode_steps=env.max_episode_steps)`` too.

## Version History
- v1: the trunk-impact penalty grows with the trunk's impact speed
  (``impact_penalty_per_speed=4``). With v0's flat 20 body weights, any hand contact before
  an impact that cannot be avoided only adds cost, and even an arrest that is possible can
  cost more than giving up: at v0 = 1.5 m/s on k = 25000 N/m, b = 2000 N s/m a constant
  action of 0.5 arrests the fall with a peak of 38.7 BW, while keeping the hands off lets
  the trunk hit at 15 m/s for 20. Under v1 that impact costs 79 BW. Same dynamics,
  observation, termination and info as v0; only the reward differs.
- v0: first release. ``info["trunk_impact_speed"]`` was added later (v0's reward ignores it);
  0.2.0 renamed ``torque_cost_weight`` / ``reward_torque`` to ``effort_cost_weight`` /
  ``reward_effort`` and ``arrest_dphi1`` / ``arrest_dphi2`` to ``arrest_body_rate`` /
  ``arrest_rate`` (the names the elbow model's environment uses), values unchanged.

## References
Grzelczyk D., Mrozowski J., Awrejcewicz J., "Modelling of Forward Fall on Outstretched
Hands as a System with Ground Contact" (equation numbers above are the paper's).
"""

SPEC = FallSpec(
    name="ForwardFall",
    ids={"ForwardFall-v0": {}, "ForwardFall-v1": {"impact_penalty_per_speed": 4.0}},
    config=EnvConfig,
    scenario=ForwardFallScenario,
    engine=ForwardFallEngine,
    observations=tk.OBSERVATIONS,
    action_size=1,
    doc=DOC,
    module="fallenv.envs.paper",
)


class ForwardFallEnv(FallEnv):
    fall_spec = SPEC

    @property
    def state(self) -> PhysicalState:
        """The current physical state, read-only (for model-based agents and analysis)."""
        return physical_state(self._row)


class ForwardFallVectorEnv(FallVectorEnv):
    """``num_envs`` copies of ``ForwardFallEnv`` stepped in one compiled, parallel call
    (``fallenv.envs.vector.FallVectorEnv``)."""

    fall_spec = SPEC
