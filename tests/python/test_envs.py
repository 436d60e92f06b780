"""The Gymnasium environments: API conformance, reproducibility, consistency with the
model (the paper's LQ controller keeps the helicopter alive, random actions do not), the
vector environment against single ones, failures and bad options."""
import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import simmodheli as smh
import simmodheli.envs as envs
from simmodheli.envs import HelicopterVectorEnv, HoverEnv, LQPolicy, TrackEnv

RANDOMIZE = {"mass": {"dist": "normal", "std": 0.03, "relative": True},
             "mr_omega": {"dist": "uniform", "low": -2.0, "high": 2.0}}


@pytest.mark.parametrize("env_id", ["SimModHeli/Hover-v0", "SimModHeli/Track-v0"])
def test_check_env(env_id):
    env = gym.make(env_id, render_mode="rgb_array", observation_noise={"u": 0.01, "psi": 0.002})
    assert env.spec.max_episode_steps == (envs.HOVER_STEPS if "Hover" in env_id else envs.TRACK_STEPS)
    check_env(env.unwrapped)
    frame = env.unwrapped.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    assert frame.std() > 0  # something is drawn
    env.close()


@pytest.mark.parametrize("options", [dict(id="SimModHeli/Hover-v0"),
                                     dict(id="SimModHeli/Track-v0", max_distance=None, altitude_band=None),
                                     dict(id="SimModHeli/Hover-v0", observation_noise={"u": 0.05, "phi": 0.01},
                                          randomize=RANDOMIZE)])
def test_check_env_passes_without_warnings(options):
    env = gym.make(**options)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # Gymnasium warns of an unbounded Box, an observation outside it, ...
        check_env(env.unwrapped)
    assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))


def test_observation_bounds_are_the_models():
    names = envs.OBSERVATION_NAMES
    env = HoverEnv(observation_noise={"u": 0.1, "psi": 0.01}, randomize=RANDOMIZE)
    heli, cfg = env.helicopter, env.config
    low, high = env.observation_space.low, env.observation_space.high
    assert np.array_equal(low, -high)
    bound = dict(zip(names, high.astype(float)))
    top = 340.0 * math.sqrt(3.0)  # the largest |v| with each body velocity within 340 m/s
    assert heli.state_bounds[1][heli.state_index("u")] == 340.0
    assert math.isclose(bound["u"], 340.0 + 5 * 0.1, rel_tol=1e-6) and bound["v"] == 340.0
    assert math.isclose(bound["p"], heli.params["mr_omega"] + 2.0, rel_tol=1e-6)  # the largest draw of mr_omega
    assert math.isclose(bound["phi"], math.pi, rel_tol=1e-6) and bound["psi"] > math.pi + 0.049
    # The termination bound, or the start offset (0.5 m on each axis), plus one sample at the top speed.
    assert math.isclose(bound["x_error"], 20.0 + top * 0.02, rel_tol=1e-6)
    assert math.isclose(bound["z_error"], 5.0 + top * 0.02, rel_tol=1e-6)
    assert math.isclose(bound["vz_error"], top, rel_tol=1e-6) and bound["previous_theta0"] == 1.0
    far = HoverEnv(max_distance=None, initial_perturbation={"x": 3.0, "y": 4.0})
    x_bound = far.observation_space.high[names.index("x_error")]
    assert math.isclose(x_bound, 5.0 + top * cfg.duration, rel_tol=1e-6)


def test_observations_stay_in_the_box():
    """Random actions crash the helicopters (30 episodes end, most at the altitude or the
    distance bound), and the model refuses a diverging RK4 sample: every observation, the
    last ones included, is in the Box."""
    n = 16
    vec = HelicopterVectorEnv(n, "hover", autoreset_mode=AutoresetMode.SAME_STEP, gusts=6.0,
                              observation_noise={"u": 0.5, "phi": 0.05, "x_error": 0.2}, randomize=RANDOMIZE)
    space = vec.single_observation_space
    obs, _ = vec.reset(seed=0)
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(600):
        obs, _, term, trunc, info = vec.step(rng.uniform(-1, 1, (n, 4)).astype(np.float32))
        assert all(space.contains(o) for o in obs)
        for i in np.flatnonzero(term | trunc):
            assert space.contains(info["final_obs"][i])
            ended += 1
    assert ended > n
    # RK4 beyond its stability limit: the state turns non-finite, the model refuses the sample,
    # and the episode ends at the last state it accepted, with that state's observation.
    env = HoverEnv(integrator="rk4", substeps=1, gusts=None)
    prev, _ = env.reset(seed=0)
    for _ in range(100):
        obs, r, term, _, info = env.step(np.zeros(4, dtype=np.float32))
        if term:
            break
        prev = obs
    assert term and "solver_error" in info and r == 0.0
    assert np.array_equal(obs, prev) and env.observation_space.contains(obs) and np.all(np.isfinite(env.state))


def test_an_observation_outside_the_box_ends_the_episode():
    env = HoverEnv(gusts=None, initial_perturbation=None)
    obs0, _ = env.reset(seed=0)
    j = envs.OBSERVATION_NAMES.index("theta")
    env._fleet.high[j] = abs(obs0[j]) * 1.5  # a box (symmetric: high only) the trim's pitch nearly fills
    for _ in range(50):
        obs, r, term, _, info = env.step(np.array([0, 0, 0.3, 0], dtype=np.float32))  # pitch it
        if term:
            break
    assert term and r == 0.0 and "observation theta" in info["solver_error"]
    assert abs(obs[j]) <= env._fleet.high[j]  # the last observation inside


def test_roll_and_pitch_are_wrapped():
    env = HoverEnv(gusts=None, initial_perturbation={"phi": 6.0, "theta": 6.0})
    for seed in range(20):
        obs, _ = env.reset(seed=seed)
        assert -math.pi <= obs[6] < math.pi and -math.pi <= obs[7] < math.pi
        x = env.state[[env.helicopter.state_index("phi"), env.helicopter.state_index("theta")]]
        assert np.allclose(np.cos(obs[6:8]), np.cos(x), atol=1e-6) and np.allclose(np.sin(obs[6:8]), np.sin(x),
                                                                                  atol=1e-6)


def _run(env, seed, n, action_seed=None):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed if action_seed is None else action_seed)
    out = [obs]
    rewards = []
    for _ in range(n):
        obs, r, term, trunc, _ = env.step(rng.uniform(-0.2, 0.2, 4).astype(np.float32))
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_same_seed_same_episode():
    env = HoverEnv(observation_noise={"u": 0.02, "q": 0.01}, randomize=RANDOMIZE)
    a = _run(env, 3, 60)
    b = _run(env, 3, 60)
    c = _run(env, 4, 60, action_seed=3)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert not np.array_equal(a[0][0], c[0][0])
    assert env.airframe["mass"] != env.helicopter.params["mass"]  # randomised


def test_lq_policy_holds_hover_and_random_actions_fail():
    env = gym.make("SimModHeli/Hover-v0")
    policy = LQPolicy(env)
    obs, _ = env.reset(seed=0)
    total, steps, term, trunc = 0.0, 0, False, False
    max_err = 0.0
    while not (term or trunc):
        obs, r, term, trunc, info = env.step(policy(obs))
        total += r
        steps += 1
        max_err = max(max_err, float(np.linalg.norm(obs[9:12])))
    assert steps == envs.HOVER_STEPS and trunc and not term
    assert np.any(info["wind"] != 0)  # flown against gusts
    assert total > 0.85 * steps, (total, max_err)
    # Random actions: the same environment terminates early with a much lower return.
    env.action_space.seed(0)
    returns, lengths = [], []
    for seed in range(3):
        env.reset(seed=seed)
        total, n, term, trunc = 0.0, 0, False, False
        while not (term or trunc):
            _, r, term, trunc, _ = env.step(env.action_space.sample())
            total += r
            n += 1
        assert term and not trunc
        returns.append(total)
        lengths.append(n)
    assert max(lengths) < envs.HOVER_STEPS // 2, lengths
    assert max(returns) < 0.25 * steps, returns


def test_lq_policy_tracks_the_paper_maneuver():
    env = TrackEnv(initial_perturbation=None)
    policy = LQPolicy(env)
    obs, _ = env.reset(seed=1)
    total, term, trunc = 0.0, False, False
    while not (term or trunc):
        obs, r, term, trunc, _ = env.step(policy(obs))
        total += r
    assert trunc and not term
    assert total > 0.8 * envs.TRACK_STEPS
    # It climbed 2 m and flies at 2.6 m/s, as the paper's Figs. 14-15.
    x = env.state
    assert abs(-x[env.helicopter.state_index("z")] - 12.0) < 0.2
    assert abs(x[env.helicopter.state_index("u")] - 2.6) < 0.1


def _random_actions(n_envs, n_steps, seed):
    return np.random.default_rng(seed).uniform(-1, 1, (n_steps, n_envs, 4)).astype(np.float32) * \
        np.linspace(0.05, 1.0, n_envs)[None, :, None].astype(np.float32)


@pytest.mark.parametrize("mode,integrator", [(AutoresetMode.NEXT_STEP, "etdrk4"), (AutoresetMode.SAME_STEP, "etdrk4"),
                                             (AutoresetMode.NEXT_STEP, "rk4")])
def test_vector_env_equals_single_envs(mode, integrator):
    # Bit for bit with either fixed-step method: each member's ETDRK4 linear part is its own
    # airframe's Jacobian at its own first step (or one shared with a member starting from
    # the same point bit for bit, which is the same matrix).
    opts = dict(duration=0.6, gusts=5.0, observation_noise={"v": 0.02, "r": 0.01, "z_error": 0.05},
                randomize=RANDOMIZE, integrator=integrator)
    n = 4
    vec = HelicopterVectorEnv(n, "hover", autoreset_mode=mode, **opts)
    ref = SyncVectorEnv([lambda: HoverEnv(**opts) for _ in range(n)], autoreset_mode=mode)
    ov, iv = vec.reset(seed=11)
    orf, irf = ref.reset(seed=11)
    assert np.array_equal(ov, orf)
    ended = 0
    for a in _random_actions(n, 80, 5):
        out_v = vec.step(a)
        out_r = ref.step(a)
        for x, y in zip(out_v[:4], out_r[:4]):
            assert np.array_equal(x, y)
        for key in ("t", "inputs", "wind", "saturated"):
            assert np.array_equal(out_v[4][key], out_r[4][key]), key
        if mode == AutoresetMode.SAME_STEP and "final_obs" in out_r[4]:
            m = out_r[4]["_final_obs"]
            assert np.array_equal(m, out_v[4]["_final_obs"])
            for i in np.flatnonzero(m):
                assert np.array_equal(out_v[4]["final_obs"][i], out_r[4]["final_obs"][i])
        ended += int(np.sum(out_v[2] | out_v[3]))
    assert ended >= n  # every member ended an episode (time limit or crash) and was reset
    assert vec._fleet.batch.exponential == (integrator == "etdrk4")


def test_make_vec_and_track_vector():
    vec = gym.make_vec("SimModHeli/Track-v0", num_envs=3, vectorization_mode="vector_entry_point", duration=1.0)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = vec.reset(seed=0)
    assert obs.shape == (3, 20) and obs.dtype == np.float32
    assert vec.observation_space.contains(obs)
    single = TrackEnv(duration=1.0)
    o1, _ = single.reset(seed=2)
    assert np.array_equal(o1, obs[2])
    obs, r, term, trunc, info = vec.step(np.zeros((3, 4), dtype=np.float32))
    assert r.shape == (3,) and not term.any()
    obs, *_ = vec.reset(options={"reset_mask": np.array([False, True, False])})
    with pytest.raises(ValueError, match="reset_mask"):
        vec.reset(options={"reset_mask": np.array([1, 0, 0])})
    vec.close()


def test_solver_failure_terminates_with_info():
    # An error-controlled preset (the fast one is the fixed-step ETDRK4, one step a sample): the
    # error-controlled ETDRK4, which after a jump of the inputs needs more than 2 steps in a sample
    # (3 at most under these random actions since its doubled steps are checked ever further
    # apart, 4 before, more than 10 before its step doubling).
    env = HoverEnv(integrator="cvode", accuracy="balanced", max_solver_steps=2, gusts=None)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(200):
        _, r, term, trunc, info = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        if "solver_error" in info:
            break
    assert "solver_error" in info and term and not trunc and r == 0.0
    assert "AETDRK4_TOO_MUCH_WORK" in info["solver_error"]
    obs, _ = env.reset(seed=1)  # a reset clears the failure
    assert np.all(np.isfinite(obs))
    # The vector environment flags the member, the others go on (at the trim Fehlberg 8(7)
    # needs fewer than 40 steps per sample, after a jump of the inputs more).
    vec = HelicopterVectorEnv(2, "hover", integrator="cvode", accuracy="accurate", max_solver_steps=40,
                              gusts=None)
    vec.reset(seed=0)
    a = np.zeros((2, 4), dtype=np.float32)
    for _ in range(200):
        a[1] = rng.uniform(-1, 1, 4)
        _, _, term, _, info = vec.step(a)
        if "solver_error" in info:
            break
    assert info["_solver_error"].tolist() == [False, True] and term[1] and not term[0]
    # RK4 beyond its stability limit (one 20 ms substep, h |lambda| = 6.5) diverges at once:
    # the episode ends within a few steps (the non-finite state is a failure: ctest).
    env = HoverEnv(integrator="rk4", substeps=1, gusts=None)
    env.reset(seed=0)
    for k in range(100):
        _, r, term, _, info = env.step(np.zeros(4, dtype=np.float32))
        if term:
            break
    assert term and k < 5


def test_fixed_step_methods_and_cvode_fly_the_same_episode():
    """The default fixed-step RK4 and ETDRK4 against the "accurate" preset (ARKODE's
    Fehlberg 8(7)), under the LQ policy with gusts: the same flight to well within the
    sensor-noise level."""
    runs = []
    for kw in (dict(), dict(integrator="etdrk4"), dict(integrator="cvode", accuracy="accurate")):
        env = HoverEnv(duration=3.0, **kw)
        policy = LQPolicy(env)
        obs, _ = env.reset(seed=5)
        states = []
        for _ in range(150):
            obs, *_ = env.step(policy(obs))
            states.append(env.state[:12])
        runs.append(np.array(states))
    assert env.config.substeps == 4  # h |lambda| = 1.6 at 50 Hz for the xtreme preset
    assert np.ptp(runs[2][:, 0]) > 0.1  # it moved
    for run in runs[:2]:
        err = np.abs(run - runs[2]).max(axis=0)
        assert err[:3].max() < 2e-3 and err[3:6].max() < 5e-3 and err[6:9].max() < 1e-3 and err[9:].max() < 1e-3, err


def test_actions_and_scaling():
    env = HoverEnv(gusts=None, initial_perturbation=None)
    env.reset(seed=0)
    cfg = env.config
    for bad in ([2.0, 0, 0, 0], [np.nan, 0, 0, 0]):
        with pytest.raises(ValueError, match="action"):
            env.step(np.array(bad, dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3, dtype=np.float32))
    # 0 is the trim; +-1 the actuator limit about it, held at the actuators' stops.
    _, _, _, _, info = env.step(np.zeros(4, dtype=np.float32))
    assert np.array_equal(info["inputs"], cfg.u_trim) and not info["saturated"].any()
    _, _, _, _, info = env.step(np.ones(4, dtype=np.float32))
    expect = np.minimum(cfg.u_trim + cfg.limit, cfg.limit)
    assert np.allclose(info["inputs"], expect)
    assert info["saturated"].tolist() == list(cfg.u_trim > 0)
    assert np.allclose(env.inputs_to_action(env.action_to_inputs([0.1, -0.2, 0.3, 0.4])), [0.1, -0.2, 0.3, 0.4])
    # At the trim the helicopter stays put: a near-perfect reward.
    env.reset(seed=0)
    for _ in range(10):
        obs, r, *_ = env.step(np.zeros(4, dtype=np.float32))
    assert r > 0.99 and np.abs(obs[9:16]).max() < 0.05


def test_etdrk4_steps_per_sample():
    """The default ETDRK4 takes the fewest steps of at most half the "fast" preset's step
    (1.75 / Omega) per sample (2 at 50 Hz, 1 at 100 Hz), or ``substeps``; RK4 its
    stability rule's 4."""
    for kw, n in ((dict(), 2), (dict(rate_hz=100.0), 1), (dict(substeps=3), 3), (dict(integrator="rk4"), 4)):
        env = HoverEnv(gusts=None, **kw)
        assert env.config.integrator == kw.get("integrator", "etdrk4") and env.config.substeps == n
        env.reset(seed=0)
        for _ in range(5):
            env.step(np.zeros(4, dtype=np.float32))
        assert env.unwrapped._fleet.batch.stats(0).steps == 5 * n, kw
    fast = HoverEnv(integrator="cvode").config.options.max_step  # the "fast" preset's ETDRK4 step
    assert math.isclose(fast, 3.5 / env.helicopter.params["mr_omega"])


def test_bad_options():
    for kw, match in ((dict(airframe="nope"), "airframe"), (dict(accuracy="exact"), "accuracy"),
                      (dict(gusts=-1.0), "gusts"), (dict(rate_hz=0), "rate_hz"),
                      (dict(duration=0.011), "duration"), (dict(randomize={"masss": {"dist": "normal", "std": 1}}),
                                                           "masss"),
                      (dict(observation_noise={"previous_theta0": 0.1}), "observation_noise"),
                      (dict(max_tilt=2.0), "max_tilt"), (dict(render_mode="human"), "render_mode"),
                      (dict(reward_scales={"position": 0}), "reward_scales"),
                      (dict(max_solver_steps=0), "max_solver_steps"),
                      (dict(integrator="euler"), "integrator")):
        with pytest.raises(ValueError, match=match):
            HoverEnv(**kw)
    with pytest.raises(ValueError, match="num_envs"):
        HelicopterVectorEnv(0)
    with pytest.raises(ValueError, match="maneuver"):
        HoverEnv(maneuver=smh.maneuvers.paper_maneuver())


def test_track_reference_follows_the_maneuver():
    man = smh.maneuvers.coordinated_turn(speed=3.0, turn_rate=0.2, t_turn=4.0, t_after=1.0)
    env = TrackEnv(maneuver=man)
    ref = env.config.reference
    assert env.config.n_steps == int(round(man.t_final * 50))
    speed = np.hypot(ref.velocity[:, 0], ref.velocity[:, 1])
    assert np.allclose(speed, 3.0)
    assert math.isclose(ref.heading[-1], 0.2 * 3.0, rel_tol=1e-9)  # the turn's heading change
    # The path's position is the integral of its velocity.
    step = np.diff(ref.position[:, :2], axis=0)
    assert np.allclose(step, 0.5 * 0.02 * (ref.velocity[1:, :2] + ref.velocity[:-1, :2]))


@pytest.mark.parametrize("integrator", ["rk4", "etdrk4"])
def test_vector_env_threads_give_the_same_episodes(integrator):
    """The C++ threads stepping the helicopters change the wall time, not the numbers (with
    ETDRK4 the linear parts of new episodes are taken on the workers)."""
    opts = dict(duration=0.5, gusts=5.0, randomize=RANDOMIZE, integrator=integrator)
    a, b = HelicopterVectorEnv(5, "hover", **opts), HelicopterVectorEnv(5, "hover", threads=2, **opts)
    assert b._fleet.batch.threads == 2 and a._fleet.batch.threads == 1
    assert np.array_equal(a.reset(seed=3)[0], b.reset(seed=3)[0])
    for act in _random_actions(5, 40, 9):
        for x, y in zip(a.step(act)[:4], b.step(act)[:4]):
            assert np.array_equal(x, y)
    with pytest.raises(ValueError, match="threads"):
        HelicopterVectorEnv(2, "hover", threads=-1)
