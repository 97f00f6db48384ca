"""ForwardFall-v0 as users meet it: registration, baseline fidelity, rewards, the stiff ground.

Every environment's contracts (checkers, seeding, batches, errors, pickling, rendering) are the
contract suite's (``test_contracts.py``)."""

import math
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import fallenv
from fallenv.envs import ForwardFallEnv
from fallenv.physics.paper.reference import reference
from fallenv.reproduce import figure_curves, load_config


def figure_scenarios():
    config = load_config()
    for name, fig in config["figures"].items():
        for _, params in figure_curves(fig, config.get("defaults", {})):
            yield name, params, float(fig["t_max"])


def run_episode(env, actions=None, seed=0, options=None):
    obs, info = env.reset(seed=seed, options=options)
    env.action_space.seed(seed)
    rng = np.random.default_rng(seed)
    steps = []
    while True:
        a = env.action_space.sample() if actions is None else actions(rng, obs)
        obs, reward, terminated, truncated, info = env.step(a)
        steps.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            return steps


def test_registered_on_import_and_by_module_prefix():
    assert "ForwardFall-v0" in gym.registry and "ForwardFall-v1" in gym.registry
    for env_id in ("ForwardFall-v0", "ForwardFall-v1"):
        assert isinstance(gym.make(env_id).unwrapped, ForwardFallEnv)
    code = (
        "import gymnasium as gym, sys; env = gym.make('fallenv:ForwardFall-v0'); "
        "env.reset(seed=0); print(type(env.unwrapped).__name__)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ForwardFallEnv"


def test_make_vec_uses_the_batched_implementation():
    from fallenv.envs import ForwardFallVectorEnv

    venv = gym.make_vec("ForwardFall-v0", num_envs=3)
    assert isinstance(venv.unwrapped, ForwardFallVectorEnv)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, 12) and obs.dtype == np.float32


@pytest.mark.parametrize("figure, params, t_max", list(figure_scenarios()))
def test_baseline_episode_reproduces_simulate_on_figure_scenarios(figure, params, t_max):
    env = gym.make("ForwardFall-v0", mode="baseline", t_max=t_max, **params)
    steps = run_episode(env)
    info = steps[-1][4]
    tr = fallenv.simulate(**params, t_max=t_max)
    assert steps[-1][3] and not steps[-1][2], "baseline runs to t_max"
    assert info["t"] == pytest.approx(t_max, abs=1e-9)
    assert info["peak_force_y"] == pytest.approx(tr.peak_force_y, rel=1e-4)
    assert info["touchdown_time"] == pytest.approx(tr.touchdown_time, abs=1e-4)


@pytest.mark.parametrize("figure, params, t_max", list(figure_scenarios()))
def test_figure_scenarios_agree_with_the_adaptive_reference(figure, params, t_max):
    tr = fallenv.simulate(**params, t_max=t_max)
    ref = reference(tr.scenario, t_max=t_max, rtol=1e-10)
    assert tr.peak_force_y == pytest.approx(ref.peak_force_y, rel=1e-4)
    assert tr.touchdown_time == pytest.approx(ref.touchdown_time, abs=1e-4)


def test_baseline_episode_reproduces_simulate_on_random_scenarios():
    rng = np.random.default_rng(7)
    for _ in range(12):
        params = {
            "arm_angle_deg": rng.uniform(0, 30),
            "v0": rng.uniform(0, 2),
            "lam": rng.uniform(2, 12),
            "ground_stiffness": rng.uniform(4000, 30000),
            "ground_damping": rng.uniform(200, 2000),
            "dynamics": str(rng.choice(["paper", "consistent"])),
        }
        env = gym.make("ForwardFall-v0", mode="baseline", t_max=2.0, **params)
        info = run_episode(env, seed=int(rng.integers(1000)))[-1][4]
        tr = fallenv.simulate(**params, t_max=2.0)
        assert info["peak_force_y"] == pytest.approx(tr.peak_force_y, rel=1e-4)
        assert info["touchdown_time"] == pytest.approx(tr.touchdown_time, abs=1e-4)


def test_action_mode_peak_matches_reference_under_the_same_torques():
    """Touchdown is located inside the step in action mode too (adaptive solve, same torques)."""
    env = ForwardFallEnv(v0=0.6, dynamics="consistent", effort_cost_weight=0.0)
    obs, _ = env.reset(seed=3)
    start = env.state
    torques = []
    noise = np.random.default_rng(3)
    while True:
        # Arms held forward by a noisy PD law, so the hand lands and the stops stay untouched.
        phi2 = math.atan2(obs[3], obs[2])
        a = float(np.clip(3.0 * (1.4 - phi2) - 0.3 * obs[5] + 0.2 * noise.standard_normal(), -1, 1))
        torques.append(a * env.config.max_torque)
        obs, _, terminated, truncated, info = env.step(np.array([a], dtype=np.float32))
        if terminated or truncated or info["t"] > 0.8:
            break
    t_end = info["t"]

    def torque(t, s):
        return torques[min(int(t / env.config.control_dt + 1e-9), len(torques) - 1)]

    assert math.isfinite(info["touchdown_time"])
    # The adaptive reference must not step across a torque switch, so solve piece by piece.
    ref_peak, ref_td = 0.0, math.nan
    for k in range(len(torques)):
        seg = reference(
            env.scenario, t_max=(k + 1) * env.config.control_dt, drive=env.config.drive(),
            torque=lambda t, s, k=k: torques[k], start=start, rtol=1e-10,
        )  # fmt: skip
        ref_peak = max(ref_peak, seg.peak_force_y)
        if math.isnan(ref_td) and not math.isnan(seg.touchdown_time):
            ref_td = seg.touchdown_time
        start = seg.end
    assert t_end == pytest.approx(len(torques) * env.config.control_dt)
    assert info["touchdown_time"] == pytest.approx(ref_td, abs=1e-6)
    assert info["peak_force_y"] == pytest.approx(ref_peak, rel=1e-4)


@pytest.mark.parametrize("mode", ["action", "baseline"])
def test_reward_terms_add_up_and_sum_to_minus_peak(mode):
    env = gym.make("ForwardFall-v0", mode=mode, v0=0.5)
    steps = run_episode(env, seed=1)
    total_peak = 0.0
    for _, reward, _, _, info in steps:
        parts = info["reward_peak"] + info["reward_impact"] + info["reward_effort"]
        assert info["reward_torque"] == info["reward_effort"]  # the deprecated name, a repeat
        assert reward == pytest.approx(parts, abs=1e-12)
        total_peak += info["reward_peak"]
    weight = fallenv.BodyParameters().weight
    assert total_peak == pytest.approx(-steps[-1][4]["peak_force_y"] / weight, rel=1e-9)
    assert steps[-1][4]["peak_force_y"] > 0


def test_trunk_impact_terminates_with_the_penalty():
    env = gym.make("ForwardFall-v0", v0=0.5)
    # Throwing the arms overhead lets the trunk hit the ground.
    steps = run_episode(env, actions=lambda rng, obs: np.array([1.0], np.float32))
    *_, terminated, truncated, info = steps[-1]
    assert terminated and not truncated and info["trunk_impact"]
    assert info["reward_impact"] == -20.0
    assert sum(s[1] for s in steps) < -20.0


def test_stiff_arm_arrests_the_fall():
    # Holding the arms forward with a PD torque makes a rigid strut: the fall is arrested.
    def pd(rng, obs):
        phi2 = math.atan2(obs[3], obs[2])
        return np.array([np.clip(3.0 * (1.4 - phi2) - 0.3 * obs[5], -1, 1)], np.float32)

    env = gym.make("ForwardFall-v0", v0=0.5)
    *_, terminated, truncated, info = run_episode(env, actions=pd)[-1]
    assert terminated and info["arrested"] and not info["trunk_impact"]
    assert math.isfinite(info["touchdown_time"]) and info["t"] < 3.0


def test_ranges_are_sampled_and_options_override():
    env = ForwardFallEnv(v0=(0.2, 0.9), ground_stiffness=(10000.0, 20000.0))
    v0s = set()
    for seed in range(20):
        env.reset(seed=seed)
        assert 0.2 <= env.scenario.v0 <= 0.9
        assert 10000.0 <= env.scenario.ground.ky <= 20000.0
        v0s.add(env.scenario.v0)
    assert len(v0s) == 20
    env.reset(seed=0, options={"v0": 1.5, "ground_damping": 700.0, "arm_angle_deg": 20.0})
    assert env.scenario.v0 == 1.5 and env.scenario.ground.by == 700.0
    assert env.scenario.arm_angle_deg == pytest.approx(20.0)
    env.reset(seed=0)
    assert env.scenario.v0 != 1.5, "options hold for one episode only"


@pytest.mark.parametrize(
    "kwargs, name",
    [  # across arguments (each argument's own range: the contract suite)
        ({"control_dt": 0.0105}, "control_dt"),
        ({"physics_dt": 0.004, "control_dt": 0.01}, "control_dt"),
        ({"t_max": 0.005}, "t_max"),
        ({"effort_cost_weight": 0.0, "torque_cost_weight": 0.0}, "not both"),
    ],
)
def test_arguments_that_do_not_fit_together_raise_value_error_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ForwardFallEnv(**kwargs)


def test_the_old_argument_names_warn_and_mean_the_new_ones():
    renamed = (("torque_cost_weight", "effort_cost_weight"),
               ("arrest_dphi1", "arrest_body_rate"), ("arrest_dphi2", "arrest_rate"))  # fmt: skip
    for old, new in renamed:
        with pytest.warns(DeprecationWarning, match=f"{old} is deprecated: use {new}"):
            env = ForwardFallEnv(**{old: 0.3})
        assert getattr(env.config, new) == 0.3


def _arms_forward(obs: np.ndarray) -> np.ndarray:
    """A PD law that holds the arms forward, so the hands land and take the fall."""
    phi2 = math.atan2(obs[3], obs[2])
    return np.array([np.clip(3.0 * (1.4 - phi2) - 0.3 * obs[5], -1, 1)], np.float32)


def _landing(**kwargs) -> dict:
    env = ForwardFallEnv(**{"v0": 0.5, **kwargs})
    obs, _ = env.reset(seed=0)
    while True:
        obs, _, terminated, truncated, info = env.step(_arms_forward(obs))
        if terminated or truncated:
            return info


@pytest.mark.parametrize("damping", [7000.0, 2.0e4, 1.0e5])
def test_a_stiffly_damped_ground_steps_stably_at_the_default_physics_dt(damping):
    """These settings raised ZeroDivisionError or gave 1e7-1e10 N before the step adapted."""
    coarse = _landing(ground_damping=damping)
    fine = _landing(ground_damping=damping, physics_dt=1e-4)
    assert coarse["arrested"] and fine["arrested"]
    assert coarse["peak_force_y"] == pytest.approx(fine["peak_force_y"], rel=1e-3)


def test_the_largest_physics_dt_gives_the_same_fall():
    """physics_dt = 5 ms gave peaks 21 times too high on the training distribution."""
    for v0 in (0.2, 0.9):
        for b in (800.0, 2000.0):
            infos = [_landing(v0=v0, ground_damping=b, physics_dt=dt) for dt in (5e-3, 2e-4)]
            assert infos[0]["peak_force_y"] == pytest.approx(infos[1]["peak_force_y"], rel=1e-3)
            assert infos[0]["arrested"] == infos[1]["arrested"]


def test_reset_draws_are_numpys_uniform_to_the_bit():
    # A reset draws with uniform(rng, low, high), not rng.uniform: the same doubles, so that a
    # seed's scenarios are those numpy's scalar uniform gives, degenerate bounds included.
    from fallenv.envs.arguments import uniform

    a, b = np.random.default_rng(7), np.random.default_rng(7)
    bounds = [(0.0, 1.5), (5000.0, 25000.0), (400.0, 2000.0), (3.0, 3.0), (-1e-3, 97.0)]
    for i in range(5000):
        low, high = bounds[i % len(bounds)]
        assert uniform(a, low, high) == b.uniform(low, high)


def test_new_rows_are_fresh_and_start_with_nan_times():
    from fallenv.physics.paper.state import Field, new_row

    first = new_row(phi1=1.2, lam=9.0)
    first[Field.T] = 5.0
    second = new_row()
    assert second[Field.T] == 0.0 and second[Field.PHI1] == 0.0  # the template is untouched
    assert first[Field.PHI1] == 1.2 and first[Field.LAM] == 9.0
    assert np.isnan(second[Field.TOUCHDOWN_TIME]) and np.isnan(second[Field.PEAK_TIME])
    assert second.flags.writeable and len(new_row(len(Field) + 3)) == len(Field) + 3


@pytest.mark.parametrize(
    "kwargs",
    [{}, {"mode": "baseline", "lam": (5.0, 30.0)}, {"impact_penalty_per_speed": 4.0,
     "physics_dt": 0.0025, "range_of_motion_deg": (-60.0, 170.0), "max_torque": 150.0}],
)  # fmt: skip
def test_the_packed_constants_unpack_to_the_records_field_for_field(kwargs):
    from fallenv.envs.paper import task as tk

    engine = ForwardFallEnv(**kwargs).engine
    body, drive, task = tk.unpack(engine.consts)
    assert (body, drive, task) == (engine.body, engine.drive, engine.task)
    assert type(drive.prescribed) is bool and type(task.n_sub) is int
    assert len(engine.consts) == tk.PACKED_SIZE
