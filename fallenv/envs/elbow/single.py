"""``ForwardFallElbow-v0``: the elbow model as a Gymnasium environment (single instance)."""

from __future__ import annotations

from typing import Any

import numpy as np

from fallenv.core.rows import STATUS_OK
from fallenv.envs.base import FallEnv
from fallenv.envs.config import Range
from fallenv.envs.contracts import action_vector
from fallenv.envs.elbow import task as tk
from fallenv.envs.elbow.batch import describe
from fallenv.envs.elbow.config import ElbowEnvConfig, Episode
from fallenv.envs.elbow.info import info
from fallenv.envs.elbow.spaces import action_space, observation_space
from fallenv.render import RENDER_HEIGHT, RENDER_WIDTH, Frame

_D = ElbowEnvConfig()


class ForwardFallElbowEnv(FallEnv):
    """Forward fall on outstretched hands with an elbow, muscles and a contact that does not pull.

    ## Description
    Three rigid segments (``fallenv.physics.elbow``): body 1 (legs, trunk and head) pivoting at
    the feet, both upper arms, both forearms with the hands; shoulder and elbow joints. By
    default de Leva's (1996) segments of a young man of 1.741 m and 73.0 kg. Hill-type muscle
    torque generators at shoulder and elbow (flexors and extensors; torque = activation x peak
    isometric torque x f(angle) x f(angular velocity)) with first-order activation dynamics; soft
    end stops (the elbow from straight to 145 deg, the shoulder as in ``ForwardFall-v0``);
    Hunt-Crossley hand contact with regularised friction, which never pulls; chest and face
    contact points, so a failed arrest lands on the trunk and its impact speed is measured.
    The person starts leaning forward (``initial_lean_deg``), arms along the body, elbows
    straight, muscles at rest, rotating at the stumble rate (26) of ``v0`` computed with the
    model's own moment of inertia about the feet.

    ## Action Space
    ``Box(-1, 1, (2,), float32)``: net activations (excitations) of the shoulder and the elbow.
    action[0] > 0 excites the shoulder flexors (raising the arms forward), < 0 the extensors;
    action[1] > 0 excites the elbow flexors (bending the elbow), < 0 the extensors (triceps,
    which resist the elbow's buckling under load). Values outside [-1, 1] are clipped, NaN
    raises. With ``elbow_locked=True`` action[1] is ignored.

    ## Observation Space
    ``Box(float32)`` of 19 values, each clipped into its bounds:

    | # | name | meaning | unit | low | high |
    |---|------|---------|------|-----|------|
    | 0-1 | cos_phi1, sin_phi1 | body 1's angle from the ground (standing: pi/2) | - | -1 | 1 |
    | 2-3 | cos_phi2, sin_phi2 | shoulder angle, body 1 to the upper arms | - | -1 | 1 |
    | 4 | phi3 | elbow flexion (straight: 0) | rad | -1 | 3 |
    | 5-7 | dphi1, dphi2, dphi3 | angular velocities | rad/s | -40/-80/-80 | 40/80/80 |
    | 8-11 | act_* | activation: shoulder flexors, extensors, elbow flexors, extensors | - | 0 | 1 |
    | 12 | hand_y | hand (wrist) height | m | -1 | 2.5 |
    | 13 | hand_dy | hand vertical velocity | m/s | -20 | 20 |
    | 14 | hand_contact | 1 while the hands are on the floor | - | 0 | 1 |
    | 15 | chest_y | height of the lower of chest and face | m | -1 | 2.5 |
    | 16 | trunk_contact | 1 while chest or face is on the floor | - | 0 | 1 |
    | 17 | time_fraction | t / t_max | - | 0 | 1 |
    | 18 | peak_body_weights | running peak of the hands' F_y / body weight | - | 0 | 50 |

    ## Rewards
    ``reward = reward_peak + reward_impact + reward_effort``: ``reward_peak = -(peak_t -
    peak_{t-1}) / W`` (an episode's sum is -peak F_y / W, both hands), ``reward_impact =
    -impact_penalty x v / 0.5 m/s`` on the step the trunk first touches the floor at speed v
    (so ``impact_penalty`` body weights at DeGoede & Ashton-Miller's (2003) failed-arrest line,
    more the faster it lands, nothing for a gentle touch), ``reward_effort =
    -effort_cost_weight x |action|^2``.

    ## Episode End
    Terminated when the fall is **arrested** (hands or trunk on the floor, every joint slower
    than ``arrest_rate`` for ``arrest_hold`` s, no failed arrest) or at a **failed arrest** (the
    trunk lands faster than 0.5 m/s); truncated at ``t_max``. After the end, ``step`` raises
    Gymnasium's ``ResetNeeded`` until ``reset``.

    ## Errors
    As ``ForwardFall-v0``: bad arguments raise ValueError naming them and their range; an action
    of the wrong shape or NaN raises ValueError; a step whose state becomes non-finite raises
    FloatingPointError with the time and the scenario, and leaves the state as it was.

    ## Arguments
    | Parameter | Type | Default | Description |
    |-----------|------|---------|-------------|
    | body | str | "de_leva" | "de_leva": de Leva (1996), scaled; "paper": Table 1, split |
    | body_height | float or None | None | m, [1.2, 2.2]; None: 1.741 male, 1.735 female |
    | body_mass | float or None | None | kg, [35, 150]; None: 73.0 male, 61.9 female |
    | strength | str | "young_male" | "young_male", "young_female", "older_female" (*) |
    | contact | str | "hunt_crossley" | hands: "hunt_crossley" or "paper" ((22)-(24), no pull) |
    | surface | str | "rigid" | "rigid" floor or "padded" surface (Hunt-Crossley only) |
    | elbow_locked | bool | False | True: elbow straight, the one-DOF arm |
    | delay | float | 0.0 | s, neuromuscular delay of the excitations, [0, 0.2] |
    | v0 | float or (low, high) | 0.0 | m/s, speed at the stumble, (26), [0, 5] |
    | ground_stiffness | float or (low, high) or None | None | N/m, k, [0, 1e6] (**) |
    | ground_damping | float or (low, high) or None | None | N s/m, b, [0, 1e5] (**) |
    | initial_lean_deg | float | 2.0 | deg, forward lean at t = 0, [0, 45] |
    | t_max | float | 3.0 | s, time limit |
    | control_dt | float | 0.01 | s, control period (one step) |
    | physics_dt | float | 0.002 | s, RK4 substep (split if stiff), divides control_dt, <= 0.005 |
    | impact_penalty | float | 20.0 | body weights of a trunk impact at 0.5 m/s (linear in v) |
    | effort_cost_weight | float | 0.001 | weight of the squared action's cost per step |
    | arrest_hold | float | 0.2 | s, time at rest that counts as arrest |
    | arrest_rate | float | 0.5 | rad/s, every joint slower than this is "at rest" |
    | render_mode | str or None | None | "human" or "rgb_array" |
    | width, height | int | 600, 400 | pixels of a rendered frame |

    (*) the preset also gives the segments' sex. (**) Hunt-Crossley: k, and c = b / W; None:
    the surface's (rigid: k = 16000 N/m, c = 532 N s/m / 671 N; padded: k halved). The paper's
    law: k_x = k_y = k, b_x = b_y = b; None: 16000 N/m and 1000 N s/m.

    ``reset(options={...})`` overrides ``v0``, ``ground_stiffness`` or ``ground_damping`` (a
    number or a range) for one episode; ranges are drawn uniformly from ``self.np_random``.

    ## Info
    ``force_x, force_y`` (N, both hands), ``peak_force_y`` (N, running maximum),
    ``peak_force_y_per_hand``, ``peak_body_weights``, ``peak_time``, ``touchdown_time``,
    ``trunk_impact`` (bool), ``trunk_impact_time`` (s), ``trunk_impact_speed`` (m/s, into the
    floor), ``arrested``, ``failed_arrest``, ``in_contact``, ``chest_contact``,
    ``head_contact``, ``phi1, phi2, phi3``, ``shoulder_torque, elbow_torque`` (N m, the
    muscles' net), ``shoulder_stop_torque, elbow_stop_torque``, ``reward_peak, reward_impact,
    reward_effort``, ``t, hand_x, hand_y``. Times are +inf until they happen (not NaN, which
    would fail Gymnasium's check_env: it compares infos with ==); ``trunk_impact_speed`` is NaN
    without an impact, as in ForwardFall-v1 (``fallenv.envs.info.NoImpactSpeed``: a NaN that
    is == to itself, for check_env; plain NaN in the vector infos).

    ## Version History
    - v0: first release.

    ## References
    de Leva P. (1996) J Biomech 29:1223-1230; DeGoede K.M., Ashton-Miller J.A. (2002) J Biomech
    35:843-848 and (2003) J Biomech 36:413-420; Hunt K.H., Crossley F.R.E. (1975) J Appl Mech
    42:440-445; the sources of every parameter: ``docs/extended-model-sources.md``.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 100}

    def __init__(
        self,
        body: str = _D.body,
        body_height: float | None = None,
        body_mass: float | None = None,
        strength: str = _D.strength,
        contact: str = _D.contact,
        surface: str = _D.surface,
        elbow_locked: bool = _D.elbow_locked,
        delay: float = _D.delay,
        v0: Range = _D.v0[0],
        ground_stiffness: Range | None = None,
        ground_damping: Range | None = None,
        initial_lean_deg: float = _D.initial_lean_deg,
        t_max: float = _D.t_max,
        control_dt: float = _D.control_dt,
        physics_dt: float = _D.physics_dt,
        impact_penalty: float = _D.impact_penalty,
        effort_cost_weight: float = _D.effort_cost_weight,
        arrest_hold: float = _D.arrest_hold,
        arrest_rate: float = _D.arrest_rate,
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
        self.config = ElbowEnvConfig.from_kwargs(**kwargs, **unknown)
        self._init_time()
        self._episode = Episode(self.config)
        self.model = self._episode.model
        """The ``ElbowModelParameters`` of these arguments (on the surface's default ground)."""
        self._task = self._episode.task
        self._weight = self._episode.weight
        self.action_space = action_space()
        self.observation_space = observation_space()
        self._params = self._episode.base_vector.copy()
        self._row = np.zeros(tk.ROW_SIZE)
        self._obs = np.zeros(tk.OBS_SIZE, dtype=np.float32)
        self._out = np.zeros(tk.OUT_SIZE)
        self._renderer = None
        self._needs_reset = True
        self.scenario: dict[str, float] | None = None
        """The current episode's v0 (m/s), ground_stiffness (N/m) and ground_damping (N s/m)."""

    env_name = "ForwardFallElbow-v0"
    _OUT = tk.Out
    _T = int(tk.TaskField.T)

    def _begin(self, options: dict[str, Any] | None) -> None:
        self.scenario = self.config.sample_values(self.np_random, self.model, options)
        self._params, self._row = self._episode.start(self.scenario)

    def _refresh(self) -> None:
        tk.task_reset(self._params, self._task, self._row, self._obs, self._out)

    @staticmethod
    def _action(action: object) -> tuple[float, ...]:
        return action_vector(action, 2)

    def _advance(self, action: tuple[float, ...]) -> None:
        a0, a1 = action
        tk.task_step(self._params, self._task, self._row, a0, a1, self._obs, self._out)

    def _state_ok(self) -> bool:
        return self._row[tk.TaskField.STATUS] == STATUS_OK

    def _info(self) -> dict:
        return info(self._row, self._out, self._weight)

    def _describe(self) -> str:
        return describe(self.scenario)

    @property
    def row(self) -> np.ndarray:
        """A copy of the current state row (``fallenv.envs.elbow.task.TaskField`` names it)."""
        return self._row.copy()

    def frame(self, label: str | None = None) -> Frame:
        """The current state as a ``fallenv.render.Frame`` (three links)."""
        from fallenv.render import elbow_frame

        default = "ForwardFallElbow-v0"
        return elbow_frame(self._params, self._row, default if label is None else label)
