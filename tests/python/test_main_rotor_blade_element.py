"""The assembled main rotor against an independent blade-element integration in BODY axes.

What is checked (the issue's required check, at the level of the assembled model):
``Helicopter(params, flapping="dynamic", flybar="none").component_loads(x, u)["main_rotor"]``
(force and moment at the centre of mass, body axes) and the flapping accelerations
``derivatives(x, u)[15:18]`` equal a blade-element integration over radius and azimuth,
written here from the vector kinematics of the blades in body axes, for n = 2, 3, 4 blades,
both senses of rotation, S_beta in {0, 0.2, 0.6}, advance ratios 0 ... 0.3 in random
in-plane directions (hub offset from the c.g. in x, y and z, so v_hub = v + w x r_hub),
random w, body rates, flapping, flap rates, blade pitch, twist and altitude 0 ... 1000 m.
With ``flapping="quasi_steady"`` the flapping ``component_loads()["beta"]`` must zero the
projected blade flap equation (at zero flap rates and accelerations).

The induced inflow (lambda0 and the first harmonic lambda1c, lambda1s about the
rotation-relative azimuth) and the density are taken from ``component_loads``: this file
checks the loads and the flapping at a given inflow, not the inflow iteration. (A separate
test checks that the model's lambda1c, lambda1s are the Pitt-Peters skew written in body
axes for either sense.)

Geometry, derived here for each sense s = mr_rotation (body axes x fwd, y stbd, z down):

* rotation vector Omega_vec = -s Omega e_z (s = +1: points up, anticlockwise seen from
  above); azimuth psi from the tail (-x) in the direction of rotation;
* blade radial unit vector e_r = (-cos psi, s sin psi, 0), direction of motion
  e_t = Omega_vec x e_r / Omega = (sin psi, s cos psi, 0): at psi = 90 deg the blade is at
  starboard (s = +1) or port (s = -1) and moves forward (advancing);
* flap hinge axis h = -s e_t (a positive rotation about h lifts the blade, e_r -> -e_z);
* flapped blade (small angle) e_r - beta e_z, blade normal (up) n = -e_z - beta e_r.

Blade element (per blade k at psi_k = psi + 2 pi k / n, radius r R, r in [0, 1]):

* element velocity V = v_hub + Omega_vec x rho + (p, q, 0) x (r R e_r) - r R dbeta/dt e_z,
  rho = r R (e_r - beta e_z); air velocity lambda_i Omega R e_z (induced, down), relative
  air velocity w_rel = lambda_i Omega R e_z - V; U_T = -w_rel . e_t / (Omega R),
  U_P = w_rel . n / (Omega R);
* lift F_up = a (theta U_T^2 + U_P U_T) along n, in-plane F_fwd = a (theta U_T U_P + U_P^2)
  - cd0 U_T^2 along e_t, both in units of rho (Omega R)^2 c R dr / 2;
* hub force: the sum over blades and radius, averaged over psi in [0, 2 pi);
* hub moment: the reaction on the hub of the hinge springs, sum k_beta beta_k h_k; the
  shaft torque reaction, the e_z component of sum (r R e_r) x dF (the in-plane components
  of that moment are the lift's flap moments, carried by the hinge, not the hub); plus
  r_hub x F;
* flap equation of each blade about its hinge, from the angular momentum of a rigid blade
  about the (zero offset) hinge, I_beta h . (e_b x d2e_b/dt2 |inertial) = aerodynamic
  flap moment - k_beta beta, with d2e_b/dt2 |inertial = d2e_b/dt2 |body + 2 w x de_b/dt |body
  (+ dw/dt x e_b + w x (w x e_b), dropped); the body-frame part gives
  I_beta (beta'' + Omega^2 beta), the Coriolis part is evaluated numerically as
  I_beta h . (e_r x (2 w x Omega e_t)) (= 2 s I_beta Omega w . e_r). The equations are
  projected onto (beta0, beta1c, beta1s) with the weights (1, 2 cos psi_k, 2 sin psi_k)/n
  summed over the blades and averaged over psi, which gives the multiblade accelerations.

Approximations shared with the model ON PURPOSE (docs/model.md section 16,
docs/main_rotor.md sections 1, 2 and 8), so that agreement is to quadrature accuracy:

* linear aerodynamics, small angles (angle of attack theta + U_P / U_T), no tip loss, no
  reverse flow, no root cut-out, no radial drag, no drag component along n;
* blade geometry first order in beta (e_r - beta e_z, n = -e_z - beta e_r): products of
  beta with the body rates (p, q, r) are dropped in the element velocity, and the lift's
  flap moment arm is exactly r R (computed with the orthonormal blade frame);
* the yaw rate r does not enter the blade's velocity relative to the hub (docs/model.md
  section 16: "the rotor yaw rate is not in the effective rotor speed"); it does enter
  v_hub = v + w x r_hub;
* flap equation linear in beta and the rates: no angular-acceleration terms (dw/dt), no
  w x (w x .) terms, no blade weight or hub-acceleration terms, sin(beta)cos(beta) ~ beta;
* hub loads: blade inertial forces are not in the hub force; the torque-vector tilt
  (in-plane moment of the in-plane forces of the flapped blades, eq. (12)'s N terms) is
  dropped (docs/model.md section 5);
* constant-coefficient multiblade model: the blade sum averaged over psi (also for n = 2).

Quadrature: Gauss-Legendre in r (12 nodes, exact for the polynomial integrands of degree
<= 6 here) and a uniform azimuth grid (N_PSI points, exact for the trigonometric
polynomials of degree <= 7 here).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

import simmodheli as smh

N_PSI = 32
_XG, _WG = np.polynomial.legendre.leggauss(12)
R_NODES = 0.5 * (_XG + 1.0)
R_WEIGHTS = 0.5 * _WG
PSI = 2.0 * np.pi * np.arange(N_PSI) / N_PSI

RTOL = 1e-10
MUS = (0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3)
BLADES = (2, 3, 4)
SENSES = (1, -1)
S_BETAS = (0.0, 0.2, 0.6)
TWISTS = (None, -0.12)  # None: the preset's twist (0 for the X-Treme)
HUB_XY = (0.045, -0.032)  # hub offset in x, y [m]; z from the preset

E_Z = np.array([0.0, 0.0, 1.0])
WORST = {}


def _record(kind, err):
    WORST[kind] = max(WORST.get(kind, 0.0), err)


# ----------------------------------------------------------------------------- setup
def isa_density(p, h):
    """ISA troposphere density at altitude h (docs/model.md section 11)."""
    L, Rg = 0.0065, 287.05287
    return p.sea_level_density * (1.0 - L * h / p.sea_level_temperature) ** (p.gravity / (Rg * L) - 1.0)


def make_params(n, sense, s_beta, twist, altitude):
    """X-Treme preset with n blades, the sense, a hub offset and k_beta giving s_beta at the
    altitude, and an untilted shaft: this quadrature is written in body axes (a tilted shaft
    is the same rotor in rotated axes, to rounding: tests/cpp/test_helicopter.cpp)."""
    p = smh.load_preset("xtreme")
    changes = dict(mr_blades=n, mr_rotation=sense, mr_hub_x=HUB_XY[0], mr_hub_y=HUB_XY[1],
                   mr_shaft_tilt_lon=0.0, mr_shaft_tilt_lat=0.0)
    if twist is not None:
        changes["mr_twist"] = twist
    p = p.replace(**changes)
    gamma = isa_density(p, altitude) * p.mr_chord * p.mr_lift_slope * p.mr_radius ** 4 / p.mr_flap_inertia
    k_beta = s_beta * gamma * p.mr_flap_inertia * p.mr_omega ** 2 / 8.0
    return p.replace(mr_hinge_stiffness=k_beta)


def random_case(rng, p, mu, altitude, n_states):
    """A random state (hub in-plane advance ratio mu in a random direction) and inputs."""
    VT = p.mr_omega * p.mr_radius
    r_hub = np.array([p.mr_hub_x, p.mr_hub_y, p.mr_hub_z])
    w = rng.uniform(-0.4, 0.4, 3)  # p, q, r [rad/s]
    chi = rng.uniform(0.0, 2.0 * np.pi)
    v_hub_inplane = mu * VT * np.array([np.cos(chi), np.sin(chi)])
    x = np.zeros(n_states)
    x[3:6] = w
    x[2] = rng.uniform(-1.5, 1.5)  # body w [m/s]
    x[0:2] = v_hub_inplane - np.cross(w, r_hub)[0:2]  # so that the hub moves at mu
    x[6:8] = rng.uniform(-0.2, 0.2, 2)
    x[8] = rng.uniform(-np.pi, np.pi)
    x[9:11] = rng.uniform(-50.0, 50.0, 2)
    x[11] = -altitude
    if n_states >= 18:
        x[12] = rng.uniform(0.0, 0.08)
        x[13:15] = rng.uniform(-0.05, 0.05, 2)
        x[15:18] = rng.uniform(-3.0, 3.0, 3)  # flap rates [rad/s] (beta' ~ 0.02)
    u = np.array([rng.uniform(0.03, 0.16), rng.uniform(-0.06, 0.06), rng.uniform(-0.06, 0.06),
                  rng.uniform(0.0, 0.1)])
    return x, u


# ----------------------------------------------------------------------------- blade element
def blade_frame(sense, psi):
    """e_r, e_t, h (hinge axis) of blades at azimuths psi (any shape), body axes, (..., 3)."""
    c, s = np.cos(psi), np.sin(psi)
    z = np.zeros_like(psi)
    e_r = np.stack([-c, sense * s, z], axis=-1)
    omega_vec = -sense * E_Z  # unit rotation vector
    e_t = np.cross(omega_vec, e_r)  # direction of motion of the blade
    h = -sense * e_t  # flap hinge axis: rotation about h lifts the blade (e_r -> -e_z)
    return e_r, e_t, h


def blade_element(p, x, u, lam0, lam1c, lam1s, rho, beta, dbeta_t):
    """Hub loads at the c.g. and projected flap accelerations, by blade-element quadrature.

    beta = (beta0, beta1c, beta1s) [rad], dbeta_t their time derivatives [rad/s].
    Returns a dict with force, moment (at the c.g., body axes), torque (required, N m),
    beta_ddot (multiblade accelerations, rad/s^2) and the scales for the tolerances.
    """
    s = 1.0 if p.mr_rotation >= 0 else -1.0
    n, R, c, a, cd0 = p.mr_blades, p.mr_radius, p.mr_chord, p.mr_lift_slope, p.mr_profile_drag
    Om, Ib, kb, tw = p.mr_omega, p.mr_flap_inertia, p.mr_hinge_stiffness, p.mr_twist
    VT = Om * R
    r_hub = np.array([p.mr_hub_x, p.mr_hub_y, p.mr_hub_z])
    v, w = np.asarray(x[0:3]), np.asarray(x[3:6])
    w_pq = np.array([w[0], w[1], 0.0])  # yaw rate dropped from the blade motion (shared)
    v_hub = v + np.cross(w, r_hub)

    psi_k = PSI[:, None] + 2.0 * np.pi * np.arange(n)[None, :] / n  # (Np, n)
    cs, sn = np.cos(psi_k), np.sin(psi_k)
    e_r, e_t, h = blade_frame(s, psi_k)  # (Np, n, 3)
    b0, b1c, b1s = beta
    db0, db1c, db1s = dbeta_t
    bk = b0 + b1c * cs + b1s * sn
    dbk = db0 + db1c * cs + db1s * sn + Om * (-b1c * sn + b1s * cs)  # d beta_k / dt

    # Element geometry and kinematics, (Np, n, Nr, 3).
    r = R_NODES[None, None, :, None]
    er, et = e_r[:, :, None, :], e_t[:, :, None, :]
    bb, dbb = bk[:, :, None, None], dbk[:, :, None, None]
    rho_el = r * R * (er - bb * E_Z)
    omega_vec = -s * Om * E_Z
    V_el = (v_hub + np.cross(omega_vec, rho_el) + np.cross(w_pq, r * R * er) - r * R * dbb * E_Z)
    lam_i = lam0 + R_NODES[None, None, :] * (lam1c * cs + lam1s * sn)[:, :, None]  # (Np, n, Nr)
    w_rel = lam_i[..., None] * VT * E_Z - V_el
    n_vec = -E_Z - bb * er
    UT = -np.sum(w_rel * et, axis=-1) / VT
    UP = np.sum(w_rel * n_vec, axis=-1) / VT
    rr = R_NODES[None, None, :]
    theta = u[0] + tw * rr + (u[1] * cs + u[2] * sn)[:, :, None]
    F_up = a * (theta * UT ** 2 + UP * UT)
    F_fwd = a * (theta * UT * UP + UP ** 2) - cd0 * UT ** 2
    q_el = 0.5 * rho * VT ** 2 * c * R * R_WEIGHTS[None, None, :, None]  # per quadrature node
    dF = q_el * (F_up[..., None] * n_vec + F_fwd[..., None] * et)  # (Np, n, Nr, 3)

    # Hub force and moments: blade sum, azimuth average.
    F = dF.sum(axis=(1, 2)).mean(axis=0)
    m_el = np.cross(r * R * er, dF)
    M_torque = m_el[..., 2].sum(axis=(1, 2)).mean(axis=0) * E_Z
    torque_required = -(q_el[..., 0] * rr * R * F_fwd).sum(axis=(1, 2)).mean(axis=0)
    M_spring = (kb * bk[..., None] * h).sum(axis=1).mean(axis=0)
    M_arm = np.cross(r_hub, F)
    M = M_spring + M_torque + M_arm

    # Flap equation of each blade about its hinge axis h.
    cb, sb = np.cos(bb), np.sin(bb)
    e_b = cb * er - sb * E_Z  # orthonormal blade frame: the lift's arm is exactly r R
    n_hat = -cb * E_Z - sb * er
    h_el = h[:, :, None, :]
    arm_up = np.sum(np.cross(e_b, n_hat) * h_el, axis=-1)  # = 1
    arm_fwd = np.sum(np.cross(e_b, np.broadcast_to(et, e_b.shape)) * h_el, axis=-1)  # = 0
    M_aero = (q_el[..., 0] * rr * R * (F_up * arm_up + F_fwd * arm_fwd)).sum(axis=2)  # (Np, n)
    coriolis = np.cross(w, Om * e_t)  # w x de_b/dt|body, unflapped blade
    G = Ib * np.sum(h * np.cross(e_r, 2.0 * coriolis), axis=-1)  # (Np, n)
    # I_beta (beta_k'' + Omega^2 beta_k) + G = M_aero - k_beta beta_k, and
    # beta_k'' = [b0'' + b1c'' cos + b1s'' sin] + rot, the part from the rotation of psi_k:
    rot = 2.0 * Om * (-db1c * sn + db1s * cs) - Om ** 2 * (b1c * cs + b1s * sn)
    pieces = {
        "aero": M_aero / Ib,
        "spring_centrifugal": -(kb / Ib + Om ** 2) * bk,
        "gyroscopic": -G / Ib,
        "rotation": -rot,
    }
    weights = np.stack([np.ones_like(cs), 2.0 * cs, 2.0 * sn])  # (3, Np, n)

    def project(f):
        return (weights * f[None]).sum(axis=2).mean(axis=1) / n

    proj = {k: project(f) for k, f in pieces.items()}
    beta_ddot = sum(proj.values())
    return {
        "force": F,
        "moment": M,
        "torque": torque_required,
        "torque_moment": M_torque,
        "beta_ddot": beta_ddot,
        # |F| floored at a tenth of the blades' summed load magnitude (near-zero thrust)
        "force_scale": max(np.linalg.norm(F), 0.1 * np.linalg.norm(dF, axis=-1).sum(axis=(1, 2)).mean()),
        "moment_scale": np.linalg.norm(M_spring) + np.linalg.norm(M_torque) + np.linalg.norm(M_arm),
        "flap_scale": sum(np.linalg.norm(v_) for v_ in proj.values()),
        "arms": (arm_up, arm_fwd),
        "v_hub": v_hub,
    }


# ----------------------------------------------------------------------------- geometry
@pytest.mark.parametrize("sense", SENSES)
def test_blade_frame_sense(sense):
    """The derived frame: e_t = Omega_vec x e_r, advancing side, hinge axis lifts the blade."""
    psi = np.linspace(0.0, 2.0 * np.pi, 13)
    e_r, e_t, h = blade_frame(sense, psi)
    # Anticlockwise seen from above (looking along +z, down) for sense +1: at psi = 90 deg
    # the blade points to starboard; clockwise: to port. It moves forward there.
    er90, et90, _ = blade_frame(sense, np.array(np.pi / 2))
    np.testing.assert_allclose(er90, [0.0, sense, 0.0], atol=1e-15)
    np.testing.assert_allclose(et90, [1.0, 0.0, 0.0], atol=1e-15)
    # d e_r / d psi = e_t (psi grows in the direction of rotation).
    d = 1e-6
    e_rp, _, _ = blade_frame(sense, psi + d)
    e_rm, _, _ = blade_frame(sense, psi - d)
    np.testing.assert_allclose((e_rp - e_rm) / (2 * d), e_t, atol=1e-9)
    # Seen from above (z down, so the view is the x-(-y) plane): the angle of the blade,
    # atan2(-y, x), increases with psi for an anticlockwise rotor.
    ang = np.unwrap(np.arctan2(-e_r[:, 1], e_r[:, 0]))
    assert np.all(np.sign(np.diff(ang)) == sense)
    # A small rotation about h by beta takes e_r to e_r - beta e_z (the blade lifts).
    beta = 1e-7
    np.testing.assert_allclose(e_r + beta * np.cross(h, e_r), e_r - beta * E_Z, atol=1e-20)
    # Coriolis moment about the hinge, h . (e_r x 2 w x Omega e_t) / Omega = 2 s (w . e_r):
    # the flap equation reads beta'' + lambda_beta^2 beta = M_aero / (I_beta Omega^2)
    # + 2 (s pbar cos psi - qbar sin psi); the yaw rate gives no first-order term.
    for w in ([0.3, 0.0, 0.0], [0.0, -0.2, 0.0], [0.0, 0.0, 0.7], [0.1, 0.25, -0.4]):
        w = np.array(w)
        g = np.sum(h * np.cross(e_r, 2.0 * np.cross(w, e_t)), axis=-1)
        np.testing.assert_allclose(-g, 2.0 * (sense * w[0] * np.cos(psi) - w[1] * np.sin(psi)), atol=1e-15)


# ----------------------------------------------------------------------------- cases
def _cases():
    for n in BLADES:
        for sense in SENSES:
            for s_beta in S_BETAS:
                for twist in TWISTS:
                    yield n, sense, s_beta, twist


def _id(case):
    n, sense, s_beta, twist = case
    return f"n{n}-{'ccw' if sense > 0 else 'cw'}-Sb{s_beta}-tw{'preset' if twist is None else twist}"


CASES = list(_cases())


def _seed(n, sense, s_beta, twist, extra=0):
    return 1000 * n + 100 * (sense > 0) + int(round(10 * s_beta)) + (0 if twist is None else 7) + 31 * extra


@pytest.mark.parametrize("case", CASES, ids=_id)
def test_dynamic_loads_and_flapping(case):
    """Dynamic flapping: hub force, moment, torque and beta accelerations vs blade element."""
    n, sense, s_beta, twist = case
    rng = np.random.default_rng(_seed(*case))
    for mu in MUS:
        altitude = rng.uniform(0.0, 1000.0)
        p = make_params(n, sense, s_beta, twist, altitude)
        heli = smh.Helicopter(p, flapping="dynamic", flybar="none")
        x, u = random_case(rng, p, mu, altitude, heli.n_states)
        cl = heli.component_loads(x, u)
        xdot = heli.derivatives(x, u)
        rho = cl["density"]
        gamma = rho * p.mr_chord * p.mr_lift_slope * p.mr_radius ** 4 / p.mr_flap_inertia
        lb2 = 1.0 + p.mr_hinge_stiffness / (p.mr_flap_inertia * p.mr_omega ** 2)
        assert abs(8.0 * (lb2 - 1.0) / gamma - s_beta) < 1e-6 * max(1.0, s_beta)
        np.testing.assert_allclose(cl["beta"], x[12:15], rtol=0, atol=0)
        np.testing.assert_allclose(cl["blade_cyclic"], u[1:3], rtol=0, atol=0)
        ref = blade_element(p, x, u, cl["main_rotor_lambda0"], cl["main_rotor_lambda1c"],
                            cl["main_rotor_lambda1s"], rho, x[12:15], x[15:18])
        mu_hub = np.hypot(*ref["v_hub"][:2]) / (p.mr_omega * p.mr_radius)
        assert abs(mu_hub - mu) < 1e-12
        np.testing.assert_allclose(ref["arms"][0], 1.0, rtol=0, atol=1e-14)
        np.testing.assert_allclose(ref["arms"][1], 0.0, rtol=0, atol=1e-14)
        where = f"mu={mu}, n={n}, sense={sense}, S_beta={s_beta}, twist={p.mr_twist}, x={x.tolist()}, u={u.tolist()}"

        ef = np.linalg.norm(cl["main_rotor"]["force"] - ref["force"]) / ref["force_scale"]
        em = np.linalg.norm(cl["main_rotor"]["moment"] - ref["moment"]) / ref["moment_scale"]
        eq = abs(cl["main_rotor_torque"] - ref["torque"]) / abs(ref["torque"])
        eb = np.linalg.norm(xdot[15:18] - ref["beta_ddot"]) / ref["flap_scale"]
        _record("force", ef)
        _record("moment", em)
        _record("torque", eq)
        _record("flapping", eb)
        assert ef < RTOL, f"force {cl['main_rotor']['force']} vs {ref['force']} ({ef:.2e}); {where}"
        assert em < RTOL, f"moment {cl['main_rotor']['moment']} vs {ref['moment']} ({em:.2e}); {where}"
        assert eq < RTOL, f"torque {cl['main_rotor_torque']} vs {ref['torque']} ({eq:.2e}); {where}"
        # Shaft torque reaction on the fuselage: +Q about z for anticlockwise, -Q clockwise.
        np.testing.assert_allclose(ref["torque_moment"], [0.0, 0.0, sense * ref["torque"]],
                                   rtol=1e-13, atol=1e-13 * abs(ref["torque"]))
        assert eb < RTOL, f"beta'' {xdot[15:18]} vs {ref['beta_ddot']} ({eb:.2e}); {where}"
        np.testing.assert_array_equal(xdot[12:15], x[15:18])


@pytest.mark.parametrize("case", CASES, ids=_id)
def test_quasi_steady_flapping_zeroes_flap_equation(case):
    """Quasi-steady: component_loads()['beta'] zeroes the projected blade flap equation."""
    n, sense, s_beta, twist = case
    rng = np.random.default_rng(_seed(*case, extra=1))
    for mu in MUS:
        altitude = rng.uniform(0.0, 1000.0)
        p = make_params(n, sense, s_beta, twist, altitude)
        heli = smh.Helicopter(p, flapping="quasi_steady", flybar="none")
        x, u = random_case(rng, p, mu, altitude, heli.n_states)
        cl = heli.component_loads(x, u)
        beta = np.asarray(cl["beta"])
        ref = blade_element(p, x, u, cl["main_rotor_lambda0"], cl["main_rotor_lambda1c"],
                            cl["main_rotor_lambda1s"], cl["density"], beta, np.zeros(3))
        where = f"mu={mu}, n={n}, sense={sense}, S_beta={s_beta}, beta={beta.tolist()}, x={x.tolist()}, u={u.tolist()}"
        eb = np.linalg.norm(ref["beta_ddot"]) / ref["flap_scale"]
        ef = np.linalg.norm(cl["main_rotor"]["force"] - ref["force"]) / ref["force_scale"]
        em = np.linalg.norm(cl["main_rotor"]["moment"] - ref["moment"]) / ref["moment_scale"]
        _record("qs_flapping_residual", eb)
        _record("qs_force", ef)
        _record("qs_moment", em)
        assert eb < RTOL, f"flap residual {ref['beta_ddot']} ({eb:.2e}); {where}"
        assert ef < RTOL, f"force {cl['main_rotor']['force']} vs {ref['force']} ({ef:.2e}); {where}"
        assert em < RTOL, f"moment {cl['main_rotor']['moment']} vs {ref['moment']} ({em:.2e}); {where}"


@pytest.mark.parametrize("sense", SENSES)
def test_wake_skew_inflow_in_body_axes(sense):
    """The model's lambda1c, lambda1s are the Pitt-Peters skew written in body axes:
    lambda_i = lambda0 + r K (-v_hub,inplane . e_r)/(Omega R), K = (15 pi/32) lambda0 /
    (V + |lambda0 - mu_z|), harmonics about the rotation-relative azimuth of e_r."""
    rng = np.random.default_rng(77 + sense)
    for mu in MUS:
        altitude = rng.uniform(0.0, 1000.0)
        p = make_params(3, sense, 0.2, None, altitude)
        heli = smh.Helicopter(p, flapping="dynamic", flybar="none")
        x, u = random_case(rng, p, mu, altitude, heli.n_states)
        cl = heli.component_loads(x, u)
        VT = p.mr_omega * p.mr_radius
        v_hub = x[0:3] + np.cross(x[3:6], [p.mr_hub_x, p.mr_hub_y, p.mr_hub_z])
        lam0, mu_z = cl["main_rotor_lambda0"], v_hub[2] / VT
        V = math.sqrt((v_hub[0] ** 2 + v_hub[1] ** 2) / VT ** 2 + (lam0 - mu_z) ** 2)
        K = (15.0 * math.pi / 32.0) * lam0 / (V + abs(lam0 - mu_z))
        e_r, _, _ = blade_frame(sense, PSI)
        skew = K * (-(e_r @ np.array([v_hub[0], v_hub[1], 0.0]))) / VT  # per unit r
        l1c, l1s = 2.0 * np.mean(skew * np.cos(PSI)), 2.0 * np.mean(skew * np.sin(PSI))
        scale = abs(K) * mu + 1e-300
        assert abs(cl["main_rotor_lambda1c"] - l1c) <= 1e-13 * scale + 1e-300
        assert abs(cl["main_rotor_lambda1s"] - l1s) <= 1e-13 * scale + 1e-300


def test_zz_report_worst_errors():
    """Prints the worst relative errors seen (run with -s to see them: captured otherwise,
    so that the suite's output has no stray lines)."""
    print("\nblade-element worst relative errors:", ", ".join(f"{k} {v:.1e}" for k, v in sorted(WORST.items())))
