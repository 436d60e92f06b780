"""The Stable-Baselines3 adapter (simmodheli.envs.HelicopterSB3VecEnv) and the LQ policy's
SB3 interface (LQPolicy.predict). Without stable-baselines3 the adapter stands on a local
base with SB3's VecEnv interface, so these tests run everywhere; the last one, with SB3,
runs where it is installed."""
import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

import simmodheli
import simmodheli.envs as envs
from simmodheli.envs import HelicopterEnv, HelicopterVectorEnv, LQPolicy

PACKAGE_ROOT = str(Path(simmodheli.__file__).resolve().parents[1])
OPTS = dict(duration=0.6, gusts=5.0, altitude_band=0.3, observation_noise={"u": 0.02, "psi": 0.01},
            randomize={"mass": {"dist": "normal", "std": 0.03, "relative": True}})


def _python(code: str, extra_path: str = "") -> str:
    path = os.pathsep.join(p for p in (extra_path, PACKAGE_ROOT, os.environ.get("PYTHONPATH", "")) if p)
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": path}, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_importing_envs_imports_neither_the_adapter_nor_sb3():
    out = _python("""
        import sys
        import simmodheli.envs as envs
        before = [m for m in ("simmodheli.envs.sb3", "stable_baselines3", "torch") if m in sys.modules]
        envs.HelicopterSB3VecEnv
        print(before, "simmodheli.envs.sb3" in sys.modules)
    """)
    assert out == "[] True"


def test_the_base_is_sb3s_vec_env_when_it_is_installed(tmp_path):
    # A stand-in package named stable_baselines3 whose VecEnv is a class of its own.
    mod = tmp_path / "stable_baselines3" / "common" / "vec_env"
    mod.mkdir(parents=True)
    for d in (mod.parents[1], mod.parent, mod):
        (d / "__init__.py").write_text("")
    (mod / "base_vec_env.py").write_text("from simmodheli.envs.vec_env_base import VecEnvBase\n"
                                         "class VecEnv(VecEnvBase):\n    pass\n")
    out = _python("""
        from stable_baselines3.common.vec_env.base_vec_env import VecEnv
        from simmodheli.envs import sb3
        print(sb3.SB3_INSTALLED, issubclass(sb3.HelicopterSB3VecEnv, VecEnv))
    """, extra_path=str(tmp_path))
    assert out == "True True"
    from simmodheli.envs import sb3

    try:
        import stable_baselines3  # noqa: F401
    except ModuleNotFoundError:
        assert not sb3.SB3_INSTALLED and sb3.HelicopterSB3VecEnv.__mro__[1].__name__ == "VecEnvBase"


class DummyVecEnvReference:
    """SB3's DummyVecEnv over single environments, written out: each steps its own
    HelicopterEnv, resets it within the step when it ends and keeps the last observation."""

    def __init__(self, n, seed, **opts):
        self.envs = [HelicopterEnv("hover", **opts) for _ in range(n)]
        self.seed = seed
        self.reset_infos = [None] * n

    def reset(self):
        out = []
        for i, env in enumerate(self.envs):
            obs, self.reset_infos[i] = env.reset(seed=self.seed + i)
            out.append(obs)
        return np.stack(out)

    def step(self, actions):
        obs, rewards, dones, infos = [], [], [], []
        for i, env in enumerate(self.envs):
            o, r, term, trunc, info = env.step(actions[i])
            info["TimeLimit.truncated"] = trunc and not term
            if term or trunc:
                info["terminal_observation"] = o
                o, self.reset_infos[i] = env.reset()
            obs.append(o)
            rewards.append(r)
            dones.append(term or trunc)
            infos.append(info)
        return np.stack(obs), np.array(rewards, dtype=np.float32), np.array(dones), infos


def _same_info(a: dict, b: dict):
    assert sorted(a) == sorted(b)
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def test_adapter_follows_sb3s_contract_and_equals_single_envs():
    n, seed = 4, 7
    venv = envs.HelicopterSB3VecEnv(n, "hover", **OPTS)
    ref = DummyVecEnvReference(n, seed, **OPTS)
    assert venv.num_envs == n and venv.observation_space == ref.envs[0].observation_space
    assert venv.action_space == ref.envs[0].action_space
    assert venv.seed(seed) == [seed + i for i in range(n)]
    obs = venv.reset()
    assert obs.shape == (n, 20) and obs.dtype == np.float32
    assert np.array_equal(obs, ref.reset())
    for a, b in zip(venv.reset_infos, ref.reset_infos):
        _same_info(a, b)
    rng = np.random.default_rng(3)
    scale = np.array([0.05, 0.05, 1.0, 1.0], dtype=np.float32)[:, None]  # two crash, two fly to the time limit
    crashed = truncated = 0
    for _ in range(70):
        actions = (rng.uniform(-1, 1, (n, 4)) * scale).astype(np.float32)
        venv.step_async(actions)
        obs, rewards, dones, infos = venv.step_wait()
        r_obs, r_rewards, r_dones, r_infos = ref.step(actions)
        assert obs.dtype == np.float32 and obs.shape == (n, 20)
        assert rewards.dtype == np.float32 and rewards.shape == (n,)
        assert dones.dtype == np.bool_ and dones.shape == (n,)
        assert isinstance(infos, list) and len(infos) == n
        assert np.array_equal(obs, r_obs) and np.array_equal(rewards, r_rewards) and np.array_equal(dones, r_dones)
        for i in range(n):
            _same_info(infos[i], r_infos[i])
            assert isinstance(infos[i]["TimeLimit.truncated"], bool)
            if dones[i]:
                assert venv.observation_space.contains(infos[i]["terminal_observation"])
                _same_info(venv.reset_infos[i], ref.reset_infos[i])
                truncated += infos[i]["TimeLimit.truncated"]
                crashed += not infos[i]["TimeLimit.truncated"]
        assert venv.observation_space.contains(obs[0])
    assert crashed >= 1 and truncated >= 2, (crashed, truncated)
    # step() is step_async then step_wait; step_wait alone has nothing to wait for.
    obs, *_ = venv.step(np.zeros((n, 4), dtype=np.float32))
    assert obs.shape == (n, 20)
    with pytest.raises(ValueError, match="step_async"):
        venv.step_wait()
    for bad, match in ((np.zeros((n, 4)) + 0.1j, "complex"), (np.full((n, 4), 1.5), "outside"),
                       (np.zeros((n, 3)), "shape")):
        with pytest.raises(ValueError, match=match):
            venv.step(bad)
    venv.close()


def test_adapter_attributes_methods_and_render():
    venv = envs.HelicopterSB3VecEnv(3, "hover", duration=0.2, render_mode="rgb_array")
    assert venv.render_mode == "rgb_array" and "rgb_array" in venv.metadata["render_modes"]
    venv.seed(0)
    venv.reset()
    venv.step(np.zeros((3, 4), dtype=np.float32))
    states = venv.get_attr("state")
    assert len(states) == 3 and np.array_equal(np.stack(states), venv.states)
    assert venv.get_attr("time", 1) == [0.02] and venv.get_attr("episode", [0, 2]) == [1, 1]
    assert venv.get_attr("config")[0] is venv.venv.config and venv.has_attr("airframe")
    assert not venv.has_attr("no_such_attribute")
    with pytest.raises(ValueError, match="indices"):
        venv.get_attr("state", [3])
    with pytest.raises(AttributeError, match="share one configuration"):
        venv.set_attr("gusts", 1.0)
    ref = venv.env_method("controller_reference", indices=2)
    assert len(ref) == 1 and ref[0].shape == (4,)
    u = venv.env_method("action_to_inputs", np.ones(4))
    assert np.allclose(u[0], venv.venv.config.u_trim + venv.venv.config.limit) and len(u) == 3
    with pytest.raises(AttributeError, match="env_method"):
        venv.env_method("step", np.zeros(4))
    assert venv.env_is_wrapped(object) == [False] * 3
    frames = venv.env_method("render")
    assert len(frames) == 3 and frames[0].shape == (240, 320, 3)
    picture = venv.render()  # 3 frames on a 2 x 2 grid
    assert picture.shape == (480, 640, 3) and picture[240:, 320:].max() == 0 and picture[:240, :320].std() > 0
    venv.set_options({"anything": 1})
    with pytest.raises(ValueError, match="reset options"):
        venv.reset()
    plain = envs.HelicopterSB3VecEnv(2, "hover", duration=0.2)
    with pytest.warns(UserWarning, match="render_mode"):
        assert plain.render() is None
    venv.close()


def test_lq_policy_predict_single_env():
    env = HelicopterEnv("hover", gusts=3.0, duration=1.0)
    policy, again = LQPolicy(env), LQPolicy(env)
    obs, _ = env.reset(seed=2)
    for _ in range(50):
        actions, state = policy.predict(obs, deterministic=True)
        assert actions.shape == (4,) and actions.dtype == np.float32 and state is None
        assert np.array_equal(policy.predict(obs)[0], actions)  # asked twice: the same action
        assert np.array_equal(again(obs), actions)  # predict and __call__ are one law
        batch, _ = policy.predict(obs[None, :])
        assert batch.shape == (1, 4) and np.array_equal(batch[0], actions)
        obs, *_ = env.step(actions)
    marker = object()
    assert policy.predict(obs, state=marker)[1] is marker  # a recurrent state is passed through
    with pytest.raises(ValueError, match="shape"):
        policy.predict(np.zeros(19, dtype=np.float32))
    with pytest.raises(ValueError, match="episode_start"):
        policy.predict(obs, episode_start=[True, False])
    with pytest.raises(ValueError, match="LQPolicy"):
        LQPolicy(object())


def test_lq_policy_predict_batched_equals_single_policies():
    n, seed, opts = 3, 5, dict(duration=0.6, gusts=4.0)
    vec = HelicopterVectorEnv(n, "hover", **opts)
    policy = LQPolicy(vec)
    singles = [HelicopterEnv("hover", **opts) for _ in range(n)]
    single_policies = [LQPolicy(e) for e in singles]
    obs, _ = vec.reset(seed=seed)
    single_obs = [e.reset(seed=seed + i)[0] for i, e in enumerate(singles)]
    for _ in range(30):
        actions, _ = policy.predict(obs)
        assert actions.shape == (n, 4)
        for i in range(n):
            a_i, _ = single_policies[i].predict(single_obs[i])
            assert np.array_equal(actions[i], a_i)
            single_obs[i] = singles[i].step(a_i)[0]
        obs, *_ = vec.step(actions)
        assert np.array_equal(obs, np.stack(single_obs))
    with pytest.raises(ValueError, match=r"\(3, 20\)"):
        policy.predict(obs[0])
    # episode_start resets the integrators of the flagged controllers only.
    fresh = LQPolicy(vec)
    fresh.predict(obs)
    a_flagged, _ = policy.predict(obs, episode_start=np.array([True, False, False]))
    assert np.array_equal(a_flagged[0], fresh.predict(obs)[0][0])


def test_lq_policy_flies_the_adapter():
    venv = envs.HelicopterSB3VecEnv(2, "hover", gusts=4.0, duration=4.0)
    policy = LQPolicy(venv)
    venv.seed(1)
    obs = venv.reset()
    total = np.zeros(2)
    for _ in range(200):
        actions, _ = policy.predict(obs)
        obs, rewards, dones, infos = venv.step(actions)
        total += rewards
    assert dones.all() and all(info["TimeLimit.truncated"] for info in infos)
    assert total.min() > 0.7 * 200, total  # (the start's perturbation costs most of the first second)


def test_with_stable_baselines3():
    sb3 = pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3.common.env_checker import check_env
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*observation")
        check_env(gym.make("SimModHeli/Hover-v0").unwrapped)
    venv = envs.HelicopterSB3VecEnv(2, "hover", duration=2.0)
    assert isinstance(venv, VecEnv), sb3.__version__
    monitored = VecMonitor(venv)
    mean, _ = evaluate_policy(LQPolicy(monitored), monitored, n_eval_episodes=4)
    assert mean > 0.5 * 100  # 68-91 of 100 (the start's perturbation costs most of the first second)
    norm = VecNormalize(monitored)
    norm.reset()
    obs, rewards, dones, infos = norm.step(np.zeros((2, 4), dtype=np.float32))
    assert obs.shape == (2, 20) and rewards.shape == (2,)
