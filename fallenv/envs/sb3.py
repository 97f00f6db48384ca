"""One stable-baselines3 ``VecEnv`` over the batched simulator for every model (no Python loop
per environment): ``sb3_vec_env(env_id)`` is the class of a registered id's model,
``ForwardFallSB3VecEnv`` and ``ForwardFallElbowSB3VecEnv`` those of the built-in models.

SB3's conventions differ from Gymnasium's vector API: ``reset()`` returns observations only,
``step_wait`` returns ``(obs, rewards, dones, infos)`` with a list of dicts, a finished
environment is reset at once and its last observation goes in ``infos[i]["terminal_observation"]``,
and time-limit ends are marked ``infos[i]["TimeLimit.truncated"]`` so PPO bootstraps on them.
Finished environments also get the single environment's full ``info`` (peak force, arrest...).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Any, ClassVar

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from fallenv.core.rows import flag
from fallenv.envs.arguments import frames_per_second
from fallenv.envs.batch import FallBatch
from fallenv.envs.contracts import seed_list
from fallenv.envs.spec import FallSpec
from fallenv.render import RENDER_HEIGHT, RENDER_WIDTH, Renderer, check_frame_size


class FallSB3VecEnv(VecEnv):
    """``num_envs`` environments of one model for SB3; keyword arguments as its single env.

    Seeding follows SB3's ``DummyVecEnv``: ``seed=s`` seeds environment i with ``s + i``. A
    sequence of ``num_envs`` seeds seeds each environment with its own (for independent
    streams, e.g. from ``numpy.random.SeedSequence.spawn``); ``seed()`` with a sequence does the
    same at the next ``reset``. Note that ``PPO(seed=s)`` calls ``seed(s)``: seed the VecEnv
    again after building the model to keep streams of your own.
    """

    fall_spec: ClassVar[FallSpec]

    def __init__(
        self,
        num_envs: int = 8,
        seed: int | Sequence[int] | None = None,
        render_mode: str | None = None,
        width: int = RENDER_WIDTH,
        height: int = RENDER_HEIGHT,
        **kwargs: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        check_frame_size(width, height)
        self.width, self.height = int(width), int(height)
        self.batch = FallBatch.from_kwargs(self.fall_spec.config, num_envs, **kwargs)
        self.config = self.batch.config
        self.render_mode = render_mode
        self.metadata = {
            "render_modes": ["rgb_array"],
            "render_fps": frames_per_second(self.config.control_dt),
        }
        self._renderer: Renderer | None = None
        super().__init__(
            self.batch.num_envs, self.batch.observation_space(), self.batch.action_space()
        )
        self._actions = np.zeros(self.num_envs)
        self._pending_seed = seed
        self._options: list[dict] = [{} for _ in range(self.num_envs)]

    def reset(self) -> np.ndarray:
        seed = self._pending_seed
        if seed is not None or self.batch.rngs[0] is None:
            self.batch.seed(seed)
        self._pending_seed = None
        for i in range(self.num_envs):
            self.batch.reset_one(i, self._options[i] or None)
        self._reset_options()
        return self.batch.obs.copy()

    def seed(self, seed: int | Sequence[int] | None = None) -> Sequence[None | int]:
        """Seeds for the next ``reset``: ``seed + i`` for an int, or one per environment."""
        if seed is None:
            self._pending_seed = None
            return [None] * self.num_envs
        seeds = seed_list(seed, self.num_envs)
        self._pending_seed = seeds
        return seeds

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]]:
        b = self.batch
        b.step(self._actions)
        rewards = b.out[:, b.OUT.REWARD].astype(np.float32)
        terminated = flag(b.out[:, b.OUT.TERMINATED])
        truncated = flag(b.out[:, b.OUT.TRUNCATED])
        dones = terminated | truncated
        infos: list[dict] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            i = int(i)
            info = b.info(i)
            info["terminal_observation"] = b.obs[i].copy()
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            infos[i] = info
            b.reset_one(i)
        return b.obs.copy(), rewards, dones, infos

    def close(self) -> None:
        pass

    def get_images(self) -> Sequence[np.ndarray | None]:
        """One RGB frame per environment with ``render_mode="rgb_array"`` (for SB3's
        ``VecVideoRecorder``), else None for each."""
        if self.render_mode != "rgb_array":
            return [None] * self.num_envs
        if self._renderer is None:
            self._renderer = self.batch.renderer(self.width, self.height)
        return [
            self._renderer.rgb_array(self.batch.frame(i, f"env {i}")) for i in range(self.num_envs)
        ]

    def get_attr(self, attr_name: str, indices: int | Sequence[int] | None = None) -> list[Any]:
        return [getattr(self, attr_name) for _ in self._get_indices(indices)]

    def _all(self, what: str, indices: int | Sequence[int] | None) -> list[int]:
        """The indices, if they are every environment's: the batch's environments share one
        object, so an attribute or method cannot act on some of them only."""
        chosen = list(self._get_indices(indices))
        if sorted(chosen) != list(range(self.num_envs)):
            raise ValueError(
                f"{what}: the {self.num_envs} environments of this batched VecEnv share their "
                f"attributes and methods, so it acts on all of them; pass indices=None, not "
                f"{indices!r}"
            )
        return chosen

    def set_attr(
        self, attr_name: str, value: Any, indices: int | Sequence[int] | None = None
    ) -> None:
        self._all("set_attr", indices)
        setattr(self, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args,
        indices: int | Sequence[int] | None = None,
        **method_kwargs,
    ) -> list:
        method = getattr(self, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._all("env_method", indices)]

    def env_is_wrapped(
        self, wrapper_class: type, indices: int | Sequence[int] | None = None
    ) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


@cache
def sb3_vec_env(env: str | FallSpec) -> type[FallSB3VecEnv]:
    """The SB3 ``VecEnv`` class of a registered id's model (or of a ``FallSpec``): keyword
    arguments as its single environment, the id's own (``ForwardFall-v1``'s reward) applied."""
    from fallenv.envs.registration import spec_of

    spec = spec_of(env) if isinstance(env, str) else env
    extra = dict(spec.ids.get(env, {})) if isinstance(env, str) else {}
    namespace: dict[str, Any] = {"fall_spec": spec, "__module__": __name__}
    if extra:

        def __init__(self, num_envs: int = 8, seed=None, **kwargs: Any) -> None:  # noqa: N807
            FallSB3VecEnv.__init__(self, num_envs, seed, **{**extra, **kwargs})

        namespace["__init__"] = __init__
    name = f"{spec.name}SB3VecEnv" if not extra else f"{spec.name}SB3VecEnv_{env}"
    return type(name, (FallSB3VecEnv,), namespace)


ForwardFallSB3VecEnv = sb3_vec_env("ForwardFall-v0")
ForwardFallElbowSB3VecEnv = sb3_vec_env("ForwardFallElbow-v0")
