"""The LQ controller with integral action, its D-methodology implementation and the
sampled-data closed loop (issue 5)."""
import math

import numpy as np
import pytest

import simmodheli as sm
from simmodheli import control, maneuvers, wind

import paper_checks

LIMIT = math.radians(8.0)


@pytest.fixture(scope="module")
def heli():
    return sm.Helicopter()


@pytest.fixture(scope="module")
def trim2(heli):
    return heli.trim(speed=2.0)


@pytest.fixture(scope="module")
def design2(heli, trim2):
    return control.design_lq(heli, trim2)


@pytest.fixture(scope="module")
def scheduled(heli):
    return control.design_scheduled(heli, np.arange(0.0, 14.01, 2.0))


@pytest.fixture(scope="module")
def scheduled_ff(heli):
    return control.design_scheduled(heli, np.arange(0.0, 14.01, 2.0), reference_feedforward=True)


@pytest.fixture(scope="module")
def paper_run(heli, design2):
    return control.simulate_closed_loop(heli, design2, maneuvers.paper_maneuver(), 12.0)


# ------------------------------------------------------------------------------------------
# Design.

def test_bandwidth_specification_met(design2):
    assert design2.meets_bandwidth
    for c in design2.crossovers:
        assert 0 < c.frequency <= 30.0
        assert 0 < c.discrete_frequency <= 30.0
        assert c.phase_margin > 30.0
    # The tuning raised the control weights only as far as needed: each loop is near the limit.
    assert max(c.highest for c in design2.crossovers) > 0.8 * 30.0


def test_crossover_is_where_the_loop_gain_is_one(design2):
    """The reported crossover is a real |L(jw)| = 1 point of the loop broken at the actuator,
    computed here by direct solves, independently of the modal formula used by the design."""
    A, B, C = design2.A, design2.B, design2.C
    Aa, Ba = control._augmented(A, B, C)
    K = np.hstack([design2.Kx, design2.Ki])
    for i, c in enumerate(design2.crossovers):
        others = [j for j in range(4) if j != i]
        Acl = Aa - Ba[:, others] @ K[others]
        L = lambda w: K[i] @ np.linalg.solve(1j * w * np.eye(len(Acl)) - Acl, Ba[:, i])
        assert abs(L(c.frequency)) == pytest.approx(1.0, rel=1e-6)
        assert abs(L(3.0 * c.frequency)) < 1.0


def test_closed_loop_eigenvalues_stable(design2):
    assert np.all(design2.eigenvalues.real < 0)
    assert np.all(np.abs(design2.discrete_eigenvalues) < 1)
    # The open loop at 2 m/s is unstable (phugoid): the controller does something.
    assert np.max(np.linalg.eigvals(design2.A).real) > 0


def test_bad_design_arguments(heli, trim2):
    with pytest.raises(ValueError, match="rate_hz"):
        control.design_lq(heli, trim2, rate_hz=0.0)
    with pytest.raises(ValueError, match="Nyquist"):
        control.design_lq(heli, trim2, rate_hz=5.0)
    with pytest.raises(ValueError, match="Q: expected shape"):
        control.design_lq(heli, trim2, Q=np.eye(3))
    with pytest.raises(ValueError, match="no feedback state named 'bogus'"):
        control.design_lq(heli, trim2, state_scales={"bogus": 1.0})
    with pytest.raises(ValueError, match="trim_point"):
        control.design_lq(heli, trim2.x)
    with pytest.raises(ValueError, match="strictly increasing"):
        control.design_scheduled(heli, [2.0, 1.0])


def test_weights_without_tuning_report_the_bandwidth(heli, trim2, design2):
    untuned = control.design_lq(heli, trim2, R=design2.R / 3.0, tune_bandwidth=False)
    assert not untuned.meets_bandwidth
    assert max(c.frequency for c in untuned.crossovers) > 30.0
    # Far too aggressive weights: the 50 Hz loop goes unstable, which is an error.
    n = len(untuned.feedback_states)
    with pytest.raises(ValueError, match="sampled-data loop is unstable"):
        control.design_lq(heli, trim2, Q=100.0 * np.eye(n + 4), R=np.eye(4), tune_bandwidth=False)


# ------------------------------------------------------------------------------------------
# The D-methodology: the linearization of the nonlinear closed loop is the linear design.

def _one_sample_map(heli, trim, design):
    """The nonlinear closed loop over one sample, X = (x, u_{k-1}, x_{k-1} fed back, r_{k-1})
    -> X+, with the C++ controller and the full model integrated by CVODE."""
    n = heli.n_states
    fb = design.feedback_index
    nf = len(fb)

    def F(X, r):
        x, up, xp, rp = X[:n], X[n:n + 4], X[n + 4:n + 4 + nf], X[n + 4 + nf:]
        ctrl = design.to_core()
        full = np.array(trim.x, dtype=float)
        full[fb] = xp
        ctrl.reset(full, up, rp)
        u = np.array(ctrl.update(x, r))
        xn = sm.Simulator(heli, x, rtol=1e-12, atol=1e-14).step(u, design.sample_time)
        return np.concatenate([xn, u, x[fb], r])

    names = list(heli.state_names)
    r0 = np.array([trim.x[names.index(s)] for s in control.TRACKED])
    X0 = np.concatenate([trim.x, trim.u, trim.x[fb], r0])
    return F, X0, r0


@pytest.mark.parametrize("feedforward", [True, False])
def test_linearization_of_nonlinear_loop_equals_design(heli, trim2, design2, feedforward):
    if not feedforward:
        design2 = control.design_lq(heli, trim2, reference_feedforward=False)
    F, X0, r0 = _one_sample_map(heli, trim2, design2)
    N = X0.size
    J = np.zeros((N, N))
    Jr = np.zeros((N, 4))
    for j in range(N):
        h = 1e-6 * max(1.0, abs(X0[j]))
        e = np.zeros(N)
        e[j] = h
        J[:, j] = (F(X0 + e, r0) - F(X0 - e, r0)) / (2 * h)
    for j in range(4):
        e = np.zeros(4)
        e[j] = 1e-6
        Jr[:, j] = (F(X0, r0 + e) - F(X0, r0 - e)) / 2e-6
    Phi, Gamma = design2.discrete_closed_loop()
    lam_design = np.linalg.eigvals(Phi)
    lam_loop = np.linalg.eigvals(J)
    # Internal property: every design eigenvalue is an eigenvalue of the linearized loop;
    # the others are the derivators' memory (0) and the horizontal position (1).
    for lam in lam_design:
        assert np.min(np.abs(lam_loop - lam)) < 1e-5
    extra = sorted(lam_loop, key=lambda l: np.min(np.abs(lam_design - l)))[len(lam_design):]
    assert all(min(abs(l), abs(l - 1.0)) < 1e-5 for l in extra)
    # Input-output property: reference -> (z, psi, u, v) frequency responses agree.
    names = list(heli.state_names)
    Cy = np.zeros((4, N))
    for i, s in enumerate(control.TRACKED):
        Cy[i, names.index(s)] = 1.0
    Cp = np.hstack([design2.C, np.zeros((4, 4))])
    T = design2.sample_time
    for w in (0.05, 0.5, 2.0, 10.0, 60.0):
        z = np.exp(1j * w * T)
        H_loop = Cy @ np.linalg.solve(z * np.eye(N) - J, Jr)
        H_design = Cp @ np.linalg.solve(z * np.eye(len(Phi)) - Phi, Gamma)
        assert np.abs(H_loop - H_design).max() < 1e-6 * max(1.0, np.abs(H_design).max())


def test_trim_inputs_come_out_of_the_integrators(heli, design2):
    """Started at the 2 m/s trim state but with the integrator at zero command, the D
    controller finds the trim inputs by itself (no trim table at run time)."""
    tp = heli.trim(speed=2.0)
    man = maneuvers.Maneuver("hold", 20.0, lambda t: 0 * t, lambda t: 0 * t, lambda t: 0 * t + 2.0,
                             lambda t: 0 * t)
    res = control.simulate_closed_loop(heli, design2, man, 20.0, x0=tp.x, u0=np.zeros(4))
    assert res.success
    np.testing.assert_allclose(res.u[:, -1], tp.u, atol=math.radians(0.01))


# ------------------------------------------------------------------------------------------
# Tracking, saturation, anti-windup.

@pytest.mark.parametrize("channel,step", [(0, -0.5), (1, 0.1), (2, 0.5), (3, 0.3)])
def test_zero_steady_state_error_after_a_step(heli, trim2, design2, channel, step):
    def refs(t):
        t = np.asarray(t, dtype=float)
        names = list(heli.state_names)
        r = np.array([trim2.x[names.index(s)] for s in control.TRACKED])[:, None] * np.ones_like(t)
        r[2] = 2.0
        r[channel] += np.where(t >= 0.5, step, 0.0)
        return r

    res = control.simulate_closed_loop(heli, design2, refs, 40.0, x0=trim2.x, u0=trim2.u)
    assert res.success
    e = res.error
    # The step is tracked: the error of the stepped channel falls from |step| to nothing,
    # and the other channels settle back to zero.
    assert abs(e[channel, 26]) > 0.5 * abs(step)
    assert np.all(np.abs(e[:, -1]) < 1e-3 * abs(step))
    assert np.all(np.abs(res.u) <= LIMIT + 1e-15)


def test_saturation_never_exceeded_and_no_windup(heli, trim2, design2):
    """A 15 m climb command saturates the main collective at +8 deg. The command never
    passes the limit, and because the integrator is the saturated command itself, it
    leaves the limit as soon as the loop asks for less (no windup). A textbook position
    implementation of the same design (u = u_trim - Kx dx - Ki xi, saturated at the
    output, xi integrating freely) winds up: it stays saturated longer and overshoots."""
    names = list(heli.state_names)
    z0 = trim2.x[names.index("z")]
    psi0 = trim2.x[names.index("psi")]

    def refs(t):
        t = np.asarray(t, dtype=float)
        return np.vstack([z0 - 15.0 * (t >= 0.2), psi0 + 0 * t, 2.0 + 0 * t, 0 * t])

    tf = 25.0
    res = control.simulate_closed_loop(heli, design2, refs, tf, x0=trim2.x, u0=trim2.u)
    assert res.success
    assert np.all(np.abs(res.u) <= LIMIT + 1e-15)
    sat = res["saturated"][0]
    assert sat.any() and np.max(res.u[0]) == pytest.approx(LIMIT, abs=1e-15)
    # Windup-prone reference implementation, in Python over the same Simulator.
    fb = design2.feedback_index
    T = design2.sample_time
    sim = sm.Simulator(heli, trim2.x)
    x = np.array(trim2.x)
    xi = np.zeros(4)
    z_naive, sat_naive = [], []
    try:
        for k in range(int(round(tf / T))):
            r = refs(np.array([k * T]))[:, 0]
            e = r - x[[names.index(s) for s in control.TRACKED]]
            xi += T * e
            u_raw = trim2.u - design2.Kx @ (x[fb] - trim2.x[fb]) - design2.Ki @ xi
            u = np.clip(u_raw, -LIMIT, LIMIT)
            sat_naive.append(u_raw[0] != u[0])
            x = sim.step(u, T)
            z_naive.append(x[names.index("z")])
        diverged = False
    except sm.SolverError:
        diverged = True  # the wound-up loop lost the helicopter altogether
    assert abs(res["z"][-1] - (z0 - 15.0)) < 0.05
    if not diverged:
        # Settling: the last time the altitude is more than 0.5 m from the command.
        def settle(t, z):
            off = np.nonzero(np.abs(np.asarray(z) - (z0 - 15.0)) > 0.5)[0]
            return t[off[-1]] if off.size else 0.0
        t_naive = np.arange(1, len(z_naive) + 1) * T
        assert settle(res.t, res["z"]) < settle(t_naive, z_naive)
        assert np.sum(sat) < np.sum(sat_naive)


# ------------------------------------------------------------------------------------------
# The paper's manoeuvre (Figs. 14-20).

def test_paper_maneuver_references():
    man = maneuvers.paper_maneuver()
    t = np.array([0.0, 1.0, 2.0, 3.0, 6.0, 7.0, 8.0, 12.0])
    r = man(t)
    np.testing.assert_allclose(r[0], [0, 0, -1, -2, -2, -2, -2, -2])
    np.testing.assert_allclose(r[2], [2, 2, 2, 2, 2, 2.3, 2.6, 2.6])
    np.testing.assert_allclose(r[[1, 3]], 0.0)
    assert man.t_final == 12.0
    with pytest.raises(ValueError, match="t_final"):
        maneuvers.paper_maneuver(t_final=5.0)


def test_paper_maneuver_tracks(paper_run):
    paper_checks.assert_paper_maneuver_tracks(paper_run)


def test_paper_maneuver_inside_published_ranges(paper_run):
    paper_checks.assert_inside_published_ranges(paper_run)


# ------------------------------------------------------------------------------------------
# Scheduling and the manoeuvres beyond the paper.

def test_scheduled_gains_interpolate(scheduled):
    assert scheduled.meets_bandwidth
    s = scheduled.speeds
    np.testing.assert_allclose(s, np.arange(0.0, 14.01, 2.0))
    Kx3, Ki3 = scheduled.gains(3.0)
    np.testing.assert_allclose(Kx3, 0.5 * (scheduled.designs[1].Kx + scheduled.designs[2].Kx))
    core = scheduled.to_core()
    Kx_c, Ki_c = core.gains_at(3.0)
    np.testing.assert_allclose(Kx_c, Kx3, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(Ki_c, Ki3, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(scheduled.gains(-1.0)[0], scheduled.designs[0].Kx)
    np.testing.assert_allclose(scheduled.gains(20.0)[0], scheduled.designs[-1].Kx)


def test_hover_to_10_and_back(heli, scheduled):
    man = maneuvers.speed_sweep(top_speed=10.0, acceleration=1.0)
    res = control.simulate_closed_loop(heli, scheduled, man, man.t_final)
    assert res.success
    u = res["u"]
    assert np.max(u) == pytest.approx(10.0, abs=0.3)
    assert abs(u[-1]) < 0.05
    assert np.max(np.abs(res.error[0])) < 1.0  # altitude held within a metre
    assert np.all(np.abs(res.u) <= LIMIT + 1e-15)


def test_coordinated_turn(heli, scheduled, scheduled_ff):
    """With the reference feedforward the steady turn has neither sideslip nor heading lag;
    without it (the paper's structure) the heading ramp leaves a steady error shared
    between the heading and v, since the state feedback on psi sees the ramp."""
    man = maneuvers.coordinated_turn(speed=5.0, turn_rate=0.2, t_turn=10.0)
    res = control.simulate_closed_loop(heli, scheduled_ff, man, man.t_final)
    assert res.success
    turned = res["psi"][-1] - res["psi"][0]
    assert turned == pytest.approx(0.2 * 9.0, abs=0.01)  # the rate ramps over 1 s at each end
    steady = (res.t > 6.0) & (res.t < 10.0)
    assert np.max(np.abs(res["v"][steady])) < 0.01
    assert np.max(np.abs(res.error[1][steady])) < 0.01
    assert np.max(np.abs(res.error[0])) < 0.1
    # A right turn at 5 m/s and 0.2 rad/s banks right by atan(V psi_dot / g) = 5.8 deg.
    bank = np.mean(res["phi"][steady]) - res["phi"][0]
    assert np.degrees(bank) == pytest.approx(math.degrees(math.atan(5.0 * 0.2 / 9.80665)), abs=0.8)
    plain = control.simulate_closed_loop(heli, scheduled, man, man.t_final)
    assert plain.success
    assert np.max(np.abs(plain["v"][steady])) > 0.05
    assert np.all(np.abs(plain.error[:, -1]) < 1e-3)  # both settle once the turn ends


def test_reference_feedforward_tracks_ramps_closer(heli, trim2, design2):
    ff = control.design_lq(heli, trim2, reference_feedforward=True)
    np.testing.assert_allclose(np.sort_complex(ff.eigenvalues), np.sort_complex(design2.eigenvalues))
    man = maneuvers.paper_maneuver()
    a = control.simulate_closed_loop(heli, design2, man, 12.0)
    b = control.simulate_closed_loop(heli, ff, man, 12.0)
    assert np.max(np.abs(b.error[0])) < 0.5 * np.max(np.abs(a.error[0]))  # the climb ramp
    assert np.max(np.abs(b.error[2])) < 0.5 * np.max(np.abs(a.error[2]))  # the acceleration ramp


# ------------------------------------------------------------------------------------------
# Noise and wind, reproducible from a seed.

def test_noise_and_gusts_reproducible(heli, design2, trim2):
    man = maneuvers.paper_maneuver()
    gust = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=3.0)
    kw = dict(x0=trim2.x, u0=trim2.u, noise={"u": 0.02, "v": 0.02, "z": 0.05, "psi": 0.002}, wind=gust)
    a = control.simulate_closed_loop(heli, design2, man, 4.0, seed=7, **kw)
    b = control.simulate_closed_loop(heli, design2, man, 4.0, seed=7, **kw)
    c = control.simulate_closed_loop(heli, design2, man, 4.0, seed=8, **kw)
    assert a.success and c.success
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a["wind"], b["wind"])
    assert np.abs(a.x - c.x).max() > 1e-4
    assert np.abs(a["wind"]).max() > 0.05


def test_dryden_statistics():
    gust = wind.DrydenTurbulence(airspeed=5.0, sigma=(1.0, 0.8, 0.5), length=(50.0, 50.0, 20.0))
    t = np.arange(200000) * 0.02
    w = gust.sample(t, np.random.default_rng(1))
    assert np.std(w, axis=1) == pytest.approx([1.0, 0.8, 0.5], rel=0.08)
    # First-order longitudinal filter: autocorrelation exp(-V tau / L).
    x = w[0] - w[0].mean()
    lag = 50  # 1 s
    rho = np.dot(x[:-lag], x[lag:]) / np.dot(x, x)
    assert rho == pytest.approx(math.exp(-5.0 * 1.0 / 50.0), abs=0.05)
    with pytest.raises(ValueError, match="airspeed"):
        wind.DrydenTurbulence(airspeed=0.0)


def test_headwind_is_airspeed(heli):
    """The aerodynamics see the air-relative velocity: at zero body rates and level attitude,
    hovering over the ground in a 3 m/s headwind gives the same accelerations and rotor
    derivatives as flying at 3 m/s through still air."""
    tp = heli.trim(speed=3.0)
    x_fly = np.array(tp.x)
    names = list(heli.state_names)
    x_fly[names.index("phi")] = x_fly[names.index("theta")] = x_fly[names.index("psi")] = 0.0
    x_fly[names.index("v")] = x_fly[names.index("w")] = 0.0
    x_hover = x_fly.copy()
    x_hover[names.index("u")] = 0.0
    d_fly = heli.derivatives(x_fly, tp.u)
    headwind = [-x_fly[names.index("u")], 0.0, 0.0]
    d_hover = heli.derivatives(x_hover, tp.u, wind_ned=headwind)
    dyn = [i for i, s in enumerate(names) if s not in ("x", "y", "z", "phi", "theta", "psi")]
    np.testing.assert_allclose(d_hover[dyn], d_fly[dyn], rtol=1e-12, atol=1e-12)
    assert d_hover[names.index("x")] == 0.0 and d_fly[names.index("x")] == pytest.approx(3.0, rel=1e-3)
    A_w, _ = heli.jacobian(x_hover, tp.u, wind_ned=headwind)
    A_f, _ = heli.jacobian(x_fly, tp.u)
    # Moments and rotor states: the same. (The force rows differ by the rigid body's
    # -w x v, which uses the inertial velocity: zero in the hover.)
    rows = [i for i in dyn if names[i] not in ("u", "v", "w")]
    np.testing.assert_allclose(A_w[np.ix_(rows, dyn)], A_f[np.ix_(rows, dyn)], rtol=1e-10, atol=1e-10)
    iu, iv, iw, iq, ir = (names.index(s) for s in ("u", "v", "w", "q", "r"))
    assert A_f[iv, ir] - A_w[iv, ir] == pytest.approx(-x_fly[iu])  # dv/dt has -r u
    assert A_f[iw, iq] - A_w[iw, iq] == pytest.approx(x_fly[iu])   # dw/dt has +q u


def test_closed_loop_bad_arguments(heli, design2, trim2):
    man = maneuvers.paper_maneuver()
    with pytest.raises(ValueError, match="whole number of samples"):
        control.simulate_closed_loop(heli, design2, man, 1.001)
    with pytest.raises(ValueError, match="noise: no state named 'speed'"):
        control.simulate_closed_loop(heli, design2, man, 1.0, noise={"speed": 1.0})
    with pytest.raises(ValueError, match="wind: expected 3 values"):
        control.simulate_closed_loop(heli, design2, man, 1.0, wind=[1.0, 2.0])
    with pytest.raises(ValueError, match="u0 is needed"):
        control.simulate_closed_loop(heli, design2, man, 1.0, x0=trim2.x)
    with pytest.raises(ValueError, match="designed for a model with other states"):
        control.simulate_closed_loop(heli.with_options(flybar="none"), design2, man, 1.0)
    with pytest.raises(ValueError, match="outside the actuator limits"):
        control.simulate_closed_loop(heli, design2, man, 1.0, x0=trim2.x, u0=[0.5, 0, 0, 0])


def test_accuracy_presets(heli, design2, trim2):
    """Each preset against an rtol 1e-9 run over the climb of the paper's manoeuvre: the
    cheaper the preset, the fewer the steps, and the errors stay within the documented
    orders of magnitude."""
    man = maneuvers.paper_maneuver()
    kw = dict(x0=trim2.x, u0=trim2.u)
    ref = control.simulate_closed_loop(heli, design2, man, 4.0, accuracy="accurate", rtol=1e-9, atol=1e-11, **kw)
    steps, stats = {}, {}
    bounds = {"fast": (1e-2, 0.03), "balanced": (2e-3, 0.01), "accurate": (1e-6, 1e-5)}  # w [m/s], commands [deg]
    for preset, (w_tol, u_tol) in bounds.items():
        r = control.simulate_closed_loop(heli, design2, man, 4.0, accuracy=preset, **kw)
        assert r.success
        steps[preset] = r.stats["steps"]
        stats[preset] = r.stats
        assert np.max(np.abs(r["w"] - ref["w"])) < w_tol, preset
        assert np.degrees(np.max(np.abs(r.u - ref.u))) < u_tol, preset
    assert steps["balanced"] < steps["accurate"]
    # fast: ETDRK4 with fixed steps, one to a 20 ms sample (h <= 3.5 / Omega), so its cost is
    # known in advance: 4 evaluations a step and the Jacobian once (the frozen linear part).
    assert steps["fast"] == 200 and stats["fast"]["rhs_evals"] == 4 * steps["fast"]
    assert stats["fast"]["jac_evals"] == 1
    with pytest.raises(ValueError, match="accuracy = 'sloppy'"):
        control.simulate_closed_loop(heli, design2, man, 1.0, accuracy="sloppy")


def test_closed_loop_statespace_matches_the_simulation(heli, trim2, design2):
    """The design's discrete closed loop (python-control) predicts the nonlinear loop's
    response to a small forward-speed step: same DC gain (1, zero steady-state error) and
    the same trajectory to first order."""
    import control as ct

    sys = design2.to_statespace()
    assert sys.dt == design2.sample_time
    assert list(sys.input_labels) == ["z_c", "psi_c", "u_c", "v_c"]
    assert list(sys.output_labels)[:4] == ["z", "psi", "u", "v"]
    dc = ct.dcgain(sys)
    np.testing.assert_allclose(dc[:4, :4], np.eye(4), atol=1e-8)
    step = 0.05
    n = 300
    r = np.zeros((4, n))
    r[2, 1:] = step
    lin = ct.forced_response(sys, T=np.arange(n) * design2.sample_time, U=r)
    names = list(heli.state_names)
    r_abs = r.copy()
    for i, s in enumerate(control.TRACKED):
        r_abs[i] += trim2.x[names.index(s)]
    res = control.simulate_closed_loop(heli, design2, lambda t: r_abs[:, np.rint(np.asarray(t) / 0.02).astype(int).clip(0, n - 1)],
                                       (n - 1) * design2.sample_time, x0=trim2.x, u0=trim2.u, accuracy="accurate")
    du = res["u"] - trim2.x[names.index("u")]
    assert np.max(np.abs(du - lin.outputs[2])) < 0.02 * step


def test_measured_speed_scheduling(heli, scheduled):
    man = maneuvers.speed_sweep(top_speed=6.0, acceleration=1.0, t_hold=2.0)
    res = control.simulate_closed_loop(heli, scheduled, man, man.t_final, schedule_on="measured")
    assert res.success
    assert np.max(res["u"]) == pytest.approx(6.0, abs=0.3)
    with pytest.raises(ValueError, match="schedule_on"):
        control.simulate_closed_loop(heli, scheduled, man, 1.0, schedule_on="airspeed")


def test_random_commands_never_crash(heli, design2, trim2):
    """Random reference steps, noise and wind: the loop either completes with finite states
    and commands within the limits, or reports the solver's failure; never a crash or a
    silent NaN."""
    from hypothesis import given, settings, strategies as st

    names = list(heli.state_names)
    base = np.array([trim2.x[names.index(s)] for s in control.TRACKED])

    @settings(max_examples=15, deadline=None)
    @given(dz=st.floats(-20, 20), dpsi=st.floats(-3, 3), du=st.floats(-3, 6), dv=st.floats(-3, 3),
           noise=st.floats(0, 0.2), gust=st.floats(0, 5), seed=st.integers(0, 2 ** 31))
    def check(dz, dpsi, du, dv, noise, gust, seed):
        r = base + np.array([dz, dpsi, du, dv])
        res = control.simulate_closed_loop(
            heli, design2, lambda t: np.repeat(r[:, None], np.size(t), axis=1), 2.0, x0=trim2.x, u0=trim2.u,
            noise={"u": noise, "z": noise}, wind=[gust, 0.0, 0.0], seed=seed, accuracy="fast",
            raise_on_failure=False)
        assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.u))
        assert np.all(np.abs(res.u) <= LIMIT + 1e-15)
        if not res.success:
            assert any(solver in res.message for solver in ("CVODE", "ARKODE", "RK4")) or "inflow" in res.message

    check()


def test_discrete_time_design(heli, trim2, design2):
    """The discrete-time LQ design (DARE on the ZOH plant) meets the same specification,
    and at a high sampling rate it tends to the continuous design."""
    d = control.design_lq(heli, trim2, method="discrete")
    assert d.meets_bandwidth
    assert np.all(np.abs(d.discrete_eigenvalues) < 1)
    fast_c = control.design_lq(heli, trim2, rate_hz=2000.0, tune_bandwidth=False, R=design2.R)
    fast_d = control.design_lq(heli, trim2, rate_hz=2000.0, tune_bandwidth=False, R=design2.R, method="discrete")
    rel = np.linalg.norm(fast_d.Kx - fast_c.Kx) / np.linalg.norm(fast_c.Kx)
    assert rel < 0.02
    res = control.simulate_closed_loop(heli, d, maneuvers.paper_maneuver(), 12.0)
    assert res.success and abs(res.error[0, -1]) < 1e-3
    with pytest.raises(ValueError, match="method"):
        control.design_lq(heli, trim2, method="bilinear")


def test_save_for_cpp_round_trip(tmp_path, heli, scheduled, design2, trim2):
    """A controller saved for C++ and read back by simmodheli::load_dcontroller gives the
    same commands as the one built in memory; a damaged file is refused naming the line."""
    path = tmp_path / "sched.txt"
    scheduled.save(path)
    loaded = control.load_core(path)
    Kx, Ki = loaded.gains_at(5.0)
    Kx_ref, Ki_ref = scheduled.gains(5.0)
    np.testing.assert_array_equal(Kx, Kx_ref)
    np.testing.assert_array_equal(Ki, Ki_ref)
    a, b = scheduled.to_core(), loaded
    x = np.array(trim2.x)
    a.reset(x, trim2.u)
    b.reset(x, trim2.u)
    r = np.array([x[11] - 1.0, x[8], 2.5, 0.1])
    x2 = x.copy()
    x2[0] += 0.1
    np.testing.assert_array_equal(a.update(x2, r), b.update(x2, r))
    text = path.read_text().replace("sample_time", "sample_tim", 1)
    bad = tmp_path / "bad.txt"
    bad.write_text(text)
    with pytest.raises(ValueError, match=r"line 3: expected 'sample_time', got 'sample_tim'"):
        control.load_core(bad)
    bad.write_text(path.read_text().replace("Ki ", "Ki 1.0 ", 1))
    with pytest.raises(ValueError, match="'Ki': expected 4 numbers, got 5"):
        control.load_core(bad)
    with pytest.raises(ValueError, match="cannot open"):
        control.load_core(tmp_path / "missing.txt")


def test_simulate_in_steady_wind_is_the_trim_in_moving_air(heli):
    """Trimmed at 3 m/s through still air and simulated hovering over the ground in a 3 m/s
    headwind (the body velocity zero, the same attitude and rotor states), the helicopter
    stays at rest over the ground: the same equilibrium in the air's frame."""
    tp = heli.trim(speed=3.0)
    names = list(heli.state_names)
    x = np.array(tp.x)
    R = sm.rotation_body_to_earth(x[names.index("phi")], x[names.index("theta")], x[names.index("psi")])
    v_earth = np.asarray(R) @ x[[names.index(s) for s in ("u", "v", "w")]]
    x[[names.index(s) for s in ("u", "v", "w")]] = 0.0
    res = sm.simulate(heli, x, 1.0, tp.u, t_eval=[0.0, 1.0], wind_ned=-v_earth)
    assert res.success
    for s in ("u", "v", "w", "p", "q", "r", "x", "y", "z"):
        assert abs(res[s][-1] - res[s][0]) < 1e-5, s
    with pytest.raises(ValueError, match="wind_ned"):
        sm.simulate(heli, x, 1.0, tp.u, wind_ned=[1.0, np.nan, 0.0])


def test_fly_command(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "fly"
    proc = subprocess.run([sys.executable, "-m", "simmodheli", "fly", "--maneuver", "turn", "--feedforward",
                           "--accuracy", "fast", "--out", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "ok;" in proc.stdout
    data = np.loadtxt(out / "fly_turn.csv", delimiter=",", skiprows=1)
    assert data.shape[1] == 17 and data[-1, 0] == pytest.approx(15.0)
    assert (out / "fly_turn.png").stat().st_size > 1000
    # Bad input: a clear message and exit code 2, no traceback.
    proc = subprocess.run([sys.executable, "-m", "simmodheli", "fly", "--preset", "xcell60", "--limit-deg", "8",
                           "--out", str(out)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "theta0t = 11.1 deg is outside the actuator limit" in proc.stderr
    assert "Traceback" not in proc.stderr
