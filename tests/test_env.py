"""ForwardFall-v0 as users meet it: registration, checkers, baseline fidelity, rewards, errors."""

import math
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

import fallenv
from fallenv.envs.single import ForwardFallEnv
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
    from fallenv.envs.vector import ForwardFallVectorEnv

    venv = gym.make_vec("ForwardFall-v0", num_envs=3)
    assert isinstance(venv.unwrapped, ForwardFallVectorEnv)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, 12) and obs.dtype == np.float32


@pytest.mark.parametrize("env_id", ["ForwardFall-v0", "ForwardFall-v1"])
@pytest.mark.parametrize("mode", ["action", "baseline"])
def test_gymnasium_and_sb3_checkers_pass_without_warnings(mode, env_id, monkeypatch):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    for render_mode in ("rgb_array", "human"):
        env = gym.make(env_id, mode=mode, render_mode=render_mode)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env.unwrapped, skip_render_check=False)
            sb3_check_env(env.unwrapped)
        env.close()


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
    env = ForwardFallEnv(v0=0.6, dynamics="consistent", torque_cost_weight=0.0)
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
        parts = info["reward_peak"] + info["reward_impact"] + info["reward_torque"]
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


def test_observations_are_float32_inside_bounds_and_fresh():
    env = gym.make("ForwardFall-v0", v0=(0.0, 2.0))
    obs, _ = env.reset(seed=0)
    seen = [obs]
    for _ in range(300):
        obs, *_, terminated, truncated, _ = env.step(env.action_space.sample())
        assert obs.dtype == np.float32 and env.observation_space.contains(obs)
        assert all(obs is not o for o in seen[-3:])
        seen.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()


def test_same_seed_same_episode_and_pickle():
    kw = {"v0": (0.0, 1.0), "ground_damping": (800.0, 1200.0)}
    a = run_episode(gym.make("ForwardFall-v0", **kw), seed=11)
    b = run_episode(gym.make("ForwardFall-v0", **kw), seed=11)
    assert len(a) == len(b)
    for sa, sb in zip(a, b, strict=True):
        np.testing.assert_array_equal(sa[0], sb[0])
        assert sa[1:4] == sb[1:4]
    env = ForwardFallEnv(**kw)
    env.reset(seed=5)
    env.step(np.array([0.2], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    x = env.step(np.array([0.5], np.float32))
    y = clone.step(np.array([0.5], np.float32))
    np.testing.assert_array_equal(x[0], y[0])
    assert x[1] == y[1]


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
    [
        ({"mode": "torque"}, "mode"),
        ({"dynamics": "exact"}, "dynamics"),
        ({"v0": -0.1}, "v0"),
        ({"v0": (1.0, 0.5)}, "v0"),
        ({"v0": (0.0, math.nan)}, r"v0\[1\]"),
        ({"lam": 0.0}, "lam"),
        ({"arm_angle_deg": 120.0}, "arm_angle_deg"),
        ({"phi0": -1.0}, "phi0"),
        ({"ground_stiffness": math.inf}, "ground_stiffness"),
        ({"ground_damping": -1.0}, "ground_damping"),
        ({"max_torque": 0.0}, "max_torque"),
        ({"max_torque": math.nan}, "max_torque"),
        ({"t_max": -1.0}, "t_max"),
        ({"control_dt": 0.0105}, "control_dt"),
        ({"physics_dt": 0.01, "control_dt": 0.02}, "physics_dt"),
        ({"initial_lean_deg": 60.0}, "initial_lean_deg"),
        ({"range_of_motion_deg": (-50.0, 200.0)}, r"range_of_motion_deg\[1\]"),
        ({"render_mode": "ansi"}, "render_mode"),
        ({"max_torqe": 100.0}, "unknown argument"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(kwargs, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gym.make's own warning about an unknown render mode
        with pytest.raises(ValueError, match=name):
            gym.make("ForwardFall-v0", **kwargs)


def test_bad_reset_options_and_nan_action_raise():
    env = ForwardFallEnv()
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(seed=0, options={"speed": 1.0})
    with pytest.raises(ValueError, match="v0"):
        env.reset(seed=0, options={"v0": math.nan})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must not be NaN"):
        env.step(np.array([math.nan], np.float32))


def test_rgb_array_render():
    env = gym.make("ForwardFall-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
