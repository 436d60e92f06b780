"""Issue 13, library: each reproducer of the issue, now a clear refusal that names the
argument and the value (or, for a solver failure, where it failed)."""
import warnings

import numpy as np
import pytest

import simmodheli as s
from simmodheli import control, maneuvers
from simmodheli.trim import TrimLimitWarning


@pytest.fixture(scope="module")
def h():
    return s.Helicopter()


@pytest.fixture(scope="module")
def tp(h):
    return h.trim(speed=2.0)


U0 = np.radians([5, 0, 0.5, 3])


def test_input_beyond_the_pitch_bound_is_named(h, tp):
    with pytest.raises(ValueError, match=r"input theta0 = 1e\+300 rad is beyond the bound"):
        h.derivatives(tp.x, [1e300, 0, 0, 0])
    with pytest.raises(ValueError, match=r"input theta0t = -2 rad is beyond the bound"):
        s.simulate(h, tp.x, 0.1, [0, 0, 0, -2.0])


@pytest.mark.parametrize("bad,needle", [
    ("abc", r"state = 'abc' is not an array of real numbers"),
    (None, r"state = None is not an array of real numbers"),
    ([[1, 2], [3]], r"state = .* is not an array of real numbers"),
])
def test_states_that_are_not_numbers(h, bad, needle):
    with pytest.raises(ValueError, match=needle):
        h.derivatives(bad, U0)


def test_complex_arrays_are_refused_not_cast(h, tp):
    with pytest.raises(ValueError, match="input: complex values are not accepted"):
        h.derivatives(tp.x, U0 + 0j)
    with pytest.raises(ValueError, match="state: complex values are not accepted"):
        s.simulate(h, tp.x.astype(complex), 0.1, tp.u)


@pytest.mark.parametrize("kw,needle", [
    (dict(t_final=None), r"t_final = None is not a real number"),
    (dict(t_final="1"), r"t_final = '1' is not a real number"),
    (dict(t_final=1.0, max_steps=1.5), r"max_steps = 1.5 is not an integer"),
    (dict(t_final=1.0, max_steps=0), r"max_steps = 0 must be >= 1"),
    (dict(t_final=1.0, rtol=-1e-6), r"rtol = -1e-06 must be positive"),
    (dict(t_final=1.0, rtol="tight"), r"rtol = 'tight' is not a real number"),
    (dict(t_final=1.0, atol=[1e-8] * 3), r"atol size: expected 22, got 3|atol_vector size"),
    (dict(t_final=1.0, max_step=np.nan), r"max_step = nan must be finite"),
])
def test_simulate_arguments_named(h, tp, kw, needle):
    t_final = kw.pop("t_final")
    with pytest.raises(ValueError, match=needle):
        s.simulate(h, tp.x, t_final, tp.u, **kw)


def test_closed_loop_arguments_named(h, tp):
    lq = control.design_lq(h, tp)
    man = maneuvers.paper_maneuver()
    with pytest.raises(ValueError, match=r"t_final = '12' is not a real number"):
        control.simulate_closed_loop(h, lq, man, "12")
    with pytest.raises(ValueError, match=r"references: u_c = nan at t = 0 s \(sample 0\) is not finite"):
        control.simulate_closed_loop(h, lq, lambda t: np.vstack([0 * t, 0 * t, np.nan + 0 * t, 0 * t]), 1.0)


def test_linearize_and_modes_arguments(h, tp):
    with pytest.raises(ValueError, match=r"trim_point = None is not a TrimPoint"):
        h.linearize(None)
    with pytest.raises(ValueError, match=r"drop: no state named 'speed'"):
        h.linearize(tp, drop=("speed",))
    with pytest.raises(ValueError, match="leaves no state"):
        h.linearize(tp, drop=h.state_names)
    lm = h.linearize(tp)
    lm.A[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"modes: A\[v, w\] = nan is not finite"):
        lm.modes()
    with pytest.raises(ValueError, match=r"select: no state named 'speed'"):
        h.linearize(tp).select(["u", "speed"])


def test_absurd_trim_refused_naming_the_input_and_its_limit(h):
    with pytest.raises(s.TrimError, match=r"theta1s = -?\d+(\.\d+)? deg is beyond its actuator limit \+-8 deg "
                                          r"\(limit_theta1s = 0\.1396 rad\)") as e:
        h.trim(speed=5, turn_rate=10)
    assert "allow_beyond_limits=True" in str(e.value)
    with pytest.warns(TrimLimitWarning, match="theta1s"):
        p = h.trim(speed=5, turn_rate=10, allow_beyond_limits=True)
    assert abs(p["theta1s"]) > h.params.limit_theta1s
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        h.trim(speed=5.0)  # inside the limits: no warning


def test_a_failed_run_returns_only_what_was_computed_and_the_true_time(h, tp):
    def law(t, x):
        if t > 0.343:
            raise RuntimeError("law failed")
        return tp.u

    t_eval = np.linspace(0, 1, 11)
    r = s.simulate(h, tp.x, 1.0, law, t_eval=t_eval, raise_on_failure=False, max_step=0.01)
    assert not r.success
    np.testing.assert_array_equal(r.t, t_eval[:4])  # 0 .. 0.3: computed; 0.4 never reached
    good = s.simulate(h, tp.x, t_eval[3], tp.u, t_eval=t_eval[:4], max_step=0.01)
    np.testing.assert_allclose(r.x, good.x, rtol=1e-5, atol=1e-6)
    with pytest.raises(s.SolverError) as e:
        s.simulate(h, tp.x, 1.0, law, t_eval=t_eval, max_step=0.01)
    # the time the law was called at (CVODE's last good step is before it)
    assert 0.343 < e.value.t <= 0.343 + 0.0101, e.value.t
    assert "law failed" in str(e.value) and f"at t = {e.value.t:.10g}" in str(e.value)


def test_simulator_rolls_back_to_the_start_of_a_failed_step(h, tp):
    sim = s.Simulator(h, tp.x, max_steps=40)
    sim.step(tp.u, 0.02)
    t0, x0 = sim.t, sim.x
    with pytest.raises(s.SolverError):
        sim.step(tp.u + np.radians([7, 0, 0, 0]), 10.0)  # 5 steps cannot cover 10 s
    assert sim.t == t0
    np.testing.assert_array_equal(sim.x, x0)
    sim.step(tp.u, 0.02)  # and it goes on from there
    assert sim.t == pytest.approx(t0 + 0.02)
