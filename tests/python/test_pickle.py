"""Pickling round trips: the models, designs, manoeuvres and results go to worker
processes (concurrent.futures, Dask) and come back equal, and the unpickled objects work
the same as the originals."""
from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import simmodheli as smh
from simmodheli import _core, control, maneuvers


def roundtrip(obj):
    return pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


@pytest.fixture(scope="module")
def design():
    heli = smh.Helicopter()
    tp = heli.trim(speed=2.0)
    return heli, tp, control.design_lq(heli, tp)


def test_parameters_and_helicopter(design):
    heli, _, _ = design
    p = smh.load_preset("xtreme").replace(mass=9.0)
    q = roundtrip(p)
    assert q == p and q.notes == p.notes and q.sources == p.sources
    for h in (heli, heli.with_options(flapping="quasi_steady", flybar="none"), smh.Helicopter(p, flybar="first_order"),
              heli.with_options(rotor_speed="governed", ground=True), heli.with_options(rotor_speed="throttle")):
        g = roundtrip(h)
        assert g == h and hash(g) == hash(h) and g is not h
        assert g.options == h.options and (g.state_names, g.input_names) == (h.state_names, h.input_names)
        assert g.core.ground == h.ground  # the compiled model rebuilt with every option
        x = h.state(z=-0.3, u=2.0, **({"omega": h.params.mr_omega} if "omega" in h.state_names else {}))
        u = np.append(np.radians([5.0, 0.2, -0.3, 3.0]), [0.5] * (h.n_inputs - 4))
        assert np.array_equal(g.derivatives(x, u), h.derivatives(x, u))
        core = roundtrip(h.core)  # the bound model alone, too
        assert (core.state_names, core.ground) == (list(h.state_names), h.ground)
        assert np.array_equal(core.derivatives(x, u), h.derivatives(x, u))
    assert heli != heli.replace(mass=9.0) and heli != heli.with_options(flybar="none")
    assert copy.deepcopy(heli) == heli


def test_core_objects():
    core = smh.load_preset("xtreme").to_core()
    assert roundtrip(core) == core
    model = _core.HelicopterModel(core, _core.FlappingModel.quasi_steady, _core.FlybarModel.first_order)
    m2 = roundtrip(model)
    assert m2.n_states == model.n_states == 14 and m2.state_names == model.state_names
    x, u = np.zeros(14), np.full(4, 0.05)
    x[11] = -10.0
    assert np.array_equal(m2.derivatives(x, u), model.derivatives(x, u))


def test_trim_point_and_linear_model(design):
    heli, tp, _ = design
    tq = roundtrip(tp)
    assert tq == tp and tq.heli == heli and np.array_equal(tq.x, tp.x)
    assert tq != heli.trim(speed=3.0)
    lm = heli.linearize(tp)
    lq = roundtrip(lm)
    assert lq == lm
    assert lq.modes() == lm.modes()
    err = roundtrip(smh.TrimError("no convergence", {"speed": 1.0}, tp.x, tp.u, {"du/dt": 1e-3}))
    assert isinstance(err, smh.TrimError) and err.reason == "no convergence" and err.residuals == {"du/dt": 1e-3}


def test_controllers(design):
    heli, tp, lq = design
    lq2 = roundtrip(lq)
    assert lq2 == lq
    assert lq2.crossovers == lq.crossovers and np.array_equal(lq2.eigenvalues, lq.eigenvalues)
    sched = control.design_scheduled(heli, [0.0, 4.0])
    s2 = roundtrip(sched)
    assert s2 == sched and s2 != control.design_scheduled(heli, [0.0, 5.0])
    # The C++ controller pickles as its design (it is reset before a run).
    core = sched.to_core("measured")
    c2 = roundtrip(core)
    assert c2.schedule_on == core.schedule_on and c2.feedback_states == core.feedback_states
    assert all(np.array_equal(a.Kx, b.Kx) and np.array_equal(a.Ki, b.Ki) and a.speed == b.speed
               for a, b in zip(c2.schedule, core.schedule))
    x = np.array(tp.x)
    for c in (core, c2):
        c.reset(x, tp.u)
    r = np.array([x[11] - 0.5, 0.0, 2.2, 0.0])
    assert np.array_equal(c2.update(x, r), core.update(x, r))


@pytest.mark.parametrize("make", [maneuvers.paper_maneuver, maneuvers.speed_sweep, maneuvers.coordinated_turn])
def test_maneuvers(make):
    man = make()
    m2 = roundtrip(man)
    assert m2 == man
    t = np.linspace(0.0, man.t_final, 301)
    assert np.array_equal(m2(t, -3.0, 0.4), man(t, -3.0, 0.4))


def test_maneuvers_keep_their_references():
    """The picklable signals give the same references as the closed forms they replace."""
    t = np.linspace(0.0, 20.0, 1001)
    sweep = maneuvers.speed_sweep(top_speed=6.0, acceleration=1.5, t_hold=2.0, t_start=0.5)
    t2, t4 = 0.5 + 4.0, 0.5 + 4.0 + 2.0 + 4.0
    expected = maneuvers.ramp(t, 0.5, t2, 0.0, 6.0) - maneuvers.ramp(t, t2 + 2.0, t4, 0.0, 6.0)
    assert np.array_equal(sweep(t)[2], expected)
    turn = maneuvers.coordinated_turn(speed=4.0, turn_rate=0.3, t_turn=8.0, t_start=1.0, t_ramp=2.0)
    rate = 0.3 * (maneuvers.ramp(t, 1.0, 3.0, 0.0, 1.0) - maneuvers.ramp(t, 7.0, 9.0, 0.0, 1.0))
    psi = turn(t)[1]
    # The heading is the integral of the rate (trapezoidal rule, exact to O(dt^2)).
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(t))])
    assert np.max(np.abs(psi - integral)) < 1e-3 and np.all(turn(t)[2] == 4.0)


def test_results(design):
    heli, tp, lq = design
    res = smh.simulate(heli, tp.x, 0.2, tp.u, t_eval=np.linspace(0.0, 0.2, 11))
    assert roundtrip(res) == res
    cl = control.simulate_closed_loop(heli, lq, maneuvers.paper_maneuver(), 1.0, noise={"u": 0.01}, seed=3)
    cl2 = roundtrip(cl)
    assert cl2 == cl and isinstance(cl2, control.ClosedLoopResult)
    assert np.array_equal(cl2.u, cl.u) and np.array_equal(cl2["saturated"], cl["saturated"])
    other = control.simulate_closed_loop(heli, lq, maneuvers.paper_maneuver(), 1.0, noise={"u": 0.01}, seed=4)
    assert other != cl


def test_the_unpickled_design_flies_the_same(design):
    heli, tp, lq = design
    man = maneuvers.paper_maneuver()
    args = dict(accuracy="fast", seed=7, noise={"u": 0.02, "psi": 0.002})
    a = control.simulate_closed_loop(heli, lq, man, 3.0, **args)
    h2, lq2, man2 = roundtrip((heli, lq, man))
    b = control.simulate_closed_loop(h2, lq2, man2, 3.0, **args)
    assert a == b
