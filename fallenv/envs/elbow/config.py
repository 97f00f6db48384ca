"""``ForwardFallElbow-v0``'s arguments: validation, the model they build, per-reset sampling.

Shared by the single and the batched environments so both read arguments the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from fallenv.core.checks import check_bool, check_choice, check_range
from fallenv.core.table1 import UPRIGHT_PHI1 as INITIAL_PHI1
from fallenv.envs.config import (
    Range,
    TimeSteps,
    _check_range_arg,
    check_steps,
    checked_arguments,
    checked_options,
    draw_range,
)
from fallenv.envs.elbow import task as tk
from fallenv.physics.elbow.contact import CONTACT_LAWS, HAND_ON_FLOOR, HAND_ON_PADDING
from fallenv.physics.elbow.initial import stumble_rate
from fallenv.physics.elbow.integrator import refresh_loads, sync_modes
from fallenv.physics.elbow.model import ElbowModelParameters, with_ground
from fallenv.physics.elbow.muscles import STRENGTH_PRESETS, MuscleParameters
from fallenv.physics.elbow.segments import ChainParameters
from fallenv.physics.elbow.state import HISTORY, new_row
from fallenv.physics.elbow.state import ROW_SIZE as PHYSICS_ROW_SIZE
from fallenv.physics.elbow.trunk import TORSO_IMPACT_SPEED_LIMIT
from fallenv.physics.paper.parameters import PAPER

BODIES = ("de_leva", "paper")
"""``de_leva``: de Leva (1996) segments scaled to body_height and body_mass, of the sex of the
strength preset; ``paper``: Table 1's body with its arm split at the elbow."""
SURFACES = ("rigid", "padded")
"""``rigid``: the hands' soft tissue on a rigid floor; ``padded``: on a padded surface."""
BODY_HEIGHT_RANGE = (1.2, 2.2)
"""m, statures the de Leva scaling is used for here (adults)."""
BODY_MASS_RANGE = (35.0, 150.0)
"""kg."""

RESET_OPTIONS = ("v0", "ground_stiffness", "ground_damping")
"""The keys ``reset(options=...)`` accepts: scenario parameters for one episode."""

_SEX = {"young_male": "male", "young_female": "female", "older_female": "female"}
_SURFACE = {"rigid": HAND_ON_FLOOR, "padded": HAND_ON_PADDING}


@dataclass(frozen=True)
class ElbowEnvConfig(TimeSteps):
    """Validated arguments of ``ForwardFallElbowEnv`` (see its Arguments table)."""

    body: str = "de_leva"
    body_height: float | None = None
    body_mass: float | None = None
    strength: str = "young_male"
    contact: str = "hunt_crossley"
    surface: str = "rigid"
    elbow_locked: bool = False
    delay: float = 0.0
    v0: tuple[float, float] = (PAPER.v0, PAPER.v0)
    ground_stiffness: tuple[float, float] | None = None
    ground_damping: tuple[float, float] | None = None
    initial_lean_deg: float = 2.0
    t_max: float = PAPER.t_max
    control_dt: float = 0.01
    physics_dt: float = 0.002
    """s: the guard splits the steps where the dynamics is stiff and every event is located, so
    2 ms substeps give the peaks of 0.25 ms ones (tests/test_elbow_env.py) in fewer steps."""
    impact_penalty: float = 20.0
    effort_cost_weight: float = 1e-3
    arrest_hold: float = 0.2
    arrest_rate: float = 0.5

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> ElbowEnvConfig:
        """Validate keyword arguments (the environments' own) into a config."""
        v = checked_arguments(
            cls,
            kwargs,
            ("t_max", "control_dt", "physics_dt", "arrest_hold"),
            (
                ("delay", 0.0, 0.2),
                ("initial_lean_deg", 0.0, 45.0),
                ("impact_penalty", 0.0, 1e6),
                ("effort_cost_weight", 0.0, 1e3),
                ("arrest_rate", 0.0, 10.0),
            ),
        )
        for name in RESET_OPTIONS:
            if v.get(name) is not None:
                v[name] = _check_range_arg(name, v[name])
        check_choice("body", v.get("body", cls.body), BODIES)
        check_choice("strength", v.get("strength", cls.strength), STRENGTH_PRESETS)
        check_choice("contact", v.get("contact", cls.contact), CONTACT_LAWS)
        check_choice("surface", v.get("surface", cls.surface), SURFACES)
        if v.get("contact", cls.contact) == "paper" and v.get("surface", cls.surface) != "rigid":
            raise ValueError(
                "surface must be 'rigid' with contact='paper' (the paper's ground has its own "
                "ground_stiffness and ground_damping; the padded preset is a Hunt-Crossley one)"
            )
        if "elbow_locked" in v:
            v["elbow_locked"] = check_bool("elbow_locked", v["elbow_locked"])
        for name, (lo, hi) in (("body_height", BODY_HEIGHT_RANGE), ("body_mass", BODY_MASS_RANGE)):
            if v.get(name) is not None:
                if v.get("body", cls.body) == "paper":
                    raise ValueError(f"{name} must be None with body='paper' (Table 1's body)")
                v[name] = check_range(name, v[name], lo, hi)
        cfg = cls(**v)
        check_steps(cfg.control_dt, cfg.physics_dt, cfg.t_max)
        # Ring buffer of the delay: one command per control step (state.HISTORY of them).
        if cfg.delay > (HISTORY - 2) * cfg.control_dt:
            raise ValueError(
                f"delay must be <= {(HISTORY - 2) * cfg.control_dt:g} s at control_dt = "
                f"{cfg.control_dt:g} s, got {cfg.delay}"
            )
        return cfg

    def chain(self) -> ChainParameters:
        """The three segments of ``body``."""
        if self.body == "paper":
            return ChainParameters.paper()
        return ChainParameters.de_leva(_SEX[self.strength], self.body_height, self.body_mass)

    def model(self) -> ElbowModelParameters:
        """The elbow model these arguments describe (on the surface's default ground)."""
        muscles = MuscleParameters.preset(self.strength)
        muscles = MuscleParameters(**{**_fields(muscles), "delay": self.delay})
        return ElbowModelParameters(
            chain=self.chain(),
            muscles=muscles,
            hand=_SURFACE[self.surface],
            contact=self.contact,
            elbow="locked" if self.elbow_locked else "free",
        )

    def task(self, model: ElbowModelParameters) -> tk.Task:
        """The task's constants for the kernels."""
        return tk.Task(
            control_dt=self.control_dt,
            physics_dt=self.physics_dt,
            n_sub=self.n_sub,
            t_max=self.t_max,
            body_weight=model.chain.weight,
            impact_penalty=self.impact_penalty,
            failed_speed=TORSO_IMPACT_SPEED_LIMIT,
            effort_cost_weight=self.effort_cost_weight,
            arrest_hold=self.arrest_hold,
            arrest_rate=self.arrest_rate,
            locked=self.elbow_locked,
        )

    def default_ground(self, model: ElbowModelParameters) -> tuple[float, float]:
        """(N/m, N s/m): the ground of ``ground_stiffness=None`` / ``ground_damping=None``.

        Hunt-Crossley: the surface preset's k, and b = c W (the inverse of ``with_ground``);
        the paper's law: Table 1's ground, k = 16000 N/m, b = 1000 N s/m.
        """
        if self.contact == "paper":
            return PAPER.ground_stiffness, PAPER.ground_damping
        return model.hand.k, model.hand.c * model.chain.weight

    def sample_values(
        self,
        rng: np.random.Generator,
        model: ElbowModelParameters,
        options: dict[str, Any] | None = None,
    ) -> dict[str, float]:
        """One episode's scenario: ranges drawn uniformly from ``rng``, ``options`` applied.

        Every range draws from ``rng`` in a fixed order, even a degenerate one, so one seed gives
        the same scenario whatever the other arguments are.
        """
        options = checked_options(options, RESET_OPTIONS)
        defaults = dict(zip(RESET_OPTIONS[1:], self.default_ground(model), strict=True))
        values = {}
        for name in RESET_OPTIONS:
            bounds = getattr(self, name)
            bounds = (defaults[name],) * 2 if bounds is None else bounds
            values[name] = float(draw_range(rng, name, bounds, options.get(name)))
        return values


def _fields(obj: Any) -> dict[str, Any]:
    return {f.name: getattr(obj, f.name) for f in fields(obj)}


class Episode:
    """What a reset builds for one scenario: the model vector on its ground and the first row."""

    def __init__(self, config: ElbowEnvConfig) -> None:
        self.config = config
        self.model = config.model()
        self.base_vector = self.model.vector()
        self.task = config.task(self.model)
        self.weight = self.model.chain.weight
        # (26) with the model's own moment of inertia about the feet, linear in v0.
        self._rate_per_speed = stumble_rate(self.model, 1.0)
        self._first_row = np.zeros(tk.ROW_SIZE)
        lean = math.radians(config.initial_lean_deg)
        self._first_row[:PHYSICS_ROW_SIZE] = new_row(phi1=INITIAL_PHI1 - lean)

    def vector(self, values: dict[str, float]) -> np.ndarray:
        """The model vector of one scenario's ground."""
        return with_ground(self.base_vector, values["ground_stiffness"], values["ground_damping"])

    def start(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        """(model vector, first task row) of one scenario: leaning forward by
        ``initial_lean_deg``, arms along the body, elbow straight, muscles at rest, rotating at
        the stumble rate (26) of v0."""
        vector = self.vector(values)
        row = self._first_row.copy()
        row[tk.TaskField.DPHI1] = self._rate_per_speed * values["v0"]
        sync_modes(vector, row)
        refresh_loads(vector, row, np.zeros(6))
        return vector, row


__all__ = ["ElbowEnvConfig", "Episode", "Range", "RESET_OPTIONS"]
