"""The training envelope: ``dynamics`` and ``adhesive`` as tuples of choices, drawn per reset."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils import seeding

import fallenv  # noqa: F401
from fallenv.core.rows import flag
from fallenv.envs import ForwardFallEnv
from fallenv.envs.paper import RESET_OPTIONS
from fallenv.envs.paper.task import TaskField
from fallenv.envs.sb3 import ForwardFallSB3VecEnv

RANGES = {"v0": (0.0, 1.5), "ground_stiffness": (5000.0, 25000.0), "ground_damping": (400.0, 2e3)}
ENVELOPE = {**RANGES, "dynamics": ("paper", "consistent"), "adhesive": (True, False)}


def _expected(seed: int, dynamics: tuple | None, adhesive: tuple | None) -> dict:
    """What a reset with ``seed`` must draw, replayed on a generator of Gymnasium's seeding:
    one uniform per range in SCENARIO_LIMITS' order (arm_angle_deg, phi0 (None: no draw), lam,
    v0, k, b), degenerate ones too, then one integer per choice tuple."""
    rng = seeding.np_random(seed)[0]
    rng.uniform(13.5, 13.5)  # arm_angle_deg
    rng.uniform(4.0, 4.0)  # lam
    out = {name: rng.uniform(*bounds) for name, bounds in RANGES.items()}  # v0, k, b
    out["dynamics"] = dynamics[rng.integers(len(dynamics))] if dynamics else "paper"
    out["adhesive"] = adhesive[rng.integers(len(adhesive))] if adhesive else True
    return out


def _drawn(env: ForwardFallEnv) -> dict:
    s = env.scenario
    return {"v0": s.v0, "ground_stiffness": s.ground.ky, "ground_damping": s.ground.by,
            "dynamics": s.dynamics, "adhesive": s.ground.adhesive}  # fmt: skip


def test_the_default_environment_is_the_papers_model():
    env = gym.make("ForwardFall-v0").unwrapped
    for seed in range(3):
        env.reset(seed=seed)
        assert env.scenario.dynamics == "paper" and env.scenario.ground.adhesive is True
        assert not flag(env._row[TaskField.CONSISTENT]) and flag(env._row[TaskField.ADHESIVE])


@pytest.mark.parametrize(
    ("dynamics", "adhesive"),
    [(None, None), (("paper", "consistent"), None), (None, (True, False)),
     (("paper", "consistent"), (True, False)), (("consistent", "paper"), (False,))],
)  # fmt: skip
def test_choices_draw_after_the_ranges_so_existing_seeds_keep_their_scenarios(dynamics, adhesive):
    kw = dict(RANGES)
    if dynamics:
        kw["dynamics"] = dynamics
    if adhesive:
        kw["adhesive"] = adhesive
    env = ForwardFallEnv(**kw)
    for seed in range(12):
        env.reset(seed=seed)
        assert _drawn(env) == _expected(seed, dynamics, adhesive), seed


def test_every_combination_is_drawn_about_equally_often():
    env = ForwardFallEnv(**ENVELOPE)
    env.reset(seed=0)
    counts: dict[tuple, int] = {}
    n = 800
    for _ in range(n):
        env.reset()
        key = (env.scenario.dynamics, env.scenario.ground.adhesive)
        counts[key] = counts.get(key, 0) + 1
    assert len(counts) == 4
    # binomial(800, 1/4): sd 12.2; +-5 sd
    assert all(abs(c - n / 4) < 62 for c in counts.values()), counts


def test_a_drawn_choice_runs_exactly_as_that_choice_given_alone():
    """The row's flags carry the episode's choice: same steps as an environment built with it."""
    env = ForwardFallEnv(**ENVELOPE)
    seen = set()
    rng = np.random.default_rng(0)
    for seed in range(40):
        env.reset(seed=seed)
        d, a = env.scenario.dynamics, env.scenario.ground.adhesive
        if (d, a) in seen:
            continue
        seen.add((d, a))
        assert flag(env._row[TaskField.CONSISTENT]) == (d == "consistent")
        assert flag(env._row[TaskField.ADHESIVE]) == a
        alone = ForwardFallEnv(dynamics=d, adhesive=a)
        options = {k: v for k, v in _drawn(env).items() if k not in ("dynamics", "adhesive")}
        alone.reset(seed=seed, options=options)
        actions = rng.uniform(-0.2, 0.6, (150, 1)).astype(np.float32)
        for action in actions:
            x, y = env.step(action), alone.step(action)
            np.testing.assert_array_equal(x[0], y[0])
            assert x[1:4] == y[1:4]
            if x[2] or x[3]:
                break
    assert len(seen) == 4


def _arms_forward(obs: np.ndarray) -> np.ndarray:
    """A PD law that holds the arms forward, so the hands land and take the fall."""
    phi2 = np.arctan2(obs[3], obs[2])
    return np.array([np.clip(3.0 * (1.4 - phi2) - 0.3 * obs[5], -1, 1)], np.float32)


def test_the_drawn_adhesion_reaches_the_ground_force():
    """On a lightly damped ground the rebound pulls on an adhesive ground (F_y < 0), never on
    one that cannot pull."""
    env = ForwardFallEnv(v0=0.5, ground_damping=400.0, adhesive=(True, False))
    low = {}
    for adhesive in (True, False):
        obs, _ = env.reset(seed=0, options={"adhesive": adhesive})
        assert env.scenario.ground.adhesive is adhesive
        forces = []
        while True:
            obs, _, te, tr, info = env.step(_arms_forward(obs))
            forces.append(info["force_y"])
            if te or tr:
                break
        assert info["arrested"]
        low[adhesive] = min(forces)
    assert low[False] == 0.0 and low[True] < -100.0, low


def test_reset_options_choose_for_one_episode():
    assert {"dynamics", "adhesive"} <= set(RESET_OPTIONS)
    env = ForwardFallEnv(**ENVELOPE)
    for seed in range(6):
        env.reset(seed=seed, options={"dynamics": "consistent", "adhesive": False})
        assert env.scenario.dynamics == "consistent" and env.scenario.ground.adhesive is False
    fixed = ForwardFallEnv()  # a scalar environment takes a tuple option too: one drawn
    drawn = set()
    for seed in range(30):
        fixed.reset(seed=seed, options={"dynamics": ("paper", "consistent")})
        drawn.add(fixed.scenario.dynamics)
    assert drawn == {"paper", "consistent"}
    fixed.reset(seed=0)
    assert fixed.scenario.dynamics == "paper", "options hold for one episode only"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dynamics": "exact"}, r"dynamics must be one of \('paper', 'consistent'\)"),
        ({"dynamics": ("paper", "exact")}, r"dynamics\[1\] must be one of \('paper', 'consist"),
        ({"dynamics": ()}, r"dynamics must name at least one of \('paper', 'consistent'\)"),
        ({"dynamics": ("paper", "paper")}, "dynamics must name each of .* at most once"),
        ({"adhesive": "no"}, r"adhesive must be True, False or a tuple of them"),
        ({"adhesive": (True, 0)}, r"adhesive\[1\] must be True, False"),
        ({"adhesive": (True, True)}, "adhesive must name each of .* at most once"),
    ],
)
def test_bad_choices_name_the_parameter_and_the_allowed_values(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ForwardFallEnv(**kwargs)
    env = ForwardFallEnv()
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=kwargs)


def test_vector_envs_draw_per_environment_as_single_envs_seeded_seed_plus_i():
    n = 8
    venv = gym.make_vec("ForwardFall-v0", num_envs=n, **ENVELOPE)
    venv.reset(seed=100)
    sb3 = ForwardFallSB3VecEnv(n, seed=100, **ENVELOPE)
    sb3.reset()
    single = ForwardFallEnv(**ENVELOPE)
    choices = set()
    for i in range(n):
        single.reset(seed=100 + i)
        for batch in (venv.unwrapped.batch, sb3.batch):
            assert batch.scenario(i) == single.scenario, i
            row = batch.rows[i]
            assert flag(row[TaskField.CONSISTENT]) == (single.scenario.dynamics == "consistent")
            assert flag(row[TaskField.ADHESIVE]) == single.scenario.ground.adhesive
        choices.add((single.scenario.dynamics, single.scenario.ground.adhesive))
    assert len(choices) > 1, "the environments of a batch draw their own choices"


def test_sb3_autoreset_draws_a_new_choice_per_episode():
    venv = ForwardFallSB3VecEnv(2, seed=3, **ENVELOPE)
    venv.reset()
    seen = set()
    for _ in range(300):  # arms overhead: short episodes that end at the trunk impact
        _, _, dones, _ = venv.step(np.ones((2, 1), np.float32))
        for i in np.flatnonzero(dones):
            s = venv.batch.scenario(int(i))
            seen.add((s.dynamics, s.ground.adhesive))
    assert len(seen) == 4
