"""Property test (hypothesis, derandomized): the momentum / blade-element inflow of the main
and of the tail rotor converges in every working state the model can meet, for both presets
and both flapping models. One rotor's working state is drawn directly (edgewise speed
mu 0..0.4 in any direction, normal velocity mu_z -0.2..0.2, i.e. fast climb to fast descent
through the vortex ring and the windmill brake, for forward and reversed thrust), with the
collective from strongly negative to high and body rates up to a fast yaw; the other rotor
sees what the same rigid body gives it. derivatives and the exact Jacobian are finite (never
an INFLOW_NOT_CONVERGED SolverError), the tail rotor's thrust is the blade-element thrust at
its inflow, and the Jacobian matches central differences.
"""
import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import simmodheli as smh

HELIS = {(preset, flapping): smh.Helicopter(smh.load_preset(preset), flapping)
         for preset in ("xtreme", "xcell60") for flapping in ("dynamic", "quasi_steady")}
SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


def fl(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def _tail_geometry(p):
    """Tail rotor hub, thrust axis (body y, to starboard for an anticlockwise main rotor) and tip speed."""
    axis = np.array([0.0, 1.0 if p.mr_rotation >= 0 else -1.0, 0.0])
    return np.array([p.tr_x, p.tr_y, p.tr_z]), axis, p.mr_omega * p.tr_gear_ratio * p.tr_radius


def _tail_working_state(p, x):
    """(mu^2, mu_z) of the tail rotor at the state x (docs/model.md sec. 8)."""
    pos, axis, vtip = _tail_geometry(p)
    vt = x[0:3] + np.cross(x[3:6], pos)
    va = vt @ axis
    return (vt @ vt - va * va) / vtip ** 2, -va / vtip


@st.composite
def working_states(draw):
    key = draw(st.sampled_from(sorted(HELIS)))
    heli = HELIS[key]
    p = heli.params
    rotor = draw(st.sampled_from(["main", "tail"]))
    mu, heading, mu_z = draw(fl(0.0, 0.4)), draw(fl(-math.pi, math.pi)), draw(fl(-0.2, 0.2))
    w = np.array([draw(fl(-3.0, 3.0)), draw(fl(-3.0, 3.0)), draw(fl(-6.0, 6.0))])  # p, q, r [rad/s]
    if rotor == "main":
        # hub velocity in body axes: edgewise (mu cos, mu sin), normal mu_z (down: descent)
        vtip, hub = p.mr_omega * p.mr_radius, np.array([p.mr_hub_x, p.mr_hub_y, p.mr_hub_z])
        v_hub = vtip * np.array([mu * math.cos(heading), mu * math.sin(heading), mu_z])
    else:
        # in the tail rotor's disc plane (body x-z), mu_z along the thrust axis (from the thrust side)
        hub, axis, vtip = _tail_geometry(p)
        v_hub = vtip * (mu * np.array([math.cos(heading), 0.0, math.sin(heading)]) - mu_z * axis)
    x = np.zeros(heli.n_states)
    x[0:3] = v_hub - np.cross(w, hub)
    x[3:6] = w
    x[6], x[7] = draw(fl(-0.5, 0.5)), draw(fl(-0.5, 0.5))
    x[11] = -draw(fl(0.0, 1000.0))
    for i in range(12, heli.n_states):
        name = heli.state_names[i]
        x[i] = draw(fl(-5.0, 5.0)) if name.endswith("_dot") else draw(fl(-0.15, 0.15))
    u = np.array([draw(fl(-0.3, 0.4)), draw(fl(-0.15, 0.15)), draw(fl(-0.15, 0.15)), draw(fl(-0.5, 0.5))])
    return key, rotor, x, u


@settings(max_examples=250, **SETTINGS)
@given(working_states())
def test_inflow_converges_in_every_working_state(case):
    key, rotor, x, u = case
    heli = HELIS[key]
    p = heli.params
    xdot = heli.derivatives(x, u)  # an inflow failure would raise SolverError here
    assert np.all(np.isfinite(xdot))
    loads = heli.component_loads(x, u)
    for k in ("main_rotor_thrust_coefficient", "main_rotor_lambda0", "tail_rotor_lambda0", "tail_rotor_thrust"):
        assert math.isfinite(loads[k]), k
    # The tail rotor's thrust is its blade-element thrust at the converged inflow (sec. 8).
    mu2, mu_z = _tail_working_state(p, x)
    lam = loads["tail_rotor_lambda0"]
    sigma = p.tr_blades * p.tr_chord / (math.pi * p.tr_radius)
    ct = sigma * p.tr_lift_slope / 2 * (u[3] * (1 / 3 + mu2 / 2) + p.tr_twist * (1 + mu2) / 4 + (mu_z - lam) / 2)
    _, _, vtip = _tail_geometry(p)
    q = loads["density"] * math.pi * p.tr_radius ** 2 * vtip ** 2
    assert math.isclose(loads["tail_rotor_thrust"], q * ct, rel_tol=1e-9, abs_tol=1e-12 * q)
    A, B = heli.jacobian(x, u)
    assert np.all(np.isfinite(A)) and np.all(np.isfinite(B))


@settings(max_examples=40, **SETTINGS)
@given(working_states())
def test_exact_jacobian_in_every_working_state(case):
    """The AD Jacobian (implicit-function step through both inflow iterations) against
    central differences, columns of the body velocities, rates and inputs."""
    key, rotor, x, u = case
    heli = HELIS[key]
    # Not at the tip of the wake-skew cone: with no flow through and along the main rotor's
    # disc (|v_hub| and lambda0 both ~0, e.g. at rest with zero thrust) the Pitt-Peters
    # factor lambda0 / (V + |lambda|) is not differentiable, and the AD derivative (exact for
    # the rounding-level lambda0 there, 4e-20) holds over a neighbourhood of that size only,
    # far below any difference step.
    p = heli.params
    v_hub = x[0:3] + np.cross(x[3:6], [p.mr_hub_x, p.mr_hub_y, p.mr_hub_z])
    lam0 = heli.component_loads(x, u)["main_rotor_lambda0"]
    assume(math.hypot(np.linalg.norm(v_hub) / (p.mr_omega * p.mr_radius), lam0) > 1e-4)
    A, B = heli.jacobian(x, u)
    # steps relative to each variable's scale: velocities in m/s, rates in rad/s, inputs in rad
    for j, h in [(0, 1e-5), (1, 1e-5), (2, 1e-5), (3, 1e-6), (4, 1e-6), (5, 1e-6)]:
        e = np.zeros_like(x)
        e[j] = h
        fd = (heli.derivatives(x + e, u) - heli.derivatives(x - e, u)) / (2 * h)
        np.testing.assert_allclose(A[:, j], fd, rtol=1e-4, atol=1e-5 * max(1.0, np.abs(A).max()),
                                   err_msg=f"{key} {rotor} column {heli.state_names[j]}")
    for j in range(4):
        e = np.zeros(4)
        e[j] = 1e-7
        fd = (heli.derivatives(x, u + e) - heli.derivatives(x, u - e)) / 2e-7
        np.testing.assert_allclose(B[:, j], fd, rtol=1e-4, atol=1e-5 * max(1.0, np.abs(B).max()),
                                   err_msg=f"{key} {rotor} input {j}")
