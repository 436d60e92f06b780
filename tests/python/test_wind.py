"""Dryden turbulence: the C++ generator behind wind.DrydenTurbulence (and the environments'
gust filters) agrees with an independent numpy discretisation, the samples are the C++
filter of the caller's normals, and the closed loop sees the wind continuous in time."""
from __future__ import annotations

import numpy as np
import pytest

from simmodheli import wind


# An independent numpy discretisation of the forming filters, the oracle of the C++ one.
def _filter(L: float, V: float, order: int):
    tau = L / V
    if order == 1:
        return np.array([[-1.0 / tau]]), np.array([[1.0 / tau]]), np.array([[1.0]])
    # (1 + sqrt3 tau s) / (1 + tau s)^2 in controllable form
    return (np.array([[0.0, 1.0], [-1.0 / tau ** 2, -2.0 / tau]]), np.array([[0.0], [1.0 / tau ** 2]]),
            np.array([[1.0, np.sqrt(3.0) * tau]]))


def _discrete(A, B, C, T):
    """Exact discretisation for unit-intensity white noise (Van Loan): x+ = F x + w,
    cov(w) = Qd, C scaled to a unit stationary output variance, P the stationary covariance."""
    import scipy.linalg

    n = A.shape[0]
    M = np.block([[-A, B @ B.T], [np.zeros((n, n)), A.T]]) * T
    E = scipy.linalg.expm(M)
    F = E[n:, n:].T
    Qd = F @ E[:n, n:]
    Qd = 0.5 * (Qd + Qd.T)
    P = scipy.linalg.solve_discrete_lyapunov(F, Qd)
    return F, Qd, C / np.sqrt((C @ P @ C.T).item()), P


def test_cpp_discretisation_equals_numpy():
    gust = wind.DrydenTurbulence(airspeed=3.0, sigma=(1.0, 0.8, 0.5), length=(70.0, 70.0, 12.0))
    core = gust.to_core(0.02)
    for axis, order in ((0, 1), (1, 2), (2, 2)):
        F, Qd, C, P = _discrete(*_filter(gust.length[axis], gust.airspeed, order), 0.02)
        a = core.axis(axis)
        assert a["order"] == order
        np.testing.assert_allclose(a["F"], F, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(a["L"] @ a["L"].T, Qd, rtol=1e-9, atol=1e-12 * np.abs(Qd).max())
        np.testing.assert_allclose(a["P0"] @ a["P0"].T, P, rtol=1e-9, atol=1e-12 * np.abs(P).max())
        np.testing.assert_allclose(np.ravel(a["C"]), np.ravel(C), rtol=1e-9)
    with pytest.raises(ValueError, match="axis: i = 3"):
        core.axis(3)


def test_sample_filters_the_callers_normals():
    gust = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=5.0, mean=(1.0, 0.0, 0.0))
    t = np.arange(50) * 0.02
    w = gust.sample(t, np.random.default_rng(3))
    rng = np.random.default_rng(3)
    core = gust.to_core(0.02)
    initial = rng.standard_normal(core.n_normals)
    expected = core.filter(initial, rng.standard_normal((core.n_normals, 49)))
    np.testing.assert_array_equal(w, expected)
    assert w.shape == (3, 50)
    with pytest.raises(ValueError, match="altitude = 1"):
        wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=1.0)


def test_sampler_draws_what_sample_draws():
    """A sampler prepared once for many runs (a Monte Carlo chunk) draws from each run's
    generator exactly what sample() draws, and checks the times when it is made."""
    gust = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=5.0)
    t = np.arange(40) * 0.02
    draw = gust.sampler(t)
    for seed in (1, 2, 1):
        rng_a, rng_b = np.random.default_rng(seed), np.random.default_rng(seed)
        np.testing.assert_array_equal(draw(rng_a), gust.sample(t, rng_b))
        assert rng_a.standard_normal() == rng_b.standard_normal()  # the same number of draws
    assert gust.sampler(t[:0])(np.random.default_rng(0)).shape == (3, 0)
    with pytest.raises(ValueError, match="uniformly spaced"):
        gust.sampler(np.array([0.0, 0.02, 0.05]))


@pytest.fixture(scope="module")
def loop():
    import simmodheli as smh
    from simmodheli import control, maneuvers

    heli = smh.Helicopter()
    tp = heli.trim(speed=2.0)
    return heli, tp, control.design_lq(heli, tp), maneuvers.paper_maneuver()


def test_closed_loop_wind_is_continuous_between_samples(loop):
    """The closed loop samples the turbulence at every sample time and the end time and
    interpolates linearly (the default); "hold" holds the samples of the sample times."""
    from simmodheli import control

    heli, tp, design, man = loop
    gust = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=5.0)
    kw = dict(x0=tp.x, u0=tp.u, wind=gust, seed=5, accuracy="fast")
    lin = control.simulate_closed_loop(heli, design, man, 1.0, **kw)
    hold = control.simulate_closed_loop(heli, design, man, 1.0, wind_interpolation="hold", **kw)
    assert lin.success and hold.success
    t = np.arange(51) * 0.02
    np.testing.assert_array_equal(lin["wind"], gust.sample(t, np.random.default_rng(5)))  # the same stream
    # "hold": the samples of the sample times, aligned with the result's samples (the wind
    # held over the last interval is the end time's too)
    np.testing.assert_array_equal(hold["wind"][:, :-1], gust.sample(t[:-1], np.random.default_rng(5)))
    np.testing.assert_array_equal(hold["wind"][:, -1], hold["wind"][:, -2])
    assert 1e-6 < np.abs(lin.x - hold.x).max() < 1e-1  # the same gusts, seen differently
    # A steady wind is the same either way, bit for bit.
    steady = dict(x0=tp.x, u0=tp.u, wind=[1.0, -0.5, 0.2], accuracy="fast")
    a = control.simulate_closed_loop(heli, design, man, 0.4, **steady)
    b = control.simulate_closed_loop(heli, design, man, 0.4, wind_interpolation="hold", **steady)
    np.testing.assert_array_equal(a.x, b.x)
    with pytest.raises(ValueError, match="wind_interpolation = 'cubic'"):
        control.simulate_closed_loop(heli, design, man, 0.4, wind_interpolation="cubic", **steady)


def test_smooth_interpolations_see_the_same_samples(loop):
    """"hermite" (C1) and "spline" (C2) interpolate the same samples of the exact
    discretisation as "linear" (so the turbulence statistics are unchanged); a steady wind
    is the same under every interpolation, bit for bit; the batch runner follows."""
    from simmodheli import batch, control

    heli, tp, design, man = loop
    gust = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=5.0)
    kw = dict(x0=tp.x, u0=tp.u, wind=gust, seed=5, accuracy="fast")
    runs = {w: control.simulate_closed_loop(heli, design, man, 0.6, wind_interpolation=w, **kw)
            for w in ("linear", "hermite", "spline")}
    t = np.arange(31) * 0.02
    for w, r in runs.items():
        assert r.success, w
        np.testing.assert_array_equal(r["wind"], gust.sample(t, np.random.default_rng(5)))
    assert 1e-9 < np.abs(runs["spline"].x - runs["linear"].x).max() < 1e-2
    assert 1e-9 < np.abs(runs["spline"].x - runs["hermite"].x).max() < 1e-2
    steady = dict(x0=tp.x, u0=tp.u, wind=[1.0, -0.5, 0.2], accuracy="fast")
    a = control.simulate_closed_loop(heli, design, man, 0.4, wind_interpolation="hold", **steady)
    for w in ("linear", "hermite", "spline"):
        np.testing.assert_array_equal(a.x, control.simulate_closed_loop(heli, design, man, 0.4,
                                                                        wind_interpolation=w, **steady).x)
    # A batch case is the serial run bit for bit.
    w = runs["spline"]["wind"]
    b = batch.closed_loop(heli, design, man, 0.6, n=2, x0=tp.x, u0=tp.u, wind=np.stack([w, w]), accuracy="fast",
                          wind_interpolation="spline")
    np.testing.assert_array_equal(np.asarray(b.x)[1], runs["spline"].x)


def test_simulator_follows_a_wind_ramp(loop):
    """Simulator.set_wind(w, rate): the wind at the end of a step is w + rate dt, and the
    run lies between holding the start and the end value."""
    import simmodheli as smh

    heli, tp, _, _ = loop
    runs = {}
    for name, (w, rate) in {"ramp": ([0.0, 0.0, 0.0], [50.0, 0.0, 0.0]), "start": ([0.0, 0.0, 0.0], None),
                            "end": ([1.0, 0.0, 0.0], None)}.items():
        sim = smh.Simulator(heli, tp.x, accuracy="balanced")
        sim.set_wind(w, rate)
        runs[name] = sim.step(tp.u, 0.02)
        if name == "ramp":
            np.testing.assert_allclose(sim._sim.wind, [1.0, 0.0, 0.0], atol=1e-12)
    u = heli.state_index("u")
    lo, hi = sorted((runs["start"][u], runs["end"][u]))
    assert lo < runs["ramp"][u] < hi
    with pytest.raises(ValueError, match="rate"):
        smh.Simulator(heli, tp.x).set_wind([0.0, 0.0, 0.0], [1.0, 2.0])
