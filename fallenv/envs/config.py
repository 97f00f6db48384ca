"""The environment's arguments: validation, per-reset sampling of ranges, and the initial row.

Shared by the single and the batched environments so both read arguments the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from fallenv.core.checks import check_choice, check_positive, check_range
from fallenv.envs import task as tk
from fallenv.physics.paper.arm_profile import phi0_from_arm_angle
from fallenv.physics.paper.integrator import Drive
from fallenv.physics.paper.parameters import DYNAMICS, PAPER, Body, BodyParameters, GroundParameters
from fallenv.physics.paper.scenario import (
    MAX_DT,
    SCENARIO_LIMITS,
    Scenario,
    initial_state_row,
    prescribed_drive_spec,
    torque_drive_spec,
)
from fallenv.physics.paper.shoulder import MAX_TORQUE, RANGE_OF_MOTION_DEG

MODES = ("baseline", "action")
_BODY = BodyParameters()  # Table 1; the environment does not vary the body
_BODY_RECORD = _BODY.record()

Range = float | tuple[float, float]

# Scenario parameters that may be a (low, high) range, and their allowed values.
_SAMPLED = SCENARIO_LIMITS

_CHOICES: dict[str, tuple[str | bool, ...]] = {"dynamics": DYNAMICS, "adhesive": (True, False)}
"""Scenario parameters that may be a tuple of choices (one drawn per reset), and their values.
They are drawn after every range, so a seed gives the same ranges' values whatever they are."""

RESET_OPTIONS = (*_SAMPLED, *_CHOICES)
"""The keys ``reset(options=...)`` accepts: scenario parameters for one episode."""


def frames_per_second(control_dt: float) -> int | float:
    """Real time, one frame per step: 1 / control_dt (an int where it is one)."""
    fps = 1.0 / control_dt
    return round(fps) if abs(fps - round(fps)) < 1e-9 * fps else fps


def checked_arguments(
    config: type,
    kwargs: dict[str, Any],
    positive: tuple[str, ...],
    bounded: tuple[tuple[str, float, float], ...],
) -> dict[str, Any]:
    """``kwargs`` with unknown names refused (ValueError naming them and the allowed ones) and
    the ``positive`` and ``bounded`` (name, low, high) ones given checked (``check_positive``,
    ``check_range``); the rest as given, for the config's own checks."""
    allowed = {f.name for f in fields(config)}
    unknown = sorted(set(kwargs) - allowed)
    if unknown:
        raise ValueError(
            f"unknown argument(s) {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}"
        )
    v = dict(kwargs)
    for name in positive:
        if name in v:
            v[name] = check_positive(name, v[name])
    for name, lo, hi in bounded:
        if name in v:
            v[name] = check_range(name, v[name], lo, hi)
    return v


def checked_options(options: dict[str, Any] | None, allowed: tuple[str, ...]) -> dict[str, Any]:
    """``reset(options=...)`` as a dict, unknown keys refused by name."""
    options = dict(options or {})
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(
            f"unknown reset option(s) {', '.join(unknown)}; allowed: {', '.join(allowed)}"
        )
    return options


def draw_range(
    rng: np.random.Generator, name: str, bounds: tuple[float, float] | None, option: Any
) -> Any:
    """One episode's value of a range argument: drawn uniformly from ``bounds`` (always, even
    when ``option`` replaces it, so that one seed draws the same sequence whatever the options),
    then from ``option`` (a number or a range, checked) if it is given."""
    drawn = rng.uniform(*bounds) if bounds is not None else None
    if option is not None:
        low, high = _check_range_arg(name, option)
        drawn = rng.uniform(low, high) if low != high else low
    return drawn


class TimeSteps:
    """What a config with ``control_dt``, ``physics_dt`` and ``t_max`` (s) derives from them."""

    control_dt: float
    physics_dt: float
    t_max: float

    @property
    def n_sub(self) -> int:
        """RK4 substeps per control step."""
        return round(self.control_dt / self.physics_dt)

    @property
    def max_episode_steps(self) -> int:
        """Control steps until ``t_max``."""
        return math.ceil(self.t_max / self.control_dt - 1e-9)


def check_steps(control_dt: float, physics_dt: float, t_max: float) -> None:
    """ValueError unless control_dt is a whole multiple of physics_dt (<= MAX_DT) and t_max at
    least one control step (each already positive)."""
    n = control_dt / physics_dt
    if abs(n - round(n)) > 1e-9 * n or round(n) < 1:
        raise ValueError(
            f"control_dt must be a whole multiple of physics_dt, got {control_dt} and {physics_dt}"
        )
    check_range("physics_dt", physics_dt, 0.0, MAX_DT, low_open=True)
    if t_max < control_dt:
        raise ValueError(f"t_max must be >= control_dt ({control_dt}), got {t_max}")


def _check_range_arg(name: str, value: Any) -> tuple[float, float]:
    low, high, low_open = _SAMPLED[name]
    if isinstance(value, (tuple, list, np.ndarray)):
        if len(value) != 2:
            raise ValueError(f"{name} must be a number or a (low, high) pair, got {value!r}")
        a = check_range(f"{name}[0]", value[0], low, high, low_open=low_open)
        b = check_range(f"{name}[1]", value[1], low, high, low_open=low_open)
        if b < a:
            raise ValueError(f"{name} must be a (low, high) pair with low <= high, got {value!r}")
        return a, b
    v = check_range(name, value, low, high, low_open=low_open)
    return v, v


def _check_one_choice(name: str, value: Any, label: str) -> str | bool:
    """One choice of the parameter ``name``; errors call it ``label`` (``adhesive[1]``)."""
    if name == "adhesive":
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(
                f"{label} must be True, False or a tuple of them (e.g. (True, False)), "
                f"got {value!r}"
            )
        return bool(value)
    if not isinstance(value, str) or value not in DYNAMICS:
        raise ValueError(f"{label} must be one of {DYNAMICS} or a tuple of them, got {value!r}")
    return value


def _check_choice_arg(name: str, value: Any) -> str | bool | tuple[str | bool, ...]:
    """A single choice as itself, a tuple or list of choices as a tuple (drawn per reset)."""
    if not isinstance(value, (tuple, list)):
        return _check_one_choice(name, value, name)
    choices = tuple(value)
    if not choices:
        raise ValueError(f"{name} must name at least one of {_CHOICES[name]}, got {value!r}")
    checked = tuple(_check_one_choice(name, c, f"{name}[{i}]") for i, c in enumerate(choices))
    if len(set(checked)) != len(checked):
        raise ValueError(f"{name} must name each of {_CHOICES[name]} at most once, got {value!r}")
    return checked


def _pick(rng: np.random.Generator, value: Any) -> Any:
    """A tuple's element drawn from ``rng`` (a single choice draws nothing)."""
    return value[int(rng.integers(len(value)))] if isinstance(value, tuple) else value


@dataclass(frozen=True)
class EnvConfig(TimeSteps):
    """Validated environment arguments (see ``ForwardFallEnv``'s Arguments table)."""

    mode: str = "action"
    dynamics: str | tuple[str, ...] = PAPER.dynamics
    arm_angle_deg: tuple[float, float] = (PAPER.arm_angle_deg, PAPER.arm_angle_deg)
    phi0: tuple[float, float] | None = None
    lam: tuple[float, float] = (PAPER.lam, PAPER.lam)
    v0: tuple[float, float] = (PAPER.v0, PAPER.v0)
    ground_stiffness: tuple[float, float] = (PAPER.ground_stiffness, PAPER.ground_stiffness)
    ground_damping: tuple[float, float] = (PAPER.ground_damping, PAPER.ground_damping)
    max_torque: float = MAX_TORQUE
    t_max: float = PAPER.t_max
    control_dt: float = 0.01
    physics_dt: float = 0.001
    initial_lean_deg: float = 2.0
    range_of_motion_deg: tuple[float, float] = RANGE_OF_MOTION_DEG
    impact_penalty: float = 20.0
    impact_penalty_per_speed: float = 0.0
    torque_cost_weight: float = 1e-3
    trunk_clearance: float = 0.15
    arrest_hold: float = 0.2
    arrest_dphi1: float = 0.1
    arrest_dphi2: float = 0.5
    adhesive: bool | tuple[bool, ...] = True

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> EnvConfig:
        """Validate keyword arguments (the environments' own) into a config."""
        v = checked_arguments(
            cls,
            kwargs,
            ("t_max", "control_dt", "physics_dt", "arrest_hold"),
            (
                ("initial_lean_deg", 0.0, 45.0),
                ("impact_penalty", 0.0, 1e6),
                ("impact_penalty_per_speed", 0.0, 1e6),
                ("torque_cost_weight", 0.0, 1e3),
                ("trunk_clearance", 0.0, 1.0),
                ("arrest_dphi1", 0.0, 10.0),
                ("arrest_dphi2", 0.0, 10.0),
            ),
        )
        for name in _SAMPLED:
            if name in v and v[name] is not None:
                v[name] = _check_range_arg(name, v[name])
        if "arm_angle_deg" in v and v["arm_angle_deg"] is None:
            v.pop("arm_angle_deg")
        check_choice("mode", v.get("mode", cls.mode), MODES)
        for name in _CHOICES:
            if name in v:
                v[name] = _check_choice_arg(name, v[name])
        if "max_torque" in v:
            v["max_torque"] = check_range("max_torque", v["max_torque"], 0.0, 2000.0, low_open=True)
        cfg = cls(**v)
        check_steps(cfg.control_dt, cfg.physics_dt, cfg.t_max)
        torque_drive_spec(cfg.range_of_motion_deg)  # validates the range
        return cfg

    @property
    def body(self) -> BodyParameters:
        """Table 1's body (the environment does not vary it)."""
        return _BODY

    def body_record(self) -> Body:
        """The kernels' record of ``body``."""
        return _BODY_RECORD

    def drive(self) -> Drive:
        """Baseline mode: the arm follows (20); action mode: the shoulder torque is the action."""
        if self.mode == "baseline":
            return prescribed_drive_spec()
        return torque_drive_spec(self.range_of_motion_deg)

    def task(self) -> tk.Task:
        """The task's constants for the kernels."""
        return tk.Task(
            max_torque=self.max_torque,
            control_dt=self.control_dt,
            physics_dt=self.physics_dt,
            n_sub=self.n_sub,
            t_max=self.t_max,
            body_weight=self.body.weight,
            impact_penalty=self.impact_penalty,
            torque_cost_weight=self.torque_cost_weight,
            trunk_clearance=self.trunk_clearance,
            arrest_hold=self.arrest_hold,
            arrest_dphi1=self.arrest_dphi1,
            arrest_dphi2=self.arrest_dphi2,
            impact_penalty_per_speed=self.impact_penalty_per_speed,
        )

    def sample_values(
        self, rng: np.random.Generator, options: dict[str, Any] | None = None
    ) -> dict[str, Any]:
        """One episode's scenario values: ranges drawn uniformly from ``rng``, ``options`` applied.

        Every range draws from ``rng`` in a fixed order, even a degenerate one, so one seed gives
        the same scenario whatever the other arguments are. Then ``dynamics`` and ``adhesive``,
        in that order, draw one of their choices each if given as a tuple; a single choice draws
        nothing, so environments without choice tuples draw exactly as before they existed.
        Keys: v0, phi0, lam, ground_stiffness, ground_damping (SI units), arm_angle_deg,
        dynamics (str), adhesive (bool).
        """
        options = checked_options(options, RESET_OPTIONS)
        values: dict[str, Any] = {
            name: draw_range(rng, name, getattr(self, name), options.get(name)) for name in _SAMPLED
        }
        if values["phi0"] is None or "arm_angle_deg" in options and "phi0" not in options:
            values["phi0"] = phi0_from_arm_angle(values["arm_angle_deg"], self.body)
        for name in _CHOICES:
            drawn = _pick(rng, getattr(self, name))
            if name in options and options[name] is not None:
                drawn = _pick(rng, _check_choice_arg(name, options[name]))
            values[name] = drawn
        return values

    def scenario(self, values: dict[str, Any]) -> Scenario:
        """The ``Scenario`` of values from ``sample_values``."""
        return Scenario(
            v0=values["v0"],
            phi0=values["phi0"],
            lam=values["lam"],
            ground=GroundParameters.isotropic(
                values["ground_stiffness"], values["ground_damping"], values["adhesive"]
            ),
            body=self.body,
            dynamics=values["dynamics"],
        )

    @staticmethod
    def values_of(scenario: Scenario) -> dict[str, Any]:
        """The inverse of ``scenario``: the values that rebuild ``scenario`` (also valid reset
        options: they replay the scenario in any environment of the same body)."""
        return {
            "v0": scenario.v0,
            "phi0": scenario.phi0,
            "lam": scenario.lam,
            "ground_stiffness": scenario.ground.ky,
            "ground_damping": scenario.ground.by,
            "dynamics": scenario.dynamics,
            "adhesive": scenario.ground.adhesive,
        }

    def sample_scenario(self, rng: np.random.Generator, options: dict | None = None) -> Scenario:
        """The ``Scenario`` of one draw of ``sample_values``."""
        return self.scenario(self.sample_values(rng, options))

    def initial_task_row(self, values: dict, drive: Drive) -> np.ndarray:
        """The task row at t = 0 for values from ``sample_values`` (see ``initial_row``)."""
        lean = math.radians(self.initial_lean_deg) if self.mode == "action" else 0.0
        k, b = values["ground_stiffness"], values["ground_damping"]
        return initial_state_row(
            _BODY_RECORD, self.body, drive, values["v0"], values["phi0"], values["lam"],
            k, k, b, b, values["adhesive"], values["dynamics"] == "consistent", lean,
            size=tk.ROW_SIZE,
        )  # fmt: skip
