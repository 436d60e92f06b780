"""The batch runner carries every model option of the Helicopter it is given (rotor speed,
ground, ...): a Monte Carlo case of a governed or a ground model is its single run bit for
bit, serial and on the C++ threads; open-loop runs and trims of a throttle model take and
give its fifth input."""
from __future__ import annotations

import numpy as np
import pytest

import simmodheli as smh
from simmodheli import batch, control, maneuvers, montecarlo, sweep, wind
from simmodheli.uncertainty import Uncertainty

pytest.importorskip("xarray")

T_FINAL = 0.6
UNCERTAIN = {"mass": {"dist": "normal", "std": 0.05, "relative": True}}
NOISE = {"u": 0.02, "z": 0.01}


def _maneuver():
    return maneuvers.paper_maneuver(t_level=0.1, t_climb=0.2, t_hold=0.1, t_accelerate=0.1, t_final=T_FINAL)


def _check_cases_are_single_runs(heli, lq, start=None):
    man = _maneuver()
    gust = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=5.0)
    x0, u0 = (None, None) if start is None else (start.x, start.u)
    args = dict(uncertain=UNCERTAIN, noise=NOISE, wind=gust, seed=5, accuracy="fast", progress=False, x0=x0, u0=u0)
    ref = montecarlo.closed_loop(heli, lq, man, 3, executor="serial", **args)
    assert ref.success.all(), list(ref.message.values)
    assert set(heli.state_names) <= set(ref.data_vars)
    threads = montecarlo.closed_loop(heli, lq, man, 3, executor="threads", threads=2, chunk_size=2, **args)
    assert threads.identical(ref)
    unc = Uncertainty(UNCERTAIN, heli.params)
    for i in (0, 2):
        param_seed, run_seed = montecarlo.case_seeds(ref, i)
        h = heli.replace(**unc.sample_values(np.random.default_rng(param_seed)))
        assert h.options == heli.options
        res = control.simulate_closed_loop(h, lq, man, T_FINAL, x0=x0, u0=u0, seed=run_seed, noise=NOISE, wind=gust,
                                           accuracy="fast")
        for name in heli.state_names + heli.input_names:
            assert np.array_equal(res[name], ref[name][i]), name
        assert int(ref.steps[i]) == res.stats["steps"]
    return ref


def test_governed_rotor_speed_cases_are_their_single_runs():
    heli = smh.Helicopter(rotor_speed="governed")
    lq = control.design_lq(heli, heli.trim(speed=2.0))
    ref = _check_cases_are_single_runs(heli, lq)
    assert "omega" in ref and "governor_integral" in ref
    assert float(np.ptp(ref.omega.values[0])) > 0  # the rotor speed is a state that moves


def test_ground_cases_are_their_single_runs():
    heli = smh.Helicopter(ground=True)
    start = heli.trim(speed=2.0, altitude=1.0)  # in ground effect
    lq = control.design_lq(heli, start)
    ref = _check_cases_are_single_runs(heli, lq, start)
    # The ground acts: the same flight without it starts from another collective.
    assert smh.Helicopter().trim(speed=2.0, altitude=1.0).u[0] > start.u[0]
    assert np.all(ref.z < 0)


def test_throttle_models_in_open_loop_batches_and_trims():
    heli = smh.Helicopter(rotor_speed="throttle")
    tp = heli.trim(speed=2.0)
    assert tp.u.size == 5
    masses = [8.0, 8.4]
    t_eval = np.linspace(0.0, 0.1, 3)
    out = batch.simulate(heli, tp.x, 0.1, tp.u, t_eval, parameters={"mass": masses}, threads=2)
    tb = batch.trim(heli, {"speed": 2.0}, parameters={"mass": masses}, jacobians=True)
    assert tb.u.shape == (2, 5) and tb.B.shape == (2, heli.n_states, 5)
    for k, m in enumerate(masses):
        h = heli.replace(mass=m)
        assert np.array_equal(out["x"][k], smh.simulate(h, tp.x, 0.1, tp.u, t_eval=t_eval).x)
        t = h.trim(speed=2.0)
        assert np.array_equal(tb.x[k], t.x) and np.array_equal(tb.u[k], t.u)
        assert np.array_equal(tb.B[k], h.jacobian(t.x, t.u)[1])
    ds = sweep.grid(heli, {"mass": masses}, "trim", executor="serial", speed=2.0)
    assert np.array_equal(ds.throttle.values, tb.u[:, 4]) and "omega" in ds
    # The closed loop commands the blade pitch only (no LQ design for a throttle model): refused
    # up front, as a single run is.
    lq = control.design_lq(smh.Helicopter(rotor_speed="governed"), smh.Helicopter(rotor_speed="governed").trim())
    for f in (batch.closed_loop, control.simulate_closed_loop):
        with pytest.raises(ValueError, match="other states"):
            f(heli, lq, _maneuver(), T_FINAL, x0=tp.x, u0=tp.u[:4])


def test_servo_cases_are_their_single_runs():
    """An option the batch code never names (the servos, added after it) reaches the cases
    through the model's ModelOptions and parameters."""
    heli = smh.Helicopter(servos="rc_standard")
    lq = control.design_lq(heli, heli.trim(speed=2.0))
    ref = _check_cases_are_single_runs(heli, lq)
    assert "theta0_servo" in ref and heli.n_states == 30
