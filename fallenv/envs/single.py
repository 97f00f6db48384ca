"""One Gymnasium environment class for every model: ``FallEnv``, bound to a model's
``FallSpec`` by a subclass (``class ForwardFallEnv(FallEnv): fall_spec = SPEC``).

The subclass gets its signature and its docstring from the specification (one definition of
each argument); ``reset`` and ``step`` keep the contracts of ``fallenv.envs.contracts``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar

import gymnasium as gym
import numpy as np

from fallenv.envs.arguments import cut_message, frames_per_second, registered_limit
from fallenv.envs.contracts import divergence, reset_needed, runs_cleanly
from fallenv.envs.spec import Engine, FallScenario, FallSpec
from fallenv.render import RENDER_HEIGHT, RENDER_WIDTH, check_frame_size

if TYPE_CHECKING:
    from fallenv.render import Frame, Renderer


class FallEnv(gym.Env):
    """A single fall environment of the model ``fall_spec`` (see the subclass's docstring)."""

    fall_spec: ClassVar[FallSpec]
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 100}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "fall_spec" in cls.__dict__:
            cls.__signature__ = cls.fall_spec.signature()
            if cls.__doc__ is None:
                cls.__doc__ = cls.fall_spec.docstring()

    def __init__(
        self,
        *,
        render_mode: str | None = None,
        width: int = RENDER_WIDTH,
        height: int = RENDER_HEIGHT,
        **kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}"
            )
        check_frame_size(width, height)
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)
        spec = self.fall_spec
        self.config = spec.config.from_kwargs(**kwargs)
        self.metadata = {**self.metadata, "render_fps": frames_per_second(self.config.control_dt)}
        self.engine: Engine = spec.engine(self.config)
        e = self.engine
        self.action_space = e.action_space()
        self.observation_space = e.observation_space()
        self._row = np.zeros(e.row_size)
        self._params = np.zeros(e.params_size)
        self._obs = np.zeros(e.obs_size, dtype=np.float32)
        self._out = np.zeros(e.out_size)
        self._renderer: Renderer | None = None
        self._needs_reset = True
        self._steps = 0  # of the current episode
        self._warned_cut = False
        self.scenario: FallScenario | None = None
        """The current episode's scenario: the values its reset drew."""

    # Gymnasium's API -----------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self._note_a_cut_episode()
        self._steps = 0
        e = self.engine
        self.scenario = e.sample(self.np_random, options)
        e.start(self.scenario, self._row, self._params)
        e.refresh(self._row, self._params, self._obs, self._out)
        e.write_ground(self.scenario, self._obs)
        self._needs_reset = False
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), e.info(self._row, self._out)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._needs_reset:
            what = (
                f"{self.fall_spec.name} was never reset"
                if self.scenario is None
                else "the episode has ended (terminated or truncated)"
            )
            raise reset_needed(what)
        e = self.engine
        a = e.check_action(action)
        row, params, obs, out = self._row, self._params, self._obs, self._out
        saved = row.copy()
        if not runs_cleanly(lambda: e.step(row, params, a, obs, out), lambda: e.row_ok(row)):
            row[:] = saved
            e.refresh(row, params, obs, out)
            raise divergence(self.fall_spec.name, e.time(saved), self.scenario)
        self._steps += 1
        o = e.outputs
        terminated, truncated = bool(out[o.TERMINATED] > 0.5), bool(out[o.TRUNCATED] > 0.5)
        self._needs_reset = terminated or truncated
        info = e.info(row, out)
        if self.render_mode == "human":
            self.render()
        return obs.copy(), float(out[o.REWARD]), terminated, truncated, info

    def _note_a_cut_episode(self) -> None:
        """Warn (once) when the episode just reset was cut by ``gym.make``'s TimeLimit at the
        id's registered ``max_episode_steps``, short of the steps ``t_max`` implies (the
        environment cannot see the wrapper, only that an unfinished episode was reset at
        exactly that step)."""
        limit = registered_limit(self.spec)
        own = self.config.max_episode_steps
        if self._warned_cut or self._needs_reset or limit is None or not self._steps == limit < own:
            return
        self._warned_cut = True
        gym.logger.warn(cut_message(self.spec.id, self.config, limit))

    @property
    def dt(self) -> float:
        """s, the time one step advances (``control_dt``)."""
        return self.config.control_dt

    @property
    def max_episode_steps(self) -> int:
        """Steps until ``t_max``, where the environment truncates itself."""
        return self.config.max_episode_steps

    @property
    def row(self) -> np.ndarray:
        """A copy of the current state row (the model's task layout names its fields)."""
        return self._row.copy()

    def frame(self, label: str | None = None) -> Frame:
        """The current state as a ``fallenv.render.Frame`` (``label``: text in its corner)."""
        e = self.engine
        return e.frame(self._row, self._params, e.label if label is None else label)

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode=...")
            return None
        if self._renderer is None:
            from fallenv.render import Renderer

            self._renderer = Renderer(self.width, self.height)
        if self.render_mode == "rgb_array":
            return self._renderer.rgb_array(self.frame())
        self._renderer.human(self.frame(), self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_renderer"] = None  # a pygame window does not pickle
        return state


def __getattr__(name: str) -> Any:
    """``ForwardFallEnv``'s old home (deprecated: ``fallenv.envs.ForwardFallEnv``)."""
    if name == "ForwardFallEnv":
        import warnings

        from fallenv.envs.paper import ForwardFallEnv

        warnings.warn(
            "fallenv.envs.single.ForwardFallEnv is deprecated: import it from fallenv.envs "
            "(the old name goes in the next release)",
            DeprecationWarning,
            stacklevel=2,
        )
        return ForwardFallEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
