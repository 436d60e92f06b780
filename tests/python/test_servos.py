"""Servo actuators (issue 12, part 3): Helicopter(servos=...), trim and linearization with
the servo states, a step at the rate limit, the phase margin a 10 Hz servo takes against the
linear prediction, the LQ design on the augmented model and the paper's manoeuvre with RC
servos (docs/servos.md)."""
import math
import pickle

import numpy as np
import pytest

import paper_checks
import simmodheli as sm
from simmodheli import control, maneuvers
from simmodheli.servos import SERVO_STATES, ServoModel, rate_from_datasheet


@pytest.fixture(scope="module")
def heli():
    return sm.Helicopter()


@pytest.fixture(scope="module")
def heli_servos():
    return sm.Helicopter(servos="rc_standard")


@pytest.fixture(scope="module")
def trim2(heli):
    return heli.trim(speed=2.0)


@pytest.fixture(scope="module")
def trim2_servos(heli_servos):
    return heli_servos.trim(speed=2.0)


@pytest.fixture(scope="module")
def design2(heli, trim2):
    return control.design_lq(heli, trim2)


@pytest.fixture(scope="module")
def design2_servos(heli_servos, trim2_servos):
    return control.design_lq(heli_servos, trim2_servos)


def test_options_states_and_numbers(heli, heli_servos):
    assert heli_servos.state_names[:heli.n_states] == heli.state_names
    assert heli_servos.state_names[heli.n_states:] == SERVO_STATES
    assert heli_servos.input_names == heli.input_names
    assert heli_servos.options["servos"] is True and heli.options["servos"] is False
    assert heli.servos is None
    assert heli_servos.servos == ServoModel.rc_standard()
    assert heli_servos.params["servo_rate_limit"] == 3.27
    # rc_standard's rate limits from the datasheet figures (docs/servos.md).
    assert rate_from_datasheet(0.08, 0.25) == pytest.approx(3.27, abs=0.005)
    assert rate_from_datasheet(0.06, 0.5) == pytest.approx(8.73, abs=0.005)
    # A ServoModel writes its numbers into the parameters; "airframe" takes the parameters'.
    slow = ServoModel(natural_frequency=30.0, damping=0.5, rate_limit=1.0)
    h = sm.Helicopter(servos=slow)
    assert h.params["servo_frequency"] == 30.0 and h.params["tail_servo_rate_limit"] == 1.0
    assert sm.Helicopter(h.params, servos="airframe").servos == slow
    # A value: equal, hashable, picklable, with the options kept.
    assert pickle.loads(pickle.dumps(h)) == h and hash(h) == hash(pickle.loads(pickle.dumps(h)))
    assert heli_servos.with_options(flybar="none").options["servos"] is True
    assert heli_servos.with_options(servos=None).n_states == heli.n_states
    assert "servos=True" in repr(heli_servos)
    assert h.replace(servo_damping=0.9).params["servo_damping"] == 0.9  # not overwritten again


def test_bad_servo_options():
    with pytest.raises(ValueError, match="servos = 'fast'"):
        sm.Helicopter(servos="fast")
    with pytest.raises(ValueError, match="damping"):
        ServoModel(natural_frequency=60.0, damping=-0.1, rate_limit=3.0)
    with pytest.raises(ValueError, match="servo_rate_limit"):  # the parameter range
        sm.Helicopter(servos=ServoModel(natural_frequency=60.0, damping=0.7, rate_limit=1e4))


def test_trim_puts_each_servo_at_its_command(heli_servos, trim2, trim2_servos):
    tp = trim2_servos
    for name in heli_servos.input_names:
        assert tp[f"{name}_servo"] == pytest.approx(tp[name], abs=1e-12)
        assert tp[f"{name}_servo_dot"] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(tp.u, trim2.u, atol=1e-9)
    np.testing.assert_allclose(tp.x[:trim2.x.size], trim2.x, atol=1e-9)


def test_batch_runner_carries_the_servos(heli_servos, trim2_servos):
    """The batch runner builds its cases with the helicopter's model options: the servo
    model's batch trim is its single trim, servo states included."""
    out = sm.batch.trim(heli_servos, {"speed": 2.0}, parameters={"servo_damping": [0.7, 0.9]})
    assert np.all(out.success)
    x = np.asarray(out.x)
    assert x.shape == (2, heli_servos.n_states)
    for row in x:  # the servos at rest at their commands whatever their damping
        np.testing.assert_allclose(row, trim2_servos.x, atol=1e-9)


def test_linear_model_has_the_servo_modes(heli_servos, trim2_servos):
    """The servos do not feel the helicopter: A is block triangular, its spectrum holds each
    servo's pair -zeta w_n +- j w_n sqrt(1 - zeta^2), and B enters only the servo rates
    with w_n^2."""
    lin = heli_servos.linearize(trim2_servos)
    s = heli_servos.servos
    wn, z = s.natural_frequency, s.damping
    pole = complex(-z * wn, wn * math.sqrt(1 - z * z))
    eig = np.linalg.eigvals(lin.A)
    assert np.sum(np.abs(eig - pole) < 1e-6 * wn) == 4  # the tail servo has the same w_n here
    names = list(lin.state_names)
    rates = [names.index(f"{n}_servo_dot") for n in heli_servos.input_names]
    B = np.asarray(lin.B)
    np.testing.assert_allclose(B[rates], wn ** 2 * np.eye(4), rtol=1e-12)
    B[rates] = 0.0
    assert np.all(B == 0.0)
    ss = lin.to_statespace()
    assert "theta0_servo" in ss.state_labels
    servo_modes = {m.name: m for m in lin.modes() if m.motion == "servo"}
    assert set(servo_modes) == {f"{n} servo" for n in heli_servos.input_names}
    for name, m in servo_modes.items():
        assert m.natural_frequency == pytest.approx(wn) and m.damping_ratio == pytest.approx(z)
        assert m.dominant_states[0].startswith(name.split()[0] + "_servo")


def _step(heli, tp, channel, step, t_end):
    u = tp.u.copy()
    u[channel] += step
    t = np.linspace(0.0, t_end, 600)
    return t, u, sm.simulate(heli, tp.x, t[-1], u, t_eval=t, rtol=1e-9, atol=1e-11)


def test_a_step_is_followed_at_the_rate_limit(heli_servos, trim2_servos):
    """A 10 deg collective step with an analog-class servo (0.26 s/60 deg through 1:4, 1 rad/s
    of blade pitch): the servo moves at its rate limit after a lag of tau = 1 / (2 zeta w_n)
    and settles on the command; the rc_standard servos (linear range 2 zeta R / w_n = 4.2 deg)
    reach their 187 deg/s in the largest collective step the +-8 deg travel allows."""
    slow = ServoModel(natural_frequency=62.83, damping=0.7, rate_limit=1.0)
    h = sm.Helicopter(servos=slow)
    tp = h.trim(speed=2.0)
    step = -math.radians(10.0)
    tau = 1.0 / (2 * slow.damping * slow.natural_frequency)
    t_ramp = abs(step) / slow.rate_limit
    t, u, res = _step(h, tp, 0, step, t_ramp + 15 * tau)
    pos, rate = res["theta0_servo"], res["theta0_servo_dot"]
    moving = (t > 6 * tau) & (t < t_ramp - 4 * tau)
    assert moving.sum() > 80
    np.testing.assert_allclose(rate[moving], -slow.rate_limit, rtol=3e-3)
    # The position lags the ideal ramp by tau (the rate's first-order approach to R).
    np.testing.assert_allclose(pos[moving], tp.u[0] - slow.rate_limit * (t[moving] - tau), atol=0.02 * slow.rate_limit * tau)
    assert pos[-1] == pytest.approx(u[0], abs=0.01 * abs(step))
    assert pos.min() > u[0] - 0.06 * abs(step)  # no more than the second order's overshoot
    # The blade pitch the rotor sees is the servo position.
    assert h.component_loads(res.x[:, 100], u)["blade_pitch"][0] == pytest.approx(pos[100], abs=1e-15)
    # rc_standard: from the trim collective to -7.5 deg, 11 deg.
    s = heli_servos.servos
    step = -math.radians(7.5) - trim2_servos.u[0]
    t, u, res = _step(heli_servos, trim2_servos, 0, step, 0.2)
    rate = res["theta0_servo_dot"]
    assert -rate.min() == pytest.approx(s.rate_limit, rel=0.03)
    assert -rate.min() <= s.rate_limit * (1 + 1e-6)
    assert res["theta0_servo"][-1] == pytest.approx(u[0], abs=1e-3)


def test_the_rate_gets_to_the_limit_only_in_large_steps(heli_servos, trim2_servos):
    """docs/servos.md §1: beyond the linear range 2 zeta R / w_n (4.2 deg) the commanded rate is
    R, but the actual rate follows it with a lag while the error shrinks: a 4 deg step peaks
    at 0.62 R, linear in the step (the second order's peak rate); only from about 9 deg is
    the peak within 5 % of R, and it never exceeds R."""
    s = heli_servos.servos
    R = s.rate_limit
    linear = 2 * s.damping * s.rate_limit / s.natural_frequency
    assert math.degrees(linear) == pytest.approx(4.17, abs=0.01)
    zeta, wn = s.damping, s.natural_frequency
    wd = wn * math.sqrt(1 - zeta**2)
    # The linear second order's peak rate per unit step: w_n e^(-zeta w_n t*) at t* =
    # atan(sqrt(1 - zeta^2) / zeta) / w_d, where w_d t* has the sine sqrt(1 - zeta^2).
    t_peak = math.atan(math.sqrt(1 - zeta**2) / zeta) / wd
    per_unit = wn * math.exp(-zeta * wn * t_peak)
    peaks = {}
    for deg in (2.0, 4.0, 8.0, 9.0, 11.0):
        _, _, res = _step(heli_servos, trim2_servos, 0, -math.radians(deg), 0.25)
        peaks[deg] = -res["theta0_servo_dot"].min() / R
    assert peaks[2.0] == pytest.approx(per_unit * math.radians(2.0) / R, rel=0.01)  # linear
    assert peaks[4.0] == pytest.approx(0.62, abs=0.01)
    assert peaks[8.0] < 0.95 < peaks[9.0] < peaks[11.0] <= 1.0 + 1e-6


@pytest.mark.parametrize("below", [1.0, 4.0, 15.9])
def test_the_position_passes_the_travel_by_the_servo_overshoot(heli_servos, trim2_servos, below):
    """docs/servos.md §1: a command beyond the travel drives the servo to its end point and the
    position passes it (it is not clipped) by the second order's overshoot: exp(-pi zeta /
    sqrt(1 - zeta^2)) = 4.6 % of a step inside the linear range, less (at most 0.30 deg) in a
    rate-limited slew."""
    s = heli_servos.servos
    travel = heli_servos.params.limit_theta0
    x = trim2_servos.x.copy()
    step = math.radians(below)
    x[heli_servos.state_index("theta0_servo")] = travel - step
    x[heli_servos.state_index("theta0_servo_dot")] = 0.0
    u = trim2_servos.u.copy()
    u[0] = 1.5 * travel
    res = sm.simulate(heli_servos, x, 0.3, u, t_eval=np.linspace(0.0, 0.3, 3001), rtol=1e-9, atol=1e-11)
    past = res["theta0_servo"].max() - travel
    overshoot = math.exp(-math.pi * s.damping / math.sqrt(1 - s.damping**2))
    assert past > 0.0
    assert past <= overshoot * step * (1 + 1e-3)
    if step < 2 * s.damping * s.rate_limit / s.natural_frequency:
        assert past == pytest.approx(overshoot * step, rel=0.01)
    assert math.degrees(past) < 0.30
    assert res["theta0_servo"][-1] == pytest.approx(travel, abs=1e-4)


@pytest.mark.parametrize("servoed", ["swashplate", "tail"])
def test_phase_margin_lost_to_a_10hz_servo_matches_the_linear_prediction(design2, servoed):
    """The paper's design (no servos) flown with a 10 Hz servo (rc_standard's w_n, zeta) in a
    loop: the servo adds its phase lag -arg G(j w_c) at the loop's crossover (its gain there is
    0.98-1, so the crossover hardly moves), and the margin of the loop computed on the model
    with the servo states (AD Jacobian, loop broken at the servo command) is PM - lag within
    2 deg. The other group's servo is made transparent (1 kHz): the collective and tail loops
    are coupled through the yaw, and a lag in one moves the other's margin too (docs/servos.md)."""
    ten, fast = 62.83, 2 * math.pi * 1000.0
    if servoed == "swashplate":
        servo, loops = ServoModel(ten, 0.7, 3.27, fast, 0.7, 8.73), ("theta0", "theta1c", "theta1s")
    else:
        servo, loops = ServoModel(fast, 0.7, 3.27, ten, 0.7, 8.73), ("theta0t",)
    h = sm.Helicopter(servos=servo)
    with_servo = control.loop_crossovers(design2, h, h.trim(speed=2.0))
    for c0, c1 in zip(design2.crossovers, with_servo):
        lag = float(servo.phase_lag(c0.frequency, tail=c0.actuator == "theta0t"))
        if c0.actuator in loops:
            assert lag > 5.0, c0  # a real loss: 7 deg at theta1c's 5.7 rad/s, 35-37 deg at 26-27 rad/s
            assert c1.frequency == pytest.approx(c0.frequency, rel=0.05)
        assert c1.phase_margin == pytest.approx(c0.phase_margin - lag, abs=2.0) or c0.actuator not in loops, \
            (c0, c1, lag)


def test_lq_design_on_the_augmented_model(design2_servos, heli_servos, trim2_servos):
    d = design2_servos
    assert "theta0_servo" in d.feedback_states and "theta0t_servo_dot" in d.feedback_states
    assert d.meets_bandwidth
    for c in d.crossovers:
        assert 0 < c.highest <= 30.0 and c.phase_margin > 30.0, c
    assert np.all(np.real(d.eigenvalues) < 0)
    # Its own crossovers are those of the analysis on the plant.
    again = control.loop_crossovers(d, heli_servos, trim2_servos)
    for a, b in zip(d.crossovers, again):
        assert a.frequency == pytest.approx(b.frequency, rel=1e-9)
        assert a.phase_margin == pytest.approx(b.phase_margin, abs=1e-6)


def test_paper_maneuver_with_rc_servos(heli_servos, design2_servos, trim2_servos):
    """Figs. 14-20 with rc_standard servos: the same checks as the paper's model."""
    man = maneuvers.paper_maneuver()
    r = control.simulate_closed_loop(heli_servos, design2_servos, man, man.t_final, x0=trim2_servos.x,
                                     u0=trim2_servos.u)
    paper_checks.assert_paper_maneuver_tracks(r)
    paper_checks.assert_inside_published_ranges(r)
    # The servos follow their commands closely in this gentle manoeuvre (far from the rate limit).
    assert np.max(np.abs(r["theta1c_servo_dot"])) < heli_servos.servos.rate_limit


def test_paper_design_flown_with_rc_servos(heli, trim2, design2, heli_servos, trim2_servos):
    """The design without servos, extended to the servo model (zero gain on the servo states),
    flies the manoeuvre within Figs. 14-20 too; on its own model the extension is the design."""
    same = control.extend_to(design2, heli, trim2)
    np.testing.assert_array_equal(same.Kx, design2.Kx)
    np.testing.assert_allclose(np.sort_complex(same.eigenvalues), np.sort_complex(design2.eigenvalues), rtol=1e-9)
    flown = control.extend_to(design2, heli_servos, trim2_servos)
    assert flown.feedback_states[-8:] == list(SERVO_STATES)
    assert np.all(flown.Kx[:, -8:] == 0.0)
    for a, b in zip(flown.crossovers, control.loop_crossovers(design2, heli_servos, trim2_servos)):
        assert a.phase_margin == b.phase_margin
    man = maneuvers.paper_maneuver()
    r = control.simulate_closed_loop(heli_servos, flown, man, man.t_final, x0=trim2_servos.x, u0=trim2_servos.u)
    paper_checks.assert_paper_maneuver_tracks(r)
    paper_checks.assert_inside_published_ranges(r)
    with pytest.raises(ValueError, match="does not have"):
        control.extend_to(flown, heli, trim2)

