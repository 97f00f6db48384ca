"""An environment's keyword arguments, each defined once: name, default, allowed values, meaning.

A model's specification lists its ``Argument``s; everything else follows from that list: the
validated configuration (a frozen dataclass, ``make_config``), the constructor's signature and
the docstring's Arguments table (``signature``, ``arguments_table``), the errors that name an
argument and its range, and which arguments are drawn anew at every reset (a ``Range``, or a
tuple of ``Choices`` / ``Flags``). ``tests/test_contracts.py`` checks every registered
environment against its list.

The arguments several models share are defined here once (``T_MAX``, ``CONTROL_DT``, ...); a
model takes them as they are or ``dataclasses.replace``s a default.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from fallenv.core.checks import check_bool, check_choice, check_range
from fallenv.core.rk4 import MAX_DT

# --- kinds of values -----------------------------------------------------------------------------


def _bounds_text(low: float, high: float, low_open: bool, high_open: bool) -> str:
    if high == math.inf and low_open:
        return f"> {low:g}"
    if high == math.inf:
        return f">= {low:g}"
    return f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"


@dataclass(frozen=True)
class Number:
    """A real number in [low, high] (open ends as given)."""

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    optional: bool = False
    """None is accepted too (its meaning is the argument's)."""

    drawn: ClassVar[bool] = False

    @property
    def type_text(self) -> str:
        return "float or None" if self.optional else "float"

    @property
    def allowed(self) -> str:
        return _bounds_text(self.low, self.high, self.low_open, self.high_open)

    def check(self, name: str, value: Any) -> Any:
        if value is None and self.optional:
            return None
        return check_range(
            name, value, self.low, self.high, low_open=self.low_open, high_open=self.high_open
        )


POSITIVE = Number(0.0, math.inf, low_open=True, high_open=True)
"""A finite number > 0 (times, durations)."""


@dataclass(frozen=True)
class Range:
    """A number, or a (low, high) range drawn uniformly at every reset; stored as (low, high)."""

    low: float
    high: float
    low_open: bool = False
    optional: bool = False
    """None is accepted too: the model's default range (``Engine.default_range``), or none."""

    drawn: ClassVar[bool] = True

    @property
    def type_text(self) -> str:
        return "float or (low, high)" + (" or None" if self.optional else "")

    @property
    def allowed(self) -> str:
        return _bounds_text(self.low, self.high, self.low_open, False)

    def check(self, name: str, value: Any) -> tuple[float, float] | None:
        """(low, high) of a number or a pair; ValueError naming ``name`` otherwise."""
        if value is None and self.optional:
            return None
        lo, hi, low_open = self.low, self.high, self.low_open
        if isinstance(value, np.ndarray) and value.ndim == 0:
            value = value.item()  # a 0-d array is its number
        if isinstance(value, (tuple, list, np.ndarray)):
            if len(value) != 2:
                raise ValueError(f"{name} must be a number or a (low, high) pair, got {value!r}")
            a = check_range(f"{name}[0]", value[0], lo, hi, low_open=low_open)
            b = check_range(f"{name}[1]", value[1], lo, hi, low_open=low_open)
            if b < a:
                raise ValueError(
                    f"{name} must be a (low, high) pair with low <= high, got {value!r}"
                )
            return a, b
        v = check_range(name, value, lo, hi, low_open=low_open)
        return v, v

    @staticmethod
    def default(value: Any) -> Any:
        """How a default is stored: a number as its degenerate range."""
        return (value, value) if isinstance(value, (int, float)) else value


@dataclass(frozen=True)
class Integer:
    """A whole number in [low, high]."""

    low: int
    high: int

    drawn: ClassVar[bool] = False
    type_text: ClassVar[str] = "int"

    @property
    def allowed(self) -> str:
        return f"[{self.low}, {self.high}]"

    def check(self, name: str, value: Any) -> int:
        numeric = isinstance(value, (int, np.integer, float)) and not isinstance(value, bool)
        if not numeric or int(value) != value or not self.low <= value <= self.high:
            raise ValueError(f"{name} must be an integer in {self.allowed}, got {value!r}")
        return int(value)


@dataclass(frozen=True)
class Choice:
    """One of a few strings."""

    choices: tuple[str, ...]
    optional: bool = False
    """None is accepted too."""

    drawn: ClassVar[bool] = False

    @property
    def type_text(self) -> str:
        return "str or None" if self.optional else "str"

    @property
    def allowed(self) -> str:
        return ", ".join(f'"{c}"' for c in self.choices)

    def check(self, name: str, value: Any) -> str | None:
        if value is None and self.optional:
            return None
        return check_choice(name, value, self.choices)


@dataclass(frozen=True)
class Flag:
    """True or False (not 0, 1 or "yes")."""

    drawn: ClassVar[bool] = False
    type_text: ClassVar[str] = "bool"
    allowed: ClassVar[str] = "True, False"

    def check(self, name: str, value: Any) -> bool:
        return check_bool(name, value)


@dataclass(frozen=True)
class Choices:
    """One choice, or a tuple of distinct choices of which every reset draws one."""

    choices: tuple[Any, ...]
    """The allowed values: strings, or (True, False) for a flag."""

    drawn: ClassVar[bool] = True

    @property
    def type_text(self) -> str:
        return ("bool" if self._flags else "str") + " or tuple"

    @property
    def allowed(self) -> str:
        return ", ".join(str(c) if self._flags else f'"{c}"' for c in self.choices)

    @property
    def _flags(self) -> bool:
        return all(isinstance(c, bool) for c in self.choices)

    def _one(self, name: str, value: Any, label: str) -> Any:
        if self._flags:
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(
                    f"{label} must be True, False or a tuple of them (e.g. (True, False)), "
                    f"got {value!r}"
                )
            return bool(value)
        if not isinstance(value, str) or value not in self.choices:
            raise ValueError(
                f"{label} must be one of {self.choices} or a tuple of them, got {value!r}"
            )
        return value

    def check(self, name: str, value: Any) -> Any:
        """A single choice as itself, a tuple or list of choices as a tuple."""
        if not isinstance(value, (tuple, list)):
            return self._one(name, value, name)
        choices = tuple(value)
        if not choices:
            raise ValueError(f"{name} must name at least one of {self.choices}, got {value!r}")
        checked = tuple(self._one(name, c, f"{name}[{i}]") for i, c in enumerate(choices))
        if len(set(checked)) != len(checked):
            raise ValueError(f"{name} must name each of {self.choices} at most once, got {value!r}")
        return checked


@dataclass(frozen=True)
class Pair:
    """Two numbers (low, high), each in its own range."""

    low: Number
    high: Number

    drawn: ClassVar[bool] = False
    type_text: ClassVar[str] = "(float, float)"

    @property
    def allowed(self) -> str:
        return f"{self.low.allowed}, {self.high.allowed}"

    def check(self, name: str, value: Any) -> tuple[float, float]:
        if not isinstance(value, (tuple, list)) or len(value) != 2:
            raise ValueError(f"{name} must be a (low, high) pair of numbers, got {value!r}")
        return self.low.check(f"{name}[0]", value[0]), self.high.check(f"{name}[1]", value[1])


Kind = Number | Integer | Range | Choice | Flag | Choices | Pair


# --- arguments -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Argument:
    """One keyword argument of an environment."""

    name: str
    default: Any
    kind: Kind
    doc: str
    """The meaning, units first (the docstring's Description column)."""

    def stored(self, value: Any) -> Any:
        """``value`` checked, as the configuration stores it (a range as (low, high))."""
        return self.kind.check(self.name, value)

    @property
    def stored_default(self) -> Any:
        return Range.default(self.default) if isinstance(self.kind, Range) else self.default


T_MAX = Argument("t_max", 3.0, POSITIVE, "s, time limit")
CONTROL_DT = Argument("control_dt", 0.01, POSITIVE, "s, control period (one step)")
PHYSICS_DT = Argument(
    "physics_dt",
    0.001,
    Number(0.0, MAX_DT, low_open=True),
    "s, RK4 substep (split where the dynamics is stiff); divides control_dt",
)
V0 = Argument("v0", 0.0, Range(0.0, 5.0), "m/s, speed at the stumble, (26)")
INITIAL_LEAN_DEG = Argument(
    "initial_lean_deg",
    2.0,
    Number(0.0, 45.0),
    "deg, forward lean at t = 0 (a fall from rest)",
)
IMPACT_PENALTY = Argument(
    "impact_penalty", 20.0, Number(0.0, 1e6), "body weights, penalty of a trunk impact"
)
EFFORT_COST_WEIGHT = Argument(
    "effort_cost_weight", 1e-3, Number(0.0, 1e3), "weight of the squared action's cost per step"
)
ARREST_HOLD = Argument(
    "arrest_hold", 0.2, POSITIVE, "s, time at rest on the ground that counts as an arrest"
)
ARREST_RATE = Argument(
    "arrest_rate", 0.5, Number(0.0, 10.0), "rad/s, the arm's joints slower than this are at rest"
)
ARREST_BODY_RATE = Argument(
    "arrest_body_rate", 0.5, Number(0.0, 10.0), "rad/s, body 1 slower than this is at rest"
)
OBSERVE_GROUND = Argument(
    "observe_ground", False, Flag(),
    "True: the observation ends with the episode's ground (see Observation Space)",
)  # fmt: skip
GROUND_NOISE = Argument(
    "ground_noise", 0.0, Number(0.0, 1.0),
    "relative std of a per-episode error in the observed ground's k and b",
)  # fmt: skip
RENDERING = (
    Argument("render_mode", None, Choice(("human", "rgb_array"), optional=True), "how to render"),
    Argument("width", 600, Integer(16, 8192), "pixels of a rendered frame"),
    Argument("height", 400, Integer(16, 8192), "pixels of a rendered frame"),
)
"""The front ends' own arguments, after every model's."""


# --- the configuration ---------------------------------------------------------------------------


class Config:
    """Validated arguments of one environment: a frozen dataclass made by ``make_config``.

    ``from_kwargs`` checks keyword arguments (unknown ones refused by name, each checked by its
    kind, then the model's ``check``); the time steps follow from ``control_dt``, ``physics_dt``
    and ``t_max``.
    """

    arguments: ClassVar[tuple[Argument, ...]] = ()
    renamed: ClassVar[Mapping[str, str]] = {}
    """Deprecated argument name -> its current name (accepted with a DeprecationWarning)."""
    spec: ClassVar[Any] = None
    """The ``FallSpec`` this configuration belongs to (set by the spec)."""

    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> Config:
        """The configuration of an environment's keyword arguments."""
        kwargs = _renamed(cls.renamed, kwargs)
        by_name = {a.name: a for a in cls.arguments}
        unknown = sorted(set(kwargs) - set(by_name))
        if unknown:
            raise ValueError(
                f"unknown argument(s) {', '.join(unknown)}; allowed: {', '.join(sorted(by_name))}"
            )
        config = cls(**{k: by_name[k].stored(v) for k, v in kwargs.items()})
        check_steps(config.control_dt, config.physics_dt, config.t_max)
        config.check()
        return config

    def check(self) -> None:
        """The model's checks across arguments (ValueError naming them); none by default."""

    def training_error(self) -> str | None:
        """Why a policy cannot be trained in this configuration ("argument: reason"), or
        None: it can."""
        return None

    def engine(self) -> Any:
        """The model's ``Engine`` for this configuration (its kernels, sampling, drawing)."""
        return self.spec.engine(self)

    def kwargs(self) -> dict[str, Any]:
        """Keyword arguments that make an environment of this configuration."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @property
    def n_sub(self) -> int:
        """RK4 substeps per control step."""
        return round(self.control_dt / self.physics_dt)

    @property
    def max_episode_steps(self) -> int:
        """Control steps until ``t_max``."""
        return math.ceil(self.t_max / self.control_dt - 1e-9)

    @classmethod
    def drawn(cls) -> tuple[Argument, ...]:
        """The arguments drawn anew at every reset, ranges first, then choices (each group in
        the order of ``arguments``); also the keys ``reset(options=...)`` accepts."""
        ranges = [a for a in cls.arguments if isinstance(a.kind, Range)]
        choices = [a for a in cls.arguments if isinstance(a.kind, Choices)]
        return (*ranges, *choices)


def make_config(
    name: str,
    arguments: Sequence[Argument],
    base: type[Config] = Config,
    module: str | None = None,
    renamed: Mapping[str, str] | None = None,
) -> type[Config]:
    """A frozen dataclass ``name`` with one field per argument (its default as stored)."""
    fields = [(a.name, Any, dataclasses.field(default=a.stored_default)) for a in arguments]
    namespace = {"arguments": tuple(arguments), "renamed": dict(renamed or {})}
    cls = dataclasses.make_dataclass(name, fields, bases=(base,), frozen=True, namespace=namespace)
    if module is not None:
        cls.__module__ = module  # where it can be imported from (pickling)
    return cls


def _renamed(renamed: Mapping[str, str], kwargs: dict[str, Any]) -> dict[str, Any]:
    """``kwargs`` with deprecated names replaced by their new ones, each with a warning."""
    import warnings

    out = dict(kwargs)
    for old, new in renamed.items():
        if old in out:
            if new in out:
                raise ValueError(f"give {new} or its old name {old}, not both")
            warnings.warn(
                f"{old} is deprecated: use {new} (the old name goes in the next release)",
                DeprecationWarning,
                stacklevel=4,
            )
            out[new] = out.pop(old)
    return out


def by_name(record: type, source: object, **derived: Any) -> Any:
    """A kernels' record (a NamedTuple type) of its fields' values: those in ``derived`` as
    given, every other the attribute of ``source`` of the same name (a configuration's
    argument), so that a new argument of the kernels is one field here and one definition."""
    return record(**{f: derived[f] if f in derived else getattr(source, f) for f in record._fields})


def registered_limit(env_spec: Any) -> int | None:
    """The ``max_episode_steps`` registered for ``env_spec``'s id (``gym.make``'s TimeLimit when
    none is passed); None without a spec or a limit."""
    from gymnasium.envs.registration import registry

    registered = registry.get(getattr(env_spec, "id", None)) if env_spec is not None else None
    return None if registered is None else registered.max_episode_steps


def cut_message(env_id: str, config: Any, limit: int) -> str:
    """What to do when the registered TimeLimit is shorter than the steps ``t_max`` implies."""
    own = config.max_episode_steps
    return (
        f"{env_id}: t_max={config.t_max} s is {own} steps of control_dt={config.control_dt} s, "
        f"but gym.make's TimeLimit (the registered max_episode_steps) ends episodes at step "
        f"{limit}; pass max_episode_steps={own} to gym.make / gym.make_vec for whole episodes"
    )


def check_steps(control_dt: float, physics_dt: float, t_max: float) -> None:
    """ValueError unless control_dt is a whole multiple of physics_dt and t_max is at least one
    control step."""
    n = control_dt / physics_dt
    if abs(n - round(n)) > 1e-9 * n or round(n) < 1:
        raise ValueError(
            f"control_dt must be a whole multiple of physics_dt, got {control_dt} and {physics_dt}"
        )
    if t_max < control_dt:
        raise ValueError(f"t_max must be >= control_dt ({control_dt}), got {t_max}")


def frames_per_second(control_dt: float) -> int | float:
    """Real time, one frame per step: 1 / control_dt (an int where it is one)."""
    fps = 1.0 / control_dt
    return round(fps) if abs(fps - round(fps)) < 1e-9 * fps else fps


# --- per-reset draws -----------------------------------------------------------------------------


def checked_options(options: dict[str, Any] | None, allowed: Sequence[str]) -> dict[str, Any]:
    """``reset(options=...)`` as a dict, unknown keys refused by name."""
    if options is not None and not isinstance(options, Mapping):
        raise ValueError(
            f"options must be a dict of reset options ({', '.join(allowed)}), got "
            f"{type(options).__name__} {options!r}"
        )
    options = dict(options or {})
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(
            f"unknown reset option(s) {', '.join(unknown)}; allowed: {', '.join(allowed)}"
        )
    return options


def draw_range(
    rng: np.random.Generator, argument: Argument, bounds: tuple[float, float] | None, option: Any
) -> float | None:
    """One episode's value of a range argument: drawn uniformly from ``bounds`` (always, even
    when ``option`` replaces it, so that one seed draws the same sequence whatever the options),
    then from ``option`` (a number or a range, checked) if it is given; None without bounds or
    option."""
    drawn = uniform(rng, *bounds) if bounds is not None else None
    if option is not None:
        low, high = argument.stored(option)
        drawn = uniform(rng, low, high) if low != high else low
    return drawn


def uniform(rng: np.random.Generator, low: float, high: float) -> float:
    """``rng.uniform(low, high)`` to the bit, for finite bounds: numpy's own formula,
    low + (high - low) x ``rng.random()``, which draws the same double (tested), at a third of
    the cost of the scalar ``uniform`` call (an episode's reset draws six)."""
    return low + (high - low) * rng.random()


def draw_choice(rng: np.random.Generator, argument: Argument, value: Any, option: Any) -> Any:
    """One episode's choice: one of a tuple drawn from ``rng`` (a single choice draws nothing),
    then likewise from ``option`` if it is given."""
    drawn = _pick(rng, value)
    if option is not None:
        drawn = _pick(rng, argument.stored(option))
    return drawn


def _pick(rng: np.random.Generator, value: Any) -> Any:
    return value[int(rng.integers(len(value)))] if isinstance(value, tuple) else value


# --- what follows for the documentation ----------------------------------------------------------


def default_text(value: Any) -> str:
    """A default as the docstring's table shows it (a Python literal)."""
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple):
        return "(" + ", ".join(default_text(v) for v in value) + ")"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def arguments_table(arguments: Sequence[Argument]) -> str:
    """The docstring's Arguments table (Markdown), one row per argument."""
    rows = ["| Parameter | Type | Default | Allowed | Description |", "|---|---|---|---|---|"]
    for a in arguments:
        kind = a.kind.type_text
        rows.append(
            f"| {a.name} | {kind} | {default_text(a.default)} | {a.kind.allowed} | {a.doc} |"
        )
    return "\n".join(rows)


def signature(arguments: Sequence[Argument]) -> inspect.Signature:
    """The keyword-only signature of an environment with these arguments."""
    return inspect.Signature(
        [
            inspect.Parameter(a.name, inspect.Parameter.KEYWORD_ONLY, default=a.default)
            for a in arguments
        ]
    )
