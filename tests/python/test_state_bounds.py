"""Issue 13, states: every state is finite and inside a documented physical bound (body
speeds, body rates, rotor angles, flapping and bar rates, rotor speed), refused by index,
name and value before the integrator starts (simulate, Simulator, the closed loop, trim
guesses), and inside the right-hand side a recoverable failure whose SolverError names
the state."""
import dataclasses
import re
import time

import numpy as np
import pytest

import simmodheli as s
from simmodheli import control, maneuvers


@pytest.fixture(scope="module")
def case():
    h = s.Helicopter(s.load_preset("xtreme"))
    return h, h.trim(speed=2.0)


def test_the_bounds_are_physical_and_documented(case):
    h, tp = case
    lo, hi = h.state_bounds
    om = h.params["mr_omega"]
    bound = dict(zip(h.state_names, hi))
    assert bound["u"] == bound["w"] == 340.0 and lo[0] == -340.0
    assert bound["p"] == bound["r"] == pytest.approx(om)
    assert bound["beta0"] == bound["beta1s_flybar"] == 1.0
    assert bound["beta0_dot"] == bound["beta1c_flybar_dot"] == pytest.approx(10 * om)
    assert np.isinf(bound["x"]) and np.isinf(bound["psi"])
    assert np.all((lo < tp.x) & (tp.x < hi))  # a trim is well inside
    gov = h.with_options(rotor_speed="governed")
    lo, hi = gov.state_bounds
    k = gov.state_index("omega")
    assert 0.0 < lo[k] < 1e-300 and hi[k] == pytest.approx(3 * om)
    assert np.isinf(hi[gov.state_index("governor_integral")])


@pytest.mark.parametrize("name, value, text", [
    ("u", 400.0, r"400 m/s is beyond the bound \|speed\| <= 340 m/s of the body velocities"),
    ("q", -1e4, r"-10000 rad/s is beyond the bound \|rate\| <= 161 rad/s of the body rates"),
    ("beta1s_dot", 1e300, r"1e\+300 rad/s is beyond the bound \|rate\| <= 1610 rad/s of the flapping and bar rates"),
    ("beta1c_flybar_dot", -2000.0, r"-2000 rad/s is beyond the bound \|rate\| <= 1610 rad/s"),
])
def test_an_initial_state_beyond_its_bound_is_refused_before_the_integrator_starts(case, name, value, text):
    h, tp = case
    i = h.state_index(name)
    x = tp.x.copy()
    x[i] = value
    head = rf"x0\[{i}\] \({name}\) = {text}"
    with pytest.raises(ValueError, match=rf"^simulate: {head}"):
        s.simulate(h, x, 0.1, tp.u)
    with pytest.raises(ValueError, match=rf"^simulate: {head}"):
        s.simulate(h, x, 0.1, lambda t, y: tp.u)
    with pytest.raises(ValueError, match=rf"^Simulator: {head}"):
        s.Simulator(h, x)
    with pytest.raises(ValueError, match=rf"state {name} = {text}"):
        h.derivatives(x, tp.u)


def test_closed_loop_and_trim_guess_are_checked_by_name(case):
    h, tp = case
    x = tp.x.copy()
    x[h.state_index("p")] = 500.0
    ctl = control.design_lq(h, tp)
    with pytest.raises(ValueError, match=r"simulate_closed_loop: x0\[3\] \(p\) = 500 rad/s is beyond the bound"):
        control.simulate_closed_loop(h, ctl, maneuvers.paper_maneuver(), 1.0, x0=x, u0=tp.u)
    bad = dataclasses.replace(tp, x=x)
    with pytest.raises(ValueError, match=r"trim: guess.x\[3\] \(p\) = 500 rad/s is beyond the bound"):
        h.trim(speed=2.0, guess=bad)


def test_rotor_speed_bounds(case):
    h, _ = case
    gov = h.with_options(rotor_speed="governed")
    tp = gov.trim(speed=2.0)
    k = gov.state_index("omega")
    for value, shown in ((0.0, "0"), (-10.0, "-10"), (600.0, "600")):
        x = tp.x.copy()
        x[k] = value
        with pytest.raises(ValueError, match=rf"x0\[{k}\] \(omega\) = {shown} rad/s is outside the bound "
                                             r"0 < omega <= 483 rad/s of the rotor speed"):
            s.simulate(gov, x, 0.1, tp.u)


def test_a_state_the_solution_leaves_the_bounds_by_is_a_solver_error_naming_it(case):
    h, tp = case
    x = tp.x.copy()
    x[h.state_index("beta1s_dot")] = 1600.0  # inside its bound; beta1s leaves 1 rad within ~1 ms
    for method in ("bdf", "ark436l2sa_erk_6_3_4"):
        for t_eval in (None, np.linspace(0.0, 0.1, 11)):
            t0 = time.perf_counter()
            with pytest.raises(s.SolverError) as e:
                s.simulate(h, x, 0.1, tp.u, t_eval=t_eval, method=method)
            # at once (it used to creep toward the bound until max_steps: 100000 steps, 13 s)
            assert time.perf_counter() - t0 < 2.0, method
            assert re.search(r"state beta\w+ = \S+ rad(/s)? is beyond the bound", str(e.value)), (method, str(e.value))
            assert e.value.t < 0.001, (method, e.value.t)
