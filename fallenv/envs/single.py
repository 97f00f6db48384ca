"""``ForwardFall-v0`` and ``-v1``: the Gymnasium environment (single instance)."""

from __future__ import annotations

from typing import Any

import numpy as np

from fallenv.envs import task as tk
from fallenv.envs.base import FallEnv
from fallenv.envs.config import EnvConfig, Range
from fallenv.envs.contracts import action_value
from fallenv.envs.info import info
from fallenv.envs.spaces import action_space, observation_space
from fallenv.physics.paper.parameters import PAPER
from fallenv.physics.paper.shoulder import MAX_TORQUE, RANGE_OF_MOTION_DEG
from fallenv.physics.paper.state import PhysicalState, is_finite_state, physical_state
from fallenv.render import RENDER_HEIGHT, RENDER_WIDTH, Frame, Renderer

_D = EnvConfig()  # the defaults of every argument, defined once in EnvConfig


class ForwardFallEnv(FallEnv):
    """Forward fall on outstretched hands: arrest the fall with the least peak hand force.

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
    ``Box(float32)`` of 12 values, each clipped into its bounds:

    | # | name | meaning | unit | low | high |
    |---|------|---------|------|-----|------|
    | 0-1 | cos_phi1, sin_phi1 | body 1's angle from the ground (standing: pi/2) | - | -1 | 1 |
    | 2-3 | cos_phi2, sin_phi2 | shoulder angle, body 1 to the arms (hanging: 0) | - | -1 | 1 |
    | 4 | dphi1 | body 1's angular velocity | rad/s | -40 | 40 |
    | 5 | dphi2 | shoulder angular velocity | rad/s | -80 | 80 |
    | 6 | hand_y | hand height (negative: ground compressed) | m | -1 | 2.5 |
    | 7 | hand_dy | hand vertical velocity | m/s | -20 | 20 |
    | 8 | contact | 1 while the hand is on the ground | - | 0 | 1 |
    | 9 | anchor_offset | hand x minus the anchor x0 of (22), 0 off the ground | m | -1 | 1 |
    | 10 | time_fraction | t / t_max | - | 0 | 1 |
    | 11 | peak_body_weights | running peak of F_y / body weight | - | 0 | 50 |

    The running peak and the time make the reward and the time limit Markov.

    ## Rewards
    Per step: ``reward = reward_peak + reward_impact + reward_torque`` with
    ``reward_peak = -(peak_t - peak_{t-1}) / W`` (increments of the running maximum of F_y,
    W = (m1 + m2) g = 671 N, so an episode's sum is -peak F_y / W), ``reward_impact`` on the
    step the trunk reaches the ground (action mode), and ``reward_torque = -torque_cost_weight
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
    (``fallenv.envs.config.RESET_OPTIONS``). The choices live in the episode's state row, so a
    drawn choice costs nothing per step.

    ## Episode End
    Action mode: terminated when the fall is **arrested** (hand on the ground, |phi1'| <
    ``arrest_dphi1`` and |phi2'| < ``arrest_dphi2`` for ``arrest_hold`` s) or at **trunk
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
    | Parameter | Type | Default | Description |
    |-----------|------|---------|-------------|
    | mode | str | "action" | "action": agent sets the shoulder torque; "baseline": (20) |
    | dynamics | str or tuple | "paper" | "paper": (14)-(15) as printed; "consistent": fixed |
    | arm_angle_deg | float or (low, high) | 13.5 | phi_Arm of the figures, deg, [0, 89] |
    | phi0 | float or (low, high) or None | None | rad, (0, pi); replaces arm_angle_deg |
    | lam | float or (low, high) | 4.0 | 1/s, speed of (20), (0, 100] |
    | v0 | float or (low, high) | 0.0 | m/s, speed at the stumble, (26), [0, 5] |
    | ground_stiffness | float or (low, high) | 16000 | N/m, k = k_x = k_y, [0, 1e6] |
    | ground_damping | float or (low, high) | 1000 | N s/m, b = b_x = b_y, [0, 1e5] |
    | max_torque | float | 150 | N m at action 1, both arms (2 x 75 N m; Hurley 1995) |
    | t_max | float | 3.0 | s, time limit |
    | control_dt | float | 0.01 | s, control period (one step) |
    | physics_dt | float | 0.001 | s, RK4 substep (split if stiff), divides control_dt, <= 0.005 |
    | initial_lean_deg | float | 2.0 | deg, forward lean at t = 0 in action mode |
    | range_of_motion_deg | (float, float) | (-50, 165) | deg, shoulder end stops |
    | impact_penalty | float | 20.0 | body weights, penalty of a trunk impact |
    | impact_penalty_per_speed | float | 0.0 | BW per m/s of impact speed over 0.5 m/s (v1: 4) |
    | torque_cost_weight | float | 0.001 | weight of the action^2 cost per step |
    | trunk_clearance | float | 0.15 | m, shoulder height that counts as trunk impact |
    | arrest_hold | float | 0.2 | s, time at rest on the hands that counts as arrest |
    | arrest_dphi1, arrest_dphi2 | float | 0.1, 0.5 | rad/s, "at rest" thresholds |
    | adhesive | bool or tuple | True | (23) as printed; False clips F_y at zero |
    | render_mode | str or None | None | "human" or "rgb_array" |
    | width, height | int | 600, 400 | pixels of a rendered frame |

    ``dynamics`` and ``adhesive`` also take a tuple of choices, one drawn per reset (Starting
    State): ``dynamics=("paper", "consistent")``, ``adhesive=(True, False)``.

    ## Info
    ``force_x, force_y`` (N, both hands), ``peak_force_y`` (N, running maximum including the
    touchdown instant), ``touchdown_time`` (s, +inf before), ``shoulder_torque`` (N m: the
    muscle torque; in baseline mode the torque (21) requires), ``phi1, phi2``, ``arrested``,
    ``trunk_impact``, ``trunk_impact_speed`` (m/s, NaN without a trunk impact; see Episode
    End), ``reward_peak, reward_impact, reward_torque``, and ``t, hand_x, hand_y,
    in_contact, peak_time, peak_force_y_per_hand, peak_body_weights, shoulder_stop_torque``.
    A time that has not happened yet is +inf (a float), in the vector environments too: not
    NaN, which would fail Gymnasium's check_env (it compares infos with ==). The NaN of
    ``trunk_impact_speed`` is a ``fallenv.envs.info.NoImpactSpeed``, a NaN that is == to itself
    for that check (vector infos: a plain NaN in a float64 array).

    ## State
    ``env.state`` is a read-only ``fallenv.physics.paper.state.PhysicalState`` of the current step
    (time, angles and rates, accelerations, ground force, torques, contact mode, anchor x0):
    what a model-based controller may read besides its observation.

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
    - v0: first release. ``info["trunk_impact_speed"]`` was added later (v0's reward ignores it).

    ## References
    Grzelczyk D., Mrozowski J., Awrejcewicz J., "Modelling of Forward Fall on Outstretched
    Hands as a System with Ground Contact" (equation numbers above are the paper's).
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 100}

    def __init__(
        self,
        mode: str = _D.mode,
        dynamics: str | tuple[str, ...] = _D.dynamics,
        arm_angle_deg: Range | None = PAPER.arm_angle_deg,
        phi0: Range | None = None,
        lam: Range = PAPER.lam,
        v0: Range = PAPER.v0,
        ground_stiffness: Range = PAPER.ground_stiffness,
        ground_damping: Range = PAPER.ground_damping,
        max_torque: float = MAX_TORQUE,
        t_max: float = _D.t_max,
        control_dt: float = _D.control_dt,
        physics_dt: float = _D.physics_dt,
        initial_lean_deg: float = _D.initial_lean_deg,
        range_of_motion_deg: tuple[float, float] = RANGE_OF_MOTION_DEG,
        impact_penalty: float = _D.impact_penalty,
        impact_penalty_per_speed: float = _D.impact_penalty_per_speed,
        torque_cost_weight: float = _D.torque_cost_weight,
        trunk_clearance: float = _D.trunk_clearance,
        arrest_hold: float = _D.arrest_hold,
        arrest_dphi1: float = _D.arrest_dphi1,
        arrest_dphi2: float = _D.arrest_dphi2,
        adhesive: bool | tuple[bool, ...] = _D.adhesive,
        render_mode: str | None = None,
        width: int = RENDER_WIDTH,
        height: int = RENDER_HEIGHT,
        **unknown: Any,
    ) -> None:
        kwargs = {
            k: v
            for k, v in locals().items()
            if k not in ("self", "unknown", "render_mode", "width", "height", "__class__")
        }
        self._init_front_end(render_mode, width, height)
        self.config = EnvConfig.from_kwargs(**kwargs, **unknown)
        self._init_time()
        self._body = self.config.body_record()
        self._drive = self.config.drive()
        self._task = self.config.task()
        self._weight = self.config.body.weight
        self.action_space = action_space()
        self.observation_space = observation_space()
        self._row = np.zeros(tk.ROW_SIZE)
        self._obs = np.zeros(tk.OBS_SIZE, dtype=np.float32)
        self._out = np.zeros(tk.OUT_SIZE)
        self._renderer = None
        self._needs_reset = True
        self.scenario = None

    env_name = "ForwardFall-v0"
    _OUT = tk.Out
    _T = int(tk.TaskField.T)

    def _begin(self, options: dict[str, Any] | None) -> None:
        values = self.config.sample_values(self.np_random, options)
        self.scenario = self.config.scenario(values)
        self._row = self.config.initial_task_row(values, self._drive)

    def _refresh(self) -> None:
        tk.task_reset(self._body, self._task, self._row, self._obs, self._out)

    _action = staticmethod(action_value)

    def _advance(self, action: float) -> None:
        tk.task_step(self._body, self._drive, self._task, self._row, action, self._obs, self._out)

    def _state_ok(self) -> bool:
        return is_finite_state(self._row)

    def _info(self) -> dict:
        return info(self._row, self._out, self._weight)

    @property
    def state(self) -> PhysicalState:
        """The current physical state, read-only (for model-based agents and analysis)."""
        return physical_state(self._row)

    def frame(self, label: str | None = None) -> Frame:
        """The current state as a ``fallenv.render.Frame`` (``label``: text in its corner)."""
        default = f"ForwardFall-v0 ({self.config.mode} mode)"
        return Frame.from_state(self.state, default if label is None else label)

    def _new_renderer(self) -> Renderer:
        return Renderer(self.width, self.height, body=self._body)
