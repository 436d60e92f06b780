"""The environments' per-step C++ kernels (batch/env_step.hpp: _core.env_evaluate and
_core.EnvGusts) equal the numpy formulas they replace bit for bit, on random states
(angles across +-pi, far errors, non-finite states) and random gust filters."""
from __future__ import annotations

import math

import numpy as np
import pytest

from simmodheli import _core, wind
from simmodheli.envs.gusts import GustFilter

TWO_PI = 2.0 * math.pi


def _wrap(a):
    return np.remainder(a + math.pi, TWO_PI) - math.pi


def numpy_evaluate(xt, ref, prev, rate, w, cos_tilt, band, max_distance):
    """The numpy formulas of envs/fleet.py before the C++ kernel (the oracle)."""
    u, v, w_, p, q, r, phi, theta, psi, px, py, pz = xt
    rp, rv, rpsi = ref[:, :3], ref[:, 3:6], ref[:, 6]
    cph, sph, cth, sth, cps, sps = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    vz1 = sph * v + cph * w_
    vh_x = cth * u + sth * vz1
    vh_y = cph * v - sph * w_
    vh_z = -sth * u + cth * vz1
    ex, ey, ez = rp[:, 0] - px, rp[:, 1] - py, rp[:, 2] - pz
    e = (cps * ex + sps * ey, -sps * ex + cps * ey, ez,
         (cps * rv[:, 0] + sps * rv[:, 1]) - vh_x, (-sps * rv[:, 0] + cps * rv[:, 1]) - vh_y, rv[:, 2] - vh_z,
         _wrap(rpsi - psi))
    obs_t = np.empty((20, xt.shape[1]))
    obs_t[:8] = xt[:8]
    obs_t[8] = _wrap(psi)
    obs_t[9:16] = e
    obs_t[16:] = prev.T
    wp, wv, wpsi, wr = w
    cost = (wp * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) + wv * (e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
            + wpsi * (e[6] * e[6]) + wr * (p * p + q * q + r * r))
    rate_cost = ((rate[:, 0] * rate[:, 0] + rate[:, 1] * rate[:, 1])
                 + (rate[:, 2] * rate[:, 2] + rate[:, 3] * rate[:, 3]))
    terminated = (cph * cth) < cos_tilt
    terminated |= np.abs(ez) > band
    terminated |= (ex * ex + ey * ey) > max_distance ** 2
    terminated |= ~np.isfinite(cost)
    return obs_t, cost, rate_cost, terminated


def test_env_evaluate_equals_the_numpy_formulas():
    rng = np.random.default_rng(7)
    m = 257
    xt = rng.normal(0.0, 2.0, (12, m))
    xt[6:9] = rng.uniform(-7.0, 7.0, (3, m))  # across +-pi and beyond
    xt[8, :6] = [math.pi, -math.pi, 3 * math.pi, 0.0, -0.0, np.nextafter(math.pi, 0)]
    xt[9:12] *= 50.0
    xt[3, 7] = np.nan  # a non-finite state: a non-finite cost, terminated
    ref = rng.normal(0.0, 5.0, (m, 7))
    ref[:, 6] = rng.uniform(-10.0, 10.0, m)
    prev, rate = rng.uniform(-1, 1, (m, 4)), rng.uniform(-2, 2, (m, 4))
    w = (1 / 1.5 ** 2, 1 / 2.0 ** 2, 1 / 0.7 ** 2, 1 / 0.9 ** 2)
    cos_tilt, band, dist = math.cos(1.0), 40.0, 90.0
    ang = np.ascontiguousarray(xt[6:9])

    def terms(cos_tilt, band, dist_sq):
        return _core.EnvRewardTerms(position=w[0], velocity=w[1], heading=w[2], rate=w[3], cos_tilt=cos_tilt,
                                    altitude_band=band, max_distance_sq=dist_sq)

    obs, cost, rate_cost, term = _core.env_evaluate(xt, np.cos(ang), np.sin(ang), ref, prev, rate,
                                                    terms(cos_tilt, band, dist ** 2))
    o2, c2, r2, t2 = numpy_evaluate(xt, ref, prev, rate, w, cos_tilt, band, dist)
    assert np.array_equal(obs, o2, equal_nan=True)
    assert np.array_equal(cost, c2, equal_nan=True) and np.array_equal(rate_cost, r2)
    assert np.array_equal(term, t2) and term[7] and 0 < term.sum() < m
    # Without the rate: the observations alone; NaN bounds: no such termination.
    assert np.array_equal(_core.env_evaluate(xt, np.cos(ang), np.sin(ang), ref, prev, None, terms(cos_tilt, band, 1.0)),
                          obs, equal_nan=True)
    _, _, _, loose = _core.env_evaluate(xt, np.cos(ang), np.sin(ang), ref, prev, rate, terms(-2.0, math.nan, math.nan))
    assert list(np.flatnonzero(loose)) == [7]
    with pytest.raises(ValueError, match="expected 4, got 3"):
        _core.env_evaluate(xt, np.cos(ang), np.sin(ang), ref, prev[:, :3], rate, terms(cos_tilt, band, 1.0))


def test_the_fleet_settings_are_tables():
    # EnvRewardTerms and EnvFleetSettings are bound from their C++ tables: every field by
    # name with its default, an unknown or mistyped one refused by name.
    rows = _core.EnvFleetSettings.fields()
    names = [r["name"] for r in rows]
    assert names[:4] == ["u_trim", "limit", "dt", "n_steps"] and "terms" in names and all(r["doc"] for r in rows)
    s = _core.EnvFleetSettings(dt=0.01, noisy=[0, 3], noise_std=[0.1, 0.2], gusts=None)
    assert (s.dt, s.noisy, s.noise_std, s.n_steps, s.gusts.dim) == (0.01, [0, 3], [0.1, 0.2], 1, 0)
    assert "EnvFleetSettings(u_trim=" in repr(s) and "noise_block=64" in repr(s)
    t = _core.EnvRewardTerms(position=0.5)
    assert [r["name"] for r in _core.EnvRewardTerms.fields()][:4] == ["position", "velocity", "heading", "rate"]
    assert (t.position, t.velocity, t.cos_tilt) == (0.5, 1.0, -1.0) and math.isnan(t.altitude_band)
    with pytest.raises(ValueError, match="unknown setting 'dtt'; the settings are u_trim, limit, dt"):
        _core.EnvFleetSettings(dtt=0.01)
    with pytest.raises(ValueError, match=r"EnvRewardTerms.position: 'far' is of the wrong type"):
        _core.EnvRewardTerms(position="far")


@pytest.mark.parametrize("track", [0.0, 0.7])
def test_env_gusts_equal_the_numpy_formulas(track):
    turb = wind.DrydenTurbulence.low_altitude(airspeed=3.0, altitude=8.0, wind_20ft=6.0, track=track,
                                              mean=(1.0, -2.0, 0.3))
    g = GustFilter(turb, 0.02)
    assert g.dim == 5
    rng = np.random.default_rng(3)
    X, W = rng.normal(size=(33, g.dim)), rng.normal(size=(33, g.dim + 2))[:, :g.dim]  # W: a strided view
    wind_ned, nxt = g.step(X, W)
    # The numpy formulas of envs/gusts.py before the C++ kernel (the oracle).
    body = np.zeros((33, 3))
    out = np.empty_like(X)
    for axis, k, F, Lq, Cs, _ in g.axes:
        acc = Cs[0] * X[:, k]
        for j in range(1, F.shape[0]):
            acc = acc + Cs[j] * X[:, k + j]
        body[:, axis] = acc
        for i in range(F.shape[0]):
            acc = F[i, 0] * X[:, k]
            for j in range(1, F.shape[0]):
                acc = acc + F[i, j] * X[:, k + j]
            for j in range(i + 1):
                acc = acc + Lq[i, j] * W[:, k + j]
            out[:, k + i] = acc
    c, s = math.cos(turb.track), math.sin(turb.track)
    mean = np.asarray(turb.mean)
    ref = np.column_stack([(c * body[:, 0] - s * body[:, 1]) + mean[0], (s * body[:, 0] + c * body[:, 1]) + mean[1],
                           body[:, 2] + mean[2]])
    assert np.array_equal(wind_ned, ref) and np.array_equal(nxt, out)
    with pytest.raises(ValueError, match="expected 5, got 4"):
        g.step(X[:, :4], W[:, :4])


def _libm(f, a):
    """f (math.cos or math.sin: the C library's, which the fleet calls) elementwise; numpy's
    float64 cos and sin are the C library's where numpy has no vectorised ones of its own."""
    return np.array([f(v) for v in a.ravel()]).reshape(a.shape)


class FormerFleet:
    """The former numpy step of envs/fleet.py (the oracle of _core.EnvFleet): its own batch,
    the same configuration, the members idx stepped with their actions."""

    def __init__(self, cfg, n):
        from simmodheli.envs.bounds import NOISE_CLIP, observation_bounds
        self.cfg, self.n, self.clip = cfg, n, NOISE_CLIP
        heli = cfg.heli
        self.batch = _core.SimulatorBatch([heli.core] * n, np.tile(cfg.x_trim, (n, 1)), cfg.options, cfg.policy,
                                          cfg.substeps if cfg.integrator == "rk4" else 0)
        self.gust = GustFilter(cfg.gusts, cfg.dt) if cfg.gusts is not None else None
        self.n_gust = self.gust.dim if self.gust else 0
        self.noisy = np.flatnonzero(cfg.noise_std > 0)
        self.width = self.n_gust + self.noisy.size
        self.body = [heli.state_index(s) for s in ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "z")]
        self.k = np.zeros(n, dtype=np.int64)
        self.prev = np.zeros((n, 4))
        self.g = np.zeros((n, self.n_gust))
        self.block = np.zeros((n, 64, self.width))
        self.cursor = np.full(n, 64)
        self.states = np.tile(cfg.x_trim, (n, 1))
        self.u = np.tile(cfg.u_trim, (n, 1))
        self.wind = np.zeros((n, 3))
        self.obs = np.zeros((n, 20), dtype=np.float32)
        self.rngs = [None] * n
        ref = cfg.reference
        self.ref = np.column_stack([ref.position, ref.velocity, ref.heading])
        s = cfg.reward_scales
        self.terms = _core.EnvRewardTerms(position=1 / s["position"] ** 2, velocity=1 / s["velocity"] ** 2,
                                          heading=1 / s["heading"] ** 2, rate=1 / s["rate"] ** 2,
                                          cos_tilt=math.cos(cfg.max_tilt), altitude_band=float(cfg.altitude_band),
                                          max_distance_sq=float(cfg.max_distance) ** 2)
        self.high = observation_bounds(cfg)[1]

    def reset(self, i, x, rng, model):
        self.rngs[i] = rng
        self.batch.reset(i, x, 0.0, model)
        if self.gust is not None:
            self.g[i] = self.gust.initial_state(rng.standard_normal(self.n_gust))
        self.cursor[i], self.k[i], self.prev[i], self.states[i], self.wind[i] = 64, 0, 0.0, x, 0.0
        noise = rng.standard_normal(self.noisy.size) if self.noisy.size else None
        self.obs[i] = self.evaluate(np.array([i]), None if noise is None else noise[None, :])[0]

    def evaluate(self, idx, noise, rate=None):
        xt = np.ascontiguousarray(self.states[np.ix_(idx, self.body)].T)
        ang = xt[6:9]
        out = _core.env_evaluate(xt, _libm(math.cos, ang), _libm(math.sin, ang),
                                 self.ref[np.minimum(self.k[idx], self.cfg.n_steps)], self.prev[idx], rate,
                                 self.terms)
        obs_t = out if rate is None else out[0]
        rp = obs_t[6:8]
        if not (rp.max() < math.pi and rp.min() >= -math.pi):
            obs_t[6:8] = np.remainder(rp + math.pi, 2.0 * math.pi) - math.pi
        if noise is not None:
            obs_t[self.noisy] += (np.clip(noise, -self.clip, self.clip) * self.cfg.noise_std[self.noisy]).T
        obs = np.ascontiguousarray(obs_t.T, dtype=np.float32)
        if rate is None:
            return obs
        return obs, np.exp(-out[1]) - self.cfg.action_rate_weight * out[2], out[3]

    def step(self, a, idx):
        cfg = self.cfg
        a = a[idx]
        u = cfg.u_trim + a * cfg.limit
        sat = (u > cfg.limit) | (u < -cfg.limit)
        u = np.minimum(np.maximum(u, -cfg.limit), cfg.limit)
        rows = None
        if self.width:
            for i in idx[self.cursor[idx] >= 64]:
                self.block[i] = self.rngs[i].standard_normal((64, self.width))
                self.cursor[i] = 0
            rows = self.block[idx, self.cursor[idx]]
            self.cursor[idx] += 1
        wind_all = None
        if self.gust is not None:
            self.wind[idx], self.g[idx] = self.gust.step(self.g[idx], rows[:, :self.n_gust])
            wind_all = self.wind
        self.u[idx] = u
        active = np.zeros(self.n, dtype=bool)
        active[idx] = True
        previous = self.states
        self.states, failed = self.batch.step(self.u, cfg.dt, wind_all, active)
        self.k[idx] += 1
        rate = a - self.prev[idx]
        self.prev[idx] = a
        obs, reward, terminated = self.evaluate(idx, rows[:, self.n_gust:] if self.noisy.size else None, rate)
        fail = failed[idx] | ~(np.abs(obs) <= self.high).all(axis=1)
        obs[fail] = self.obs[idx[fail]]
        self.states[idx[fail]] = previous[idx[fail]]
        reward = np.where(fail, 0.0, reward)
        terminated |= fail
        self.obs[idx] = obs
        truncated = (self.k[idx] >= cfg.n_steps) & ~terminated
        return obs, reward, terminated, truncated, sat


@pytest.mark.parametrize("integrator", ["etdrk4", "rk4"])
def test_env_fleet_equals_the_former_numpy_step(integrator):
    """_core.EnvFleet (the step in one C++ call, envs/fleet.py) gives the former numpy
    step's numbers bit for bit: observations with noise, rewards, terminations,
    truncations, inputs, stops, wind and states, over episodes ended by crashes and the
    time limit, with members left out of steps and reset (randomised airframes), and
    samples refused for leaving a narrowed Box."""
    from simmodheli.envs.config import make_config
    from simmodheli.envs.fleet import Fleet
    from simmodheli.helicopter import Helicopter

    randomize = {"mass": {"dist": "normal", "std": 0.03, "relative": True}}
    cfg = make_config("hover", duration=0.5, gusts=6.0, integrator=integrator, randomize=randomize,
                      observation_noise={"u": 0.3, "phi": 0.05, "x_error": 0.2, "psi_error": 0.1})
    n = 5
    new, old = Fleet(cfg, n), FormerFleet(cfg, n)
    j = 7  # theta: a Box the pitch leaves under large actions
    new.high[j] = old.high[j] = np.float32(0.12)
    rng = np.random.default_rng(4)
    seeds = iter(range(1000))

    def reset(i):
        s = next(seeds)
        new.reset(i, np.random.default_rng(s))
        r = np.random.default_rng(s)  # the same draws: airframe, state, gusts, noise
        params = cfg.uncertainty.sample(r)
        x = cfg.x_trim.copy()
        p = np.flatnonzero(cfg.perturbation > 0)
        x[p] += cfg.perturbation[p] * r.uniform(-1.0, 1.0, p.size)
        old.reset(i, x, r, Helicopter(params, **cfg.heli.options).core)

    for i in range(n):
        reset(i)
    assert np.array_equal(new.obs, old.obs) and np.array_equal(new.states, old.states)
    ended, partial, notes = 0, 0, []
    done = np.zeros(n, dtype=bool)
    for step in range(150):
        a = rng.uniform(-1, 1, (n, 4)) * np.linspace(0.1, 1.0, n)[:, None]
        active = ~done if done.any() else None
        idx = np.arange(n) if active is None else np.flatnonzero(active)
        partial += active is not None
        reward, term, trunc, messages = new.step(a, active)
        obs, r, t, tr, sat = old.step(a, idx)
        # (the former code showed a left-out member's refused state again until its reset)
        assert np.array_equal(new.obs[idx], obs) and np.array_equal(new.states[idx], old.states[idx])
        assert np.array_equal(reward[idx], r) and np.array_equal(term[idx], t) and np.array_equal(trunc[idx], tr)
        assert np.array_equal(new.u_applied, old.u) and np.array_equal(new.saturated[idx], sat)
        assert np.array_equal(new.wind, old.wind) and np.array_equal(new.k, old.k)
        if active is not None:  # the members left out: reward 0, not ended
            assert not reward[~active].any() and not (term | trunc)[~active].any()
        notes += list((messages or {}).values())
        for i in np.flatnonzero(done):
            reset(i)
        done = term | trunc
        ended += int(done.sum())
    assert ended > n and partial > 0 and any("observation theta = " in m for m in notes)
    with pytest.raises(ValueError, match=r"action\[2\] = 1.5 of member 3 is outside the action space"):
        bad = np.zeros((n, 4))
        bad[3, 2] = 1.5
        new.step(bad, None)
    bad[3, 2] = np.nan
    inactive = np.ones(n, dtype=bool)
    inactive[3] = False
    new.step(bad, inactive)  # a member left out: its action is not read


def test_batch_linear_part_at_a_given_point_is_shared():
    """SimulatorBatch.linearize_at: the members given one model and point share one linear
    part (one Jacobian for all); at a member's own first-step point it gives that member's
    own numbers bit for bit; bad points and other methods are refused."""
    from simmodheli import Helicopter, load_preset
    from simmodheli.control import accuracy_options

    heli = Helicopter(load_preset("xtreme"))
    tp = heli.trim(speed=0.0, altitude=10.0)
    opts, _ = accuracy_options(heli, "fast")
    x0 = np.tile(tp.x, (3, 1))
    x0[1, 0] += 0.1
    x0[2, 3] -= 0.05
    u = np.tile(tp.u, (3, 1))
    u[:, 1] += 0.01

    def run(point):
        b = _core.SimulatorBatch([heli.core] * 3, x0, opts)
        for i in range(3):
            b.reset(i, x0[i])
            if point is not None:
                b.linearize_at(i, *point(i))
        for _ in range(5):
            states, failed = b.step(u, 0.02)
        assert not failed.any()
        return states, sum(b.stats(i).jac_evals for i in range(3))

    own, n_own = run(None)
    at_start, n_start = run(lambda i: (x0[i], u[i]))
    at_trim, n_trim = run(lambda i: (tp.x, tp.u))
    assert n_own == n_start == 3 and n_trim == 1
    assert np.array_equal(at_start, own)
    assert not np.array_equal(at_trim, own) and np.abs(at_trim - own).max() < 1e-3  # another L, the same flight
    b = _core.SimulatorBatch([heli.core] * 3, x0, opts)
    with pytest.raises(ValueError, match="theta1c = nan is not finite"):
        b.linearize_at(0, tp.x, [tp.u[0], math.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="expected 22, got 3"):
        b.linearize_at(0, tp.x[:3], tp.u)
    rk4 = _core.SimulatorBatch([heli.core], x0[:1], rk4_substeps=4)
    with pytest.raises(Exception, match="not an ETDRK4 batch"):
        rk4.linearize_at(0, tp.x, tp.u)
