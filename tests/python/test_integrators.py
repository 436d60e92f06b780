"""The integrators and their accuracy presets: the vectorised right-hand side used to time
them, and (below) the accuracy of each preset on short reference cases."""
from __future__ import annotations

import math

import numpy as np
import pytest

import simmodheli as smh
from simmodheli import control, maneuvers


def test_derivatives_columns_match_derivatives():
    heli = smh.Helicopter()
    tp = heli.trim(speed=3.0)
    rng = np.random.default_rng(0)
    X = np.asarray(tp.x)[:, None] + 0.01 * rng.standard_normal((heli.n_states, 5))
    U = np.asarray(tp.u)[:, None] + 0.01 * rng.standard_normal((4, 5))
    D = heli.core.derivatives_columns(X, U)
    for k in range(5):
        np.testing.assert_array_equal(D[:, k], heli.derivatives(X[:, k], U[:, k]))
    with pytest.raises(ValueError, match="columns of U.*expected 5, got 4"):
        heli.core.derivatives_columns(X, U[:, :4])
    with pytest.raises(ValueError, match="rows of X: expected 22, got 21"):
        heli.core.derivatives_columns(X[:21], U)


# ------------------------------------------------------------------------------------------
# The accuracy presets on short versions of bench/bench_accuracy.py's reference cases, per
# state group: the error over the group's peak excursion, against a tight run.

GROUPS = {
    "body velocity": ("u", "v", "w"), "body rates": ("p", "q", "r"), "attitude": ("phi", "theta", "psi"),
    "position": ("x", "y", "z"), "flapping": ("beta0", "beta1c", "beta1s"),
    "flapping rates": ("beta0_dot", "beta1c_dot", "beta1s_dot"), "bar": ("beta1c_flybar", "beta1s_flybar"),
    "bar rates": ("beta1c_flybar_dot", "beta1s_flybar_dot"),
}
TIGHT = dict(rtol=1e-11, atol=1e-13, on_input_change="continue", method="fehlberg_13_7_8")
#: The former "balanced" preset (CVODE BDF up to order 5): the default must do no worse.
FORMER_BALANCED = dict(rtol=1e-4, on_input_change="continue", method="bdf", max_order=5,
                       stability_limit_detection=False)


def relative_errors(names, x, ref, u=None, u_ref=None):
    out = {}
    for g, states in GROUPS.items():
        idx = [names.index(s) for s in states]
        peak = np.max(np.abs(ref[idx] - ref[idx, :1]))
        out[g] = np.max(np.abs(x[idx] - ref[idx])) / peak
    if u is not None:
        out["commands"] = np.max(np.abs(u - u_ref)) / np.max(np.abs(u_ref - u_ref[:, :1]))
    return out


@pytest.fixture(scope="module")
def heli():
    return smh.Helicopter()


@pytest.fixture(scope="module")
def doublet(heli):
    """bench/bench_accuracy.py's doublet: open loop from the hover trim, theta1c +0.5 deg
    over [0.5, 1.0) s, -0.5 deg over [1.0, 1.5) s, 50 Hz zero-order hold, 3 s (about 0.1 s
    of CPU per preset); run(**simulator kwargs) -> states (n, 151)."""
    tp = heli.trim(speed=0.0)
    U = np.repeat(np.asarray(tp.u)[:, None], 150, axis=1)
    k = np.arange(150)
    U[1] += math.radians(0.5) * (((k >= 25) & (k < 50)).astype(float) - ((k >= 50) & (k < 75)).astype(float))

    def run(**kw):
        sim = smh.Simulator(heli, tp.x, max_steps=10 ** 6, **kw)
        X = [np.asarray(tp.x)]
        for j in range(150):
            X.append(sim.step(U[:, j], 0.02 * (j + 1) - sim.t))
        return np.array(X).T

    return run


def test_presets_on_the_doublet(heli, doublet):
    names = list(heli.state_names)
    ref = doublet(**TIGHT)
    former = relative_errors(names, doublet(atol=control.closed_loop_atol(names, 0.1), **FORMER_BALANCED), ref)
    fast = relative_errors(names, doublet(accuracy="fast"), ref)
    balanced = relative_errors(names, doublet(accuracy="balanced"), ref)
    accurate = relative_errors(names, doublet(accuracy="accurate"), ref)
    for g in GROUPS:
        assert fast[g] < 0.25, (g, fast[g])
        assert balanced[g] <= former[g], (g, balanced[g], former[g])
        assert accurate[g] < 1e-6, (g, accurate[g])


def test_presets_on_the_start_of_the_paper_manoeuvre(heli):
    """The first 3 s (level flight, then the climb ramp) of the paper's closed loop."""
    tp = heli.trim(speed=2.0)
    ctl = control.design_lq(heli, tp)
    man = maneuvers.paper_maneuver()
    names = list(heli.state_names)

    def run(**kw):
        r = control.simulate_closed_loop(heli, ctl, man, 3.0, x0=tp.x, u0=tp.u, **kw)
        assert r.success, r.message
        return r

    ref = run(**TIGHT)
    former = run(atol=control.closed_loop_atol(names, 0.1), **FORMER_BALANCED)
    balanced = run(accuracy="balanced")
    accurate = run(accuracy="accurate")
    e_former = relative_errors(names, former.x, ref.x, former.u, ref.u)
    e_balanced = relative_errors(names, balanced.x, ref.x, balanced.u, ref.u)
    e_accurate = relative_errors(names, accurate.x, ref.x, accurate.u, ref.u)
    for g in e_former:
        assert e_balanced[g] <= e_former[g], (g, e_balanced[g], e_former[g])
        assert e_accurate[g] < 1e-6, (g, e_accurate[g])
    assert balanced.stats["jac_evals"] == 0  # explicit: no Jacobian, no linear algebra
    fast = run(accuracy="fast")  # the fixed-step RK4: 5 steps a sample, no Jacobian
    assert fast.stats["jac_evals"] == 0 and fast.stats["steps"] == 5 * 150


def test_method_options_reach_the_integrator(heli):
    tp = heli.trim(speed=0.0)
    for method in smh.ERK_TABLES + ("bdf", "adams"):
        r = smh.simulate(heli, tp.x, 0.05, tp.u, rtol=1e-6, atol=1e-8, method=method)
        assert r.success and np.allclose(r.x[:, -1], tp.x, atol=1e-6), method
        assert (r.njev == 0) == (method != "bdf"), method
    r = smh.simulate(heli, tp.x, 0.2, tp.u, method="bdf", max_order=2)
    assert r.stats["steps"] > 0
    with pytest.raises(ValueError, match="method = 'rk45'"):
        smh.simulate(heli, tp.x, 0.1, tp.u, method="rk45")
    with pytest.raises(ValueError, match="stability_limit_detection"):
        smh.simulate(heli, tp.x, 0.1, tp.u, method="adams", stability_limit_detection=True)
    with pytest.raises(ValueError, match="max_order = 7"):
        smh.Simulator(heli, tp.x, method="bdf", max_order=7)
    with pytest.raises(ValueError, match="accuracy = 'quick'"):
        smh.Simulator(heli, tp.x, accuracy="quick")
    opts, policy = control.accuracy_options(heli, "balanced")
    assert opts.method == "erk" and opts.erk_table == "ark436l2sa_erk_6_3_4"
    assert set(control.ACCURACY_PRESETS) == {"fast", "balanced", "accurate"}


# ------------------------------------------------------------------------------------------
# The fixed-step classical Runge-Kutta method ("rk4") and the "fast" preset built on it.

def test_rk4_takes_equal_fixed_steps_and_needs_its_step(heli):
    tp = heli.trim(speed=0.0)
    r = smh.simulate(heli, tp.x, 0.1, tp.u, method="rk4", max_step=0.004)
    assert r.success and r.njev == 0
    assert r.stats["steps"] == 25 and r.stats["rhs_evals"] == 100
    np.testing.assert_allclose(np.diff(r.t), 0.004, rtol=1e-12)  # every step an output (t_eval None)
    np.testing.assert_allclose(r.x[:, -1], tp.x, atol=1e-6)
    # The same run with outputs every 10 ms: 3 equal steps of 3.33 ms in each.
    r2 = smh.simulate(heli, tp.x, 0.1, tp.u, t_eval=np.linspace(0.0, 0.1, 11), method="rk4", max_step=0.004)
    assert r2.stats["steps"] == 30
    with pytest.raises(ValueError, match="max_step = 0 is invalid: is the fixed-step rk4's step bound"):
        smh.simulate(heli, tp.x, 0.1, tp.u, method="rk4")


def test_fast_costs_the_same_in_gusts_and_under_sensor_noise(heli):
    """The issue's target: a gusty run at most 2x the calm one at the same preset. With the
    fixed-step RK4 the evaluations are the same whatever excites the rotor: 5 steps of 4
    evaluations a sample."""
    from simmodheli import wind

    tp = heli.trim(speed=2.0)
    ctl = control.design_lq(heli, tp)
    man = maneuvers.paper_maneuver()
    gusts = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=5.0)

    def run(**kw):
        r = control.simulate_closed_loop(heli, ctl, man, 2.0, x0=tp.x, u0=tp.u, accuracy="fast", seed=1, **kw)
        assert r.success, r.message
        return r

    calm = run()
    gusty = run(wind=gusts, noise={"u": 0.02, "w": 0.02, "q": 0.01, "theta": 0.002, "z": 0.02})
    assert calm.stats["rhs_evals"] == gusty.stats["rhs_evals"] == 4 * 5 * 100
    assert np.max(np.abs(gusty.x - calm.x)) > 1e-3  # the gusts and the noise did act


@pytest.mark.parametrize("preset", ["xtreme", "xcell60"])
def test_the_fast_step_keeps_every_mode_inside_rk4s_stability_region(preset):
    """The fast step (0.7 / Omega, the equal division of a 20 ms sample) against the linear
    model's spectrum at hover and at 10 m/s, with the paper's options and with servos and a
    governed rotor speed: RK4's stability function |R(h lambda)| <= 1 for every decaying
    mode, and the fastest mode at h |lambda| < 1.6 (RK4's imaginary-axis interval is 2.83)."""
    for options in ({}, {"servos": "rc_standard", "rotor_speed": "governed"}):
        heli = smh.Helicopter(smh.load_preset(preset), **options)
        opts, _ = control.accuracy_options(heli, "fast")
        assert opts.method == "rk4"
        h = 0.02 / math.ceil(0.02 / opts.max_step)
        assert math.isclose(h, 0.004)  # 5 steps a sample on both presets
        for speed in (0.0, 10.0):
            lam = heli.linearize(heli.trim(speed=speed)).eigenvalues()
            z = h * lam
            growth = np.abs(1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24)
            decaying = lam.real < 0
            assert np.all(growth[decaying] <= 1.0), (preset, options, speed, lam[decaying][growth[decaying] > 1])
            assert np.max(np.abs(z)) < 1.6, (preset, options, speed, np.max(np.abs(lam)))


def test_the_fast_step_follows_a_fast_servo():
    """With servos the fast step is also at most 1.4 / omega_n of the fastest servo, so a
    stiff servo stays inside RK4's stability region too (rc_standard's 10 Hz does not
    shorten the rotor's step)."""
    from simmodheli.servos import ServoModel

    standard = smh.Helicopter(servos="rc_standard")
    assert control.accuracy_options(standard, "fast")[0].max_step == pytest.approx(0.7 / standard.params["mr_omega"])
    stiff = ServoModel(natural_frequency=1200.0, damping=0.3, rate_limit=20.0)
    heli = smh.Helicopter(servos=stiff)
    opts, _ = control.accuracy_options(heli, "fast")
    assert opts.max_step == pytest.approx(1.4 / 1200.0)
    h = 0.02 / math.ceil(0.02 / opts.max_step)
    lam = heli.linearize(heli.trim(speed=0.0)).eigenvalues()
    z = h * lam
    growth = np.abs(1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24)
    assert np.all(growth[lam.real < 0] <= 1.0)
    # At the rotor's step alone (5 a sample) the servo's poles would be outside it.
    z5 = 0.004 * lam
    assert np.any(np.abs(1 + z5 + z5 ** 2 / 2 + z5 ** 3 / 6 + z5 ** 4 / 24)[lam.real < 0] > 1.0)
