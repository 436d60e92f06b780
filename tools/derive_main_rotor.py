#!/usr/bin/env python3
"""Derive the main rotor's closed-form flapping matrices and hub loads (harmonic balance)
and write them out as generated C++: cpp/include/simmodheli/components/detail/main_rotor_closed_form.hpp
(the model's hub-axes and flybar forms) and bindings/main_rotor_closed_form_wind.hpp (the hub-wind
axes forms, which only the tests use, through the bindings' closed_form module).

Developer tool only: needs sympy, which is NOT a dependency of the simmodheli package; the version
pinned in pyproject.toml's test extra (written into the headers' banner; another version refuses
to write). tests/python/test_closed_form_fresh.py regenerates into a temporary folder and compares.

    .venv/bin/python tools/derive_main_rotor.py              # derive, check, write the headers
    .venv/bin/python tools/derive_main_rotor.py --check      # derive and check only
    .venv/bin/python tools/derive_main_rotor.py --root DIR   # write them under DIR instead

Conventions (docs/main_rotor.md): rigid centre-spring blade, linear aerodynamics, linear
twist, no hinge offset, no root cut-out or tip loss, no reverse flow; rotor anticlockwise
seen from above, azimuth psi from the tail in the direction of rotation; hub-wind axes
x forward (mu >= 0 along x), y starboard, z down; normalised radius r in [0, 1].

Also generated: the same rotor in HUB axes (flap_matrices_hub, hub_loads_hub; polynomial in
mu_x, mu_y, docs/main_rotor.md section 8) and the teetering flybar's cyclic flapping
matrices in hub axes (flybar_matrices_hub, docs/flybar.md).
"""
from __future__ import annotations

import argparse
import itertools
import re
import sys
from pathlib import Path

import sympy as sp
from sympy.printing.cxx import CXX17CodePrinter

ROOT = Path(__file__).resolve().parents[1]
# The generated headers, relative to the repository: the model's (hub axes, flybar) and the
# wind-axes forms that only the tests use (through the bindings' closed_form module).
HEADER = Path("cpp/include/simmodheli/components/detail/main_rotor_closed_form.hpp")
WIND_HEADER = Path("bindings/main_rotor_closed_form_wind.hpp")
MAX_PYPROJECT_BYTES = 1 << 20


def pinned_sympy(root: Path = ROOT) -> str:
    """The sympy version pinned in pyproject.toml's test extra ("sympy==X")."""
    text = (root / "pyproject.toml").open("rb").read(MAX_PYPROJECT_BYTES).decode("utf-8")
    pins = re.findall(r'"sympy==([^"]+)"', text)
    if len(pins) != 1:
        raise SystemExit(f"derive_main_rotor.py: expected one sympy==X pin in pyproject.toml, found {pins}")
    return pins[0]

# ----------------------------------------------------------------------------- symbols
psi, r = sp.symbols("psi r", real=True)
s, c = sp.symbols("s c", real=True)  # sin(psi), cos(psi) as polynomial variables
mu, mu_z, lambda0, lambda1c, lambda1s, pbar, qbar = sp.symbols(
    "mu mu_z lambda0 lambda1c lambda1s pbar qbar", real=True)
theta0, theta1c, theta1s, theta_tw = sp.symbols("theta0 theta1c theta1s theta_tw", real=True)
gamma, lambda_beta2 = sp.symbols("gamma lambda_beta2", positive=True)
beta0, beta1c, beta1s = sp.symbols("beta0 beta1c beta1s", real=True)
dbeta0, dbeta1c, dbeta1s = sp.symbols("dbeta0 dbeta1c dbeta1s", real=True)
ddbeta0, ddbeta1c, ddbeta1s = sp.symbols("ddbeta0 ddbeta1c ddbeta1s", real=True)
sigma, lift_slope, cd0 = sp.symbols("sigma lift_slope cd0", positive=True)

THETA = [theta0, theta1c, theta1s, theta_tw]
OMEGA = [pbar, qbar]
LAMBDA = [mu_z, lambda0, lambda1c, lambda1s]
BETA = [beta0, beta1c, beta1s]
DBETA = [dbeta0, dbeta1c, dbeta1s]
DDBETA = [ddbeta0, ddbeta1c, ddbeta1s]


# ----------------------------------------------------------------------------- helpers
def _dfact(k: int) -> int:
    out = 1
    while k > 1:
        out *= k
        k -= 2
    return out


def azimuth_average(expr):
    """(1/2pi) int_0^2pi expr dpsi for a polynomial in s = sin psi, c = cos psi (exact)."""
    poly = sp.Poly(sp.expand(expr), s, c)
    total = sp.Integer(0)
    for (i, j), coeff in poly.terms():
        if i % 2 or j % 2:
            continue
        total += coeff * sp.Rational(_dfact(i - 1) * _dfact(j - 1), _dfact(i + j))
    return sp.expand(total)


def radial_integral(expr):
    """int_0^1 expr dr for a polynomial in r (exact)."""
    poly = sp.Poly(sp.expand(expr), r)
    return sp.expand(sum(coeff / (k[0] + 1) for k, coeff in poly.terms()))


def project(expr):
    """Harmonic balance rows (coning, cos, sin): (1, 2 cos psi, 2 sin psi) / (2 pi) projection."""
    return [azimuth_average(expr), 2 * azimuth_average(expr * c), 2 * azimuth_average(expr * s)]


# ----------------------------------------------------------------------------- kinematics
# Multiblade coordinates beta0, beta1c, beta1s (functions of time); ' = d/dpsi = d/(Omega t).
# Rotating-frame flapping of the blade at azimuth psi and its azimuth derivatives:
beta_rot = beta0 + beta1c * c + beta1s * s
dbeta_rot = dbeta0 + (dbeta1c + beta1s) * c + (dbeta1s - beta1c) * s
ddbeta_rot = (ddbeta0 + (ddbeta1c + 2 * dbeta1s - beta1c) * c
              + (ddbeta1s - 2 * dbeta1c - beta1s) * s)

theta = theta0 + theta_tw * r + theta1c * c + theta1s * s
U_T = r + mu * s
U_P = (mu_z - lambda0 - r * (lambda1c * c + lambda1s * s) + r * (pbar * s + qbar * c)
       - r * dbeta_rot - mu * beta_rot * c)
gyro = 2 * (pbar * c - qbar * s)

# Non-dimensional lift and in-plane (direction of rotation) force per unit span, both
# divided by (1/2) rho (Omega R)^2 c R:
lift = lift_slope * (theta * U_T**2 + U_P * U_T)
fwd = lift_slope * (theta * U_T * U_P + U_P**2) - cd0 * U_T**2


def derive_flapping(U_T=U_T, U_P=U_P):
    """Single-blade flap equation, projected; returns the matrices and the projected residual."""
    # beta'' + lambda_beta^2 beta = (gamma/2) int_0^1 r (theta U_T^2 + U_P U_T) dr + gyro
    aero = radial_integral(r * (theta * U_T**2 + U_P * U_T))
    residual = ddbeta_rot + lambda_beta2 * beta_rot - gamma / 2 * aero - gyro
    P = [sp.expand(x) for x in project(residual)]

    def jac(vars_):
        return sp.Matrix([[sp.diff(Pi, v) for v in vars_] for Pi in P])

    M = jac(DDBETA)
    C = jac(DBETA)
    K = jac(BETA)
    k8 = -8 / gamma
    B_theta = (k8 * jac(THETA)).applyfunc(sp.expand)
    B_omega = (k8 * jac(OMEGA)).applyfunc(sp.expand)
    B_lambda = (k8 * jac(LAMBDA)).applyfunc(sp.expand)
    # the projected residual must be exactly linear in all these variables
    allv = DDBETA + DBETA + BETA + THETA + OMEGA + LAMBDA
    rebuilt = (M * sp.Matrix(DDBETA) + C * sp.Matrix(DBETA) + K * sp.Matrix(BETA)
               - gamma / 8 * (B_theta * sp.Matrix(THETA) + B_omega * sp.Matrix(OMEGA)
                              + B_lambda * sp.Matrix(LAMBDA)))
    assert all(sp.expand(rebuilt[i] - P[i]) == 0 for i in range(3)), "residual not linear"
    assert M == sp.eye(3), M
    del allv
    return dict(C=C, K=K, B_theta=B_theta, B_omega=B_omega, B_lambda=B_lambda)


def derive_hub_loads(U_T=U_T, U_P=U_P):
    """Exact multiblade (n x azimuth average) hub loads as coefficients CX, CY, CT, CQ."""
    lift = lift_slope * (theta * U_T**2 + U_P * U_T)
    fwd = lift_slope * (theta * U_T * U_P + U_P**2) - cd0 * U_T**2
    # Hub force of one blade / ((1/2) rho (Omega R)^2 c R) =
    #   int [ lift * (-e_z - beta e_r) + fwd * e_t ] dr,  e_r = (-cos, sin, 0), e_t = (sin, cos, 0)
    # n blades, averaged, over rho pi R^2 (Omega R)^2  ->  factor n c/(2 pi R) = sigma/2.
    half = sigma / 2
    fx = lift * beta_rot * c + fwd * s
    fy = -lift * beta_rot * s + fwd * c
    fz_up = lift
    q = -r * fwd
    out = {}
    for name, f in (("CX", fx), ("CY", fy), ("CT", fz_up), ("CQ", q)):
        out[name] = sp.expand(half * azimuth_average(radial_integral(f)))
    return out


# ----------------------------------------------------------------------------- hub axes
# Hub (shaft) axes: x forward, y starboard, z down; mu_x = u_hub/(Omega R), mu_y = v_hub/(Omega R).
# Blade element velocity relative to the air, derived from the hub velocity (mu_x, mu_y, mu_z),
# the body rates, the flapping and the induced inflow lambda_i (positive down):
#   air velocity relative to the element  w = lambda_i e_z - V_hub - omega x (r e_r) - r beta' (-e_z)
#   U_T = -w . e_t = r + mu_x sin psi + mu_y cos psi
#   U_P =  w . n,  n = -e_z - beta e_r (normal of the flapped blade, up)
#       = mu_z - lambda_i + r (pbar sin psi + qbar cos psi) - r beta' + beta V_hub . e_r,
#   V_hub . e_r = -(mu_x cos psi - mu_y sin psi).
mu_x, mu_y = sp.symbols("mu_x mu_y", real=True)


def hub_velocities(beta_rot_, dbeta_rot_):
    U_T_ = r + mu_x * s + mu_y * c
    U_P_ = (mu_z - lambda0 - r * (lambda1c * c + lambda1s * s) + r * (pbar * s + qbar * c)
            - r * dbeta_rot_ - beta_rot_ * (mu_x * c - mu_y * s))
    return U_T_, U_P_


U_T_HUB, U_P_HUB = hub_velocities(beta_rot, dbeta_rot)


def _check_hub_velocity_derivation():
    """U_T, U_P of the hub axes from the vector algebra (small flapping, first order in beta)."""
    e_r = sp.Matrix([-c, s, 0])
    e_t = sp.Matrix([s, c, 0])
    e_z = sp.Matrix([0, 0, 1])
    V = sp.Matrix([mu_x, mu_y, mu_z])
    om = sp.Matrix([pbar, qbar, 0])
    lam_i = lambda0 + r * (lambda1c * c + lambda1s * s)
    b, db = sp.symbols("b db", real=True)
    pos = r * (e_r - b * e_z)  # flapped blade element (up = -z)
    v_el = V + om.cross(pos) + r * db * (-e_z)  # earth velocity of the element (in-plane rotation
    v_el = v_el + e_t * r                       # Omega x r e_r = r e_t, normalised)
    w = lam_i * e_z - v_el
    n = -e_z - b * e_r
    UT = sp.expand(-(w.T * e_t)[0])
    UP = sp.expand((w.T * n)[0])
    # keep first order in the flapping (b, db) and drop b*(rates) products (second order)
    UP1 = sp.expand(UP.subs({b: sp.Symbol("eps") * b, db: sp.Symbol("eps") * db}))
    UP1 = sp.expand(UP1.coeff(sp.Symbol("eps"), 0) + sp.Symbol("eps") * UP1.coeff(sp.Symbol("eps"), 1))
    UP1 = UP1.subs(sp.Symbol("eps"), 1)
    # drop b*omega (product of two small perturbations of the in-plane kinematics)
    UP1 = sp.expand(UP1 - sp.expand(UP1).coeff(pbar).coeff(b) * pbar * b
                    - sp.expand(UP1).coeff(qbar).coeff(b) * qbar * b)
    UT0 = sp.expand(UT.subs({b: 0}))
    ref_T, ref_P = hub_velocities(b, db)
    unit = {c**2: 1 - s**2}
    ok_T = sp.expand(sp.expand(UT0 - ref_T).subs(unit)) == 0
    ok_P = sp.expand(sp.expand(UP1 - ref_P).subs(unit)) == 0
    return ok_T and ok_P, (UT0, UP1)


def derive_flapping_hub():
    return derive_flapping(U_T_HUB, U_P_HUB)


def derive_hub_loads_hub():
    return derive_hub_loads(U_T_HUB, U_P_HUB)


# The hub loads as the model evaluates them: U_P = up0(psi) + r up1(psi), up0 with harmonics
# 0..2 (the flapping times the in-plane velocity), up1 with 0..1 (eight numbers); the loads
# are polynomials in these, mu_x, mu_y, the pitch and the flapping with a fifth of the terms
# they have in the 21 inputs, evaluated by Horner's scheme (a third of the operations).
UP_SYMS = sp.symbols("up0 up0c up0s up0c2 up0s2 up1 up1c up1s", real=True)
_cos2, _sin2 = c**2 - s**2, 2 * s * c


def up_harmonics():
    """{symbol of UP_SYMS: its value in the inputs}, the harmonics of U_P_HUB (exact)."""
    poly = sp.Poly(sp.expand(U_P_HUB), r)
    assert poly.degree() <= 1, poly
    p0, p1 = poly.coeff_monomial(1), poly.coeff_monomial(r)
    vals = [azimuth_average(p0), 2 * azimuth_average(p0 * c), 2 * azimuth_average(p0 * s),
            2 * azimuth_average(p0 * _cos2), 2 * azimuth_average(p0 * _sin2),
            azimuth_average(p1), 2 * azimuth_average(p1 * c), 2 * azimuth_average(p1 * s)]
    return dict(zip(UP_SYMS, [sp.expand(v) for v in vals]))


def up_in_harmonics():
    """U_P written in the harmonics' symbols."""
    u0, u0c, u0s, u0c2, u0s2, u1, u1c, u1s = UP_SYMS
    return u0 + u0c * c + u0s * s + u0c2 * _cos2 + u0s2 * _sin2 + r * (u1 + u1c * c + u1s * s)


def derive_hub_loads_in_harmonics():
    """hub_loads_hub's CX, CY, CT, CQ in the harmonics of U_P (and mu_x, mu_y, pitch, flapping)."""
    return derive_hub_loads(U_T_HUB, up_in_harmonics())


# Horner's scheme in this order of the variables (the fewest operations of those tried).
HORNER_ORDER = [beta0, beta1c, beta1s, *UP_SYMS, theta0, theta1c, theta1s, theta_tw, mu_x, mu_y]


def horner_loads(hub_u):
    """(lhs, expr): sigma (lift_slope A + cd0 D) with A and D in Horner's scheme."""
    from sympy.polys.polyfuncs import horner
    out = []
    for name in ("CX", "CY", "CT", "CQ"):
        e = sp.expand(hub_u[name] / sigma)
        A = e.coeff(lift_slope)
        D = sp.expand(e - A * lift_slope)
        D_cd0 = D.coeff(cd0)
        assert sp.expand(D - D_cd0 * cd0) == 0 and sigma not in e.free_symbols, name
        out.append((f"out.{name}", sigma * (lift_slope * horner(sp.Poly(A, *HORNER_ORDER))
                                            + cd0 * horner(sp.Poly(D_cd0, *HORNER_ORDER)))))
    return out


def flap_forcing(flap_h):
    """(lhs, expr) of flap_forcing_hub: (gamma/8) (B_theta theta + B_omega omega + B_lambda lambda)."""
    F = gamma / 8 * (flap_h["B_theta"] * sp.Matrix(THETA) + flap_h["B_omega"] * sp.Matrix(OMEGA)
                     + flap_h["B_lambda"] * sp.Matrix(LAMBDA))
    return [(f"out[{i}]", sp.collect(sp.expand(F[i]), gamma)) for i in range(3)]


def thrust_inflow_coefficients(hub_h):
    """[C_T at zero inflow, dC_T/dlambda0, dC_T/dlambda1c, dC_T/dlambda1s] of hub_loads_hub."""
    ct = hub_h["CT"]
    zero = {lambda0: 0, lambda1c: 0, lambda1s: 0}
    return [sp.expand(ct.subs(zero))] + [sp.expand(sp.diff(ct, v)) for v in (lambda0, lambda1c, lambda1s)]


# ----------------------------------------------------------------------------- flybar
# Teetering two-paddle bar turning at Omega, paddles from r1 to r2 (units of the main rotor R),
# pitch theta_f = sc cos psi_f + ss sin psi_f, no spring, no coning, no hinge offset.
# Bar flapping b(psi_f) = b1c cos psi_f + b1s sin psi_f (paddle at psi_f; the opposite paddle
# at psi_f + pi has -b = b(psi_f + pi), so both paddles obey the same single-blade function and
# the teetering equation's first harmonics are those of one paddle's flap equation):
#   b'' + b = (gamma_f/8) int_{r1}^{r2} r (theta_f U_T^2 + U_P U_T) dr / ((r2^4 - r1^4)/4)
#             + 2 (pbar cos psi_f - qbar sin psi_f)
# gamma_f = rho c_f a_f (R2^4 - R1^4) / I_beta_f (paper eq. (23)).
sc, ss = sp.symbols("sc ss", real=True)
gamma_f = sp.Symbol("gamma_f", positive=True)
r1, r2 = sp.symbols("r1 r2", positive=True)
b1c, b1s, db1c, db1s, ddb1c, ddb1s = sp.symbols("b1c b1s db1c db1s ddb1c ddb1s", real=True)
FB = [b1c, b1s]
FDB = [db1c, db1s]
FDDB = [ddb1c, ddb1s]
THETA_F = [sc, ss]
kappa2 = (r2**2 - r1**2) / (r2**4 - r1**4)  # paper eq. (22), R = 1


def radial_integral_span(expr, a, b_):
    poly = sp.Poly(sp.expand(expr), r)
    return sp.expand(sum(coeff * (b_**(k[0] + 1) - a**(k[0] + 1)) / (k[0] + 1)
                         for k, coeff in poly.terms()))


def derive_flybar():
    bar = b1c * c + b1s * s
    dbar = (db1c + b1s) * c + (db1s - b1c) * s
    ddbar = (ddb1c + 2 * db1s - b1c) * c + (ddb1s - 2 * db1c - b1s) * s
    UT, UP = hub_velocities(bar, dbar)
    th = sc * c + ss * s
    aero = radial_integral_span(r * (th * UT**2 + UP * UT), r1, r2)
    norm = (r2**4 - r1**4) / 4
    gyro = 2 * (pbar * c - qbar * s)
    # residual times norm (keeps the projection polynomial); divided out below
    res_n = (ddbar + bar - gyro) * norm - gamma_f / 8 * aero
    P = [sp.expand(x) for x in project(res_n)[1:]]

    def jac(vars_):
        return sp.Matrix([[sp.cancel(sp.diff(Pi, v) / norm) for v in vars_] for Pi in P])

    M = jac(FDDB)
    assert M == sp.eye(2), M
    k8 = -8 / gamma_f
    out = dict(C=jac(FDB), K=jac(FB), B_theta=(k8 * jac(THETA_F)).applyfunc(sp.cancel),
               B_omega=(k8 * jac(OMEGA)).applyfunc(sp.cancel),
               B_lambda=(k8 * jac(LAMBDA)).applyfunc(sp.cancel))
    rebuilt = (norm * (M * sp.Matrix(FDDB) + out["C"] * sp.Matrix(FDB) + out["K"] * sp.Matrix(FB)
               - gamma_f / 8 * (out["B_theta"] * sp.Matrix(THETA_F)
                                + out["B_omega"] * sp.Matrix(OMEGA)
                                + out["B_lambda"] * sp.Matrix(LAMBDA))))
    assert all(sp.expand(sp.cancel(rebuilt[i]) - P[i]) == 0 for i in range(2)), "not linear"
    return out


# ----------------------------------------------------------------------------- checks
def model_md_matrices():
    """The matrices printed in /work/shared/MODEL.md section 2 (twist-free)."""
    S_beta = 8 * (lambda_beta2 - 1) / gamma
    g8 = gamma / 8
    R = sp.Rational
    C = sp.Matrix([[g8, 0, gamma * mu / 12], [0, g8, 2], [gamma * mu / 6, -2, g8]])
    K = sp.Matrix([[lambda_beta2, 0, 0],
                   [gamma * mu / 6, g8 * S_beta, g8 * (1 + mu**2 / 2)],
                   [0, -g8 * (1 - mu**2 / 2), g8 * S_beta]])
    B_theta = sp.Matrix([[1 + mu**2, 0, R(4, 3) * mu], [0, 1 + mu**2 / 2, 0],
                         [R(8, 3) * mu, 0, 1 + R(3, 2) * mu**2]])
    B_omega = sp.Matrix([[R(2, 3) * mu, 0], [16 / gamma, 1], [1, -16 / gamma]])
    B_lambda = sp.Matrix([[R(4, 3), -R(4, 3), 0, -R(2, 3) * mu], [0, 0, -1, 0],
                          [2 * mu, -2 * mu, 0, -1]])
    return dict(C=C, K=K, B_theta=B_theta, B_omega=B_omega, B_lambda=B_lambda)


def run_checks(flap, hub, verbose=True):
    ok = True

    def report(name, cond, detail=""):
        nonlocal ok
        ok &= bool(cond)
        if verbose:
            print(f"[{'ok' if cond else 'FAIL'}] {name}{(': ' + detail) if detail else ''}")

    ref = model_md_matrices()
    for k, Mref in ref.items():
        M = flap[k]
        if k == "B_theta":
            M = M[:, :3]
        diff = (M - Mref).applyfunc(sp.simplify)
        report(f"{k} == MODEL.md (theta_tw = 0)", diff == sp.zeros(*diff.shape),
               "" if diff == sp.zeros(*diff.shape) else str(diff))

    # eq. (10): mu = 0, S_beta = 0 (lambda_beta^2 = 1), quasi-steady K beta = (gamma/8)(...)
    sub = {mu: 0, lambda_beta2: 1}
    K0 = flap["K"].subs(sub)
    rhs = gamma / 8 * (flap["B_theta"].subs(sub) * sp.Matrix(THETA)
                       + flap["B_omega"].subs(sub) * sp.Matrix(OMEGA)
                       + flap["B_lambda"].subs(sub) * sp.Matrix(LAMBDA))
    beta_qs = (K0.inv() * rhs).applyfunc(sp.expand)
    eq10 = sp.Matrix([
        gamma / 8 * (theta0 + sp.Rational(4, 3) * mu_z - sp.Rational(4, 3) * lambda0),
        -theta1s - pbar + 16 / gamma * qbar + lambda1s,
        theta1c + 16 / gamma * pbar + qbar - lambda1c])
    d = (beta_qs.subs(theta_tw, 0) - eq10).applyfunc(sp.simplify)
    report("quasi-steady mu=0, S_beta=0 solution == eq. (10) (theta_tw = 0)",
           d == sp.zeros(3, 1), str(beta_qs.T))
    if verbose:
        print("      with twist: beta0 =", sp.factor(beta_qs[0]))

    # determinant of the cyclic block of K, divided by (gamma/8)^2
    S_beta = sp.Symbol("S_beta")
    Kc = flap["K"][1:, 1:].subs(lambda_beta2, 1 + gamma * S_beta / 8)
    det = sp.expand(Kc.det() / (gamma / 8) ** 2)
    report("det(cyclic block of K)/(gamma/8)^2 == S_beta^2 + 1 - mu^4/4",
           sp.simplify(det - (S_beta**2 + 1 - mu**4 / 4)) == 0, str(det))

    # classic hover checks: mu = 0, uniform inflow, no rates, no cyclic, no flapping
    hover = {v: 0 for v in [mu, lambda1c, lambda1s, pbar, qbar, theta1c, theta1s]
             + BETA + DBETA}
    CT = hub["CT"].subs(hover)
    CT_classic = sigma * lift_slope / 2 * (theta0 / 3 + theta_tw / 4 + (mu_z - lambda0) / 2)
    report("hover CT == (sigma a/2)(theta0/3 + theta_tw/4 + (mu_z - lambda0)/2)",
           sp.simplify(CT - CT_classic) == 0, str(sp.factor(CT)))
    CQ = hub["CQ"].subs(hover)
    CQ_classic = (lambda0 - mu_z) * CT_classic + sigma * cd0 / 8
    report("hover CQ == (lambda0 - mu_z) CT + sigma cd0/8",
           sp.simplify(CQ - CQ_classic) == 0, str(sp.collect(CQ, cd0)))
    report("hover CX == CY == 0",
           hub["CX"].subs(hover) == 0 and hub["CY"].subs(hover) == 0)
    return ok


KAPPA2 = sp.Symbol("kappa2", positive=True)


def flybar_in_kappa2(fb):
    """Entries of the flybar matrices in terms of kappa2 = 1/(r1^2 + r2^2) (= eq. (22))."""
    out = {}
    sub_r2 = sp.sqrt(1 / KAPPA2 - r1**2)
    for k, M in fb.items():
        Mk = M.applyfunc(lambda e: sp.expand(sp.simplify(e.subs(r2, sub_r2))))
        assert all(r1 not in e.free_symbols for e in Mk), Mk
        out[k] = Mk
    return out


def rotation_pairs():
    """Exact rational points (cos psi_w, sin psi_w) on the unit circle."""
    return [(sp.Rational(3, 5), sp.Rational(4, 5)), (sp.Rational(-5, 13), sp.Rational(12, 13)),
            (sp.Rational(-8, 17), sp.Rational(-15, 17)), (sp.Integer(0), sp.Integer(1))]


def harmonic_rotation(cw, sw):
    """(c, s)_hub = Rh (c, s)_wind for psi_wind = psi + psi_w, mu_x = mu cos psi_w, mu_y = mu sin psi_w."""
    return sp.Matrix([[cw, sw], [-sw, cw]])


def vector_rotation(cw, sw):
    """(x, y)_hub = Rv (x, y)_wind (vectors: body rates, in-plane force)."""
    return sp.Matrix([[cw, -sw], [sw, cw]])


def _blockdiag(*blocks):
    return sp.diag(*blocks)


def run_checks_hub(flap, hub, flap_h, hub_h, fb, fbk, verbose=True):
    ok = True

    def report(name, cond, detail=""):
        nonlocal ok
        ok &= bool(cond)
        if verbose:
            print(f"[{'ok' if cond else 'FAIL'}] {name}{(': ' + detail) if detail else ''}")

    okv, _ = _check_hub_velocity_derivation()
    report("hub U_T, U_P == vector derivation (first order in flapping)", okv)

    at_wind = {mu_x: mu, mu_y: 0}
    same = all((flap_h[k].subs(at_wind) - flap[k]).applyfunc(sp.expand) == sp.zeros(*flap[k].shape)
               for k in flap)
    report("flap_matrices_hub(mu, 0) == flap_matrices(mu)", same)
    same = all(sp.expand(hub_h[k].subs(at_wind) - hub[k]) == 0 for k in hub)
    report("hub_loads_hub(mu_x = mu, mu_y = 0) == hub_loads(mu)", same)

    harm = up_harmonics()
    rebuilt = sp.expand(up_in_harmonics().subs(harm, simultaneous=True) - U_P_HUB)
    report("U_P == its harmonics up0 ... up1s", sp.expand(rebuilt.subs(s**2, 1 - c**2)) == 0)
    hub_u = derive_hub_loads_in_harmonics()
    report("hub loads in U_P's harmonics == hub_loads_hub",
           all(sp.expand(hub_u[k].subs(harm, simultaneous=True) - hub_h[k]) == 0 for k in hub_h))
    report("hub loads in Horner's scheme == hub loads in U_P's harmonics",
           all(sp.expand(e - hub_u[lhs[4:]]) == 0 for lhs, e in horner_loads(hub_u)))
    tc = thrust_inflow_coefficients(hub_h)
    report("C_T affine in the inflow: C_T(0) + its slopes (thrust_inflow_coefficients_hub)",
           sp.expand(tc[0] + tc[1] * lambda0 + tc[2] * lambda1c + tc[3] * lambda1s - hub_h["CT"]) == 0)
    report("C_T does not depend on the flapping beta (only on its rates)",
           all(sp.diff(hub_h["CT"], b_) == 0 for b_ in BETA))

    # rotation covariance, psi_wind = psi + psi_w, exact for rational (cos, sin) points
    for cw, sw in rotation_pairs():
        Rh, Rv = harmonic_rotation(cw, sw), vector_rotation(cw, sw)
        rot = {mu_x: mu * cw, mu_y: mu * sw}
        H3 = _blockdiag(1, Rh)
        H3i = H3.inv()
        Ht = _blockdiag(1, Rh, 1)
        Hl = _blockdiag(1, 1, Rh)
        expect = dict(C=H3 * flap["C"] * H3i, K=H3 * flap["K"] * H3i,
                      B_theta=H3 * flap["B_theta"] * Ht.inv(),
                      B_omega=H3 * flap["B_omega"] * Rv.inv(),
                      B_lambda=H3 * flap["B_lambda"] * Hl.inv())
        good = all((flap_h[k].subs(rot) - expect[k]).applyfunc(sp.expand) == sp.zeros(*expect[k].shape)
                   for k in expect)
        report(f"flap_matrices_hub rotation covariance (cos, sin psi_w) = ({cw}, {sw})", good)
        # flybar: same for the 2x2 cyclic system (evaluated against the mu_y = 0 bar)
        fb0 = {k: v.subs(mu_y, 0).subs(mu_x, mu) for k, v in fb.items()}
        ex = dict(C=Rh * fb0["C"] * Rh.inv(), K=Rh * fb0["K"] * Rh.inv(),
                  B_theta=Rh * fb0["B_theta"] * Rh.inv(), B_omega=Rh * fb0["B_omega"] * Rv.inv(),
                  B_lambda=Rh * fb0["B_lambda"] * Hl.inv())
        good = all((fb[k].subs(rot) - ex[k]).applyfunc(sp.simplify) == sp.zeros(*ex[k].shape)
                   for k in ex)
        report(f"flybar_matrices_hub rotation covariance ({cw}, {sw})", good)
        # hub loads: rotate every harmonic input, compare with the rotated wind-axes force
        w = {}
        for (a, b_) in ((beta1c, beta1s), (dbeta1c, dbeta1s), (theta1c, theta1s),
                        (lambda1c, lambda1s)):
            vh = Rh * sp.Matrix([a, b_])
            w[a], w[b_] = vh[0], vh[1]
        vo = Rv * sp.Matrix([pbar, qbar])
        w[pbar], w[qbar] = vo[0], vo[1]
        w.update(rot)
        got = {k: sp.expand(hub_h[k].subs(w, simultaneous=True)) for k in hub_h}
        Fw = Rv * sp.Matrix([hub["CX"], hub["CY"]])
        good = (sp.expand(got["CX"] - Fw[0]) == 0 and sp.expand(got["CY"] - Fw[1]) == 0
                and sp.expand(got["CT"] - hub["CT"]) == 0 and sp.expand(got["CQ"] - hub["CQ"]) == 0)
        report(f"hub_loads_hub rotation covariance ({cw}, {sw})", good)

    # flybar against the paper, mu_y = 0: eqs. (17)-(18)
    g8 = gamma_f / 8
    Cp = sp.Matrix([[g8, 2], [-2, g8]])
    Kp = g8 * sp.Matrix([[0, 1 + mu**2 * KAPPA2 / 2], [-(1 - mu**2 * KAPPA2 / 2), 0]])
    at = {mu_x: mu, mu_y: 0}
    report("flybar C (mu_y = 0) == eq. (17)",
           (fbk["C"].subs(at) - Cp).applyfunc(sp.expand) == sp.zeros(2, 2))
    report("flybar K (mu_y = 0) == eq. (18) with kappa2 = (r2^2 - r1^2)/(r2^4 - r1^4)",
           (fbk["K"].subs(at) - Kp).applyfunc(sp.expand) == sp.zeros(2, 2))
    report("kappa2 == 1/(r1^2 + r2^2)", sp.simplify(kappa2 - 1 / (r1**2 + r2**2)) == 0)
    # flybar at r1 = 0, r2 = 1 == main rotor cyclic rows at S_beta = 0 (no coning)
    full = {r1: 0, r2: 1}
    fl0 = {k: v.subs(lambda_beta2, 1).subs(gamma, gamma_f) for k, v in flap_h.items()}
    good = ((fb["C"].subs(full) - fl0["C"][1:, 1:]).applyfunc(sp.expand) == sp.zeros(2, 2)
            and (fb["K"].subs(full) - fl0["K"][1:, 1:]).applyfunc(sp.expand) == sp.zeros(2, 2)
            and (fb["B_theta"].subs(full) - fl0["B_theta"][1:, 1:3]).applyfunc(sp.expand)
            == sp.zeros(2, 2)
            and (fb["B_omega"].subs(full) - fl0["B_omega"][1:, :]).applyfunc(sp.expand)
            == sp.zeros(2, 2)
            and (fb["B_lambda"].subs(full) - fl0["B_lambda"][1:, :]).applyfunc(sp.expand)
            == sp.zeros(2, 4))
    report("flybar at r1 = 0, r2 = 1 == main rotor cyclic rows/columns (hub, S_beta = 0)", good)
    # eq. (24): mu = 0 eigenvalues of the first-order system, rotating-frame reasoning:
    lam = sp.Symbol("lam")
    A = sp.zeros(4, 4)
    A[:2, 2:] = sp.eye(2)
    C0, K0 = fb["C"].subs({mu_x: 0, mu_y: 0}), fb["K"].subs({mu_x: 0, mu_y: 0})
    A[2:, :2] = -K0
    A[2:, 2:] = -C0
    cp = sp.expand((lam * sp.eye(4) - A).det())
    # expected: rotating-frame teetering blade b'' + (gamma_f/8) b' + b = 0, roots
    # -gamma_f/16 +- i w, w = sqrt(1 - (gamma_f/16)^2), seen in the hub frame shifted by +-i:
    # -gamma_f/16 +- i (1 - w) (slow) and -gamma_f/16 +- i (1 + w) (fast, near 2 Omega)
    wsym = sp.Symbol("w", positive=True)
    sh = (lam + gamma_f / 16) ** 2
    expected = sp.expand((sh + (1 - wsym) ** 2) * (sh + (1 + wsym) ** 2))
    expected = sp.expand(expected.subs(wsym, sp.sqrt(1 - gamma_f**2 / 256)))
    report("eq. (24): mu = 0 flybar eigenvalues -gamma_f/16 +- i(1 -+ sqrt(1 - gamma_f^2/256))",
           sp.expand(cp - expected) == 0 and wsym not in expected.free_symbols,
           "char. poly " + str(sp.factor(cp)))
    return ok


# ----------------------------------------------------------------------------- C++ output
class ScalarPrinter(CXX17CodePrinter):
    """Prints for a generic scalar S: only + - * /, integer powers as products, double literals;
    the symbols named in `fields` as the members of the input struct `in` (in.mu_x)."""

    def __init__(self, fields=()):
        super().__init__()
        self.fields = frozenset(fields)

    def _print_Symbol(self, expr):
        return f"in.{expr.name}" if expr.name in self.fields else super()._print_Symbol(expr)

    def _print_Pow(self, expr):
        base, exp = expr.as_base_exp()
        if exp.is_Integer:
            n = int(exp)
            b = self.parenthesize(base, 100)  # always parenthesise non-atoms
            prod = "*".join([b] * abs(n))
            if abs(n) > 1:
                prod = f"({prod})"
            return prod if n > 0 else f"(1.0/{prod})"
        raise ValueError(f"non-integer power in generated code: {expr}")

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Rational(self, expr):
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Float(self, expr):  # pragma: no cover - no floats expected
        return repr(float(expr))


_printer = ScalarPrinter()


def cxx(expr, printer=_printer) -> str:
    return printer.doprint(expr)


def emit_block(assignments, indent="  ", prefix="x", fields=()):
    """assignments: list of (lhs C++ string, sympy expr); returns C++ lines using one CSE pass,
    the symbols named in `fields` read from the input struct (in.name).

    Long sums are accumulated term by term into named temporaries (``S acc = a; acc += b;``):
    for an expression-template scalar such as Eigen's AutoDiffScalar one statement of n terms
    builds a nested derivative expression whose evaluation copies sub-trees, O(n^2); the
    accumulation is linear. For double it makes no difference.
    """
    printer = ScalarPrinter(fields) if fields else _printer
    cxx = printer.doprint
    exprs = [e for _, e in assignments]
    syms = sp.numbered_symbols(prefix)
    repl, reduced = sp.cse(exprs, symbols=syms, optimizations="basic")
    lines = []
    counter = itertools.count()

    def lower(e):
        if not e.args or e.is_Atom:
            return e
        new = e.func(*[lower(a) for a in e.args], evaluate=False)
        if new.is_Add and len(new.args) > 3:
            name = sp.Symbol(f"{prefix}acc{next(counter)}" if prefix != "x" else f"acc{next(counter)}")
            terms = new.args
            lines.append(f"{indent}S {name} = {cxx(terms[0])};")
            lines.extend(f"{indent}{name} += {cxx(t)};" for t in terms[1:])
            return name
        return new

    for sym, e in repl:
        low = lower(e)
        lines.append(f"{indent}const S {cxx(sym)} = {cxx(low)};")
    for (lhs, _), e in zip(assignments, reduced):
        low = lower(e)
        lines.append(f"{indent}{lhs} = {cxx(low)};")
    return lines


BANNER = """// GENERATED by tools/derive_main_rotor.py with sympy {version} -- DO NOT EDIT BY HAND.
// Regenerate with:  python tools/derive_main_rotor.py   (sympy pinned in pyproject.toml's test
// extra; tests/python/test_closed_form_fresh.py regenerates and compares; docs/main_rotor.md)
// clang-format off
"""

CONVENTIONS = """//
// Closed-form main rotor (harmonic balance of the single-blade flap equation and exact
// multiblade azimuth averages of the blade-element hub loads). Conventions: rigid
// centre-spring blade, linear aerodynamics, linear twist theta_tw (tip minus root), no
// hinge offset, no root cut-out or tip loss, no reverse flow; rotor anticlockwise seen
// from above, azimuth psi from the tail in the direction of rotation; ' = d/dpsi.
//
// Flapping (rows coning, cos, sin):
//   beta'' + C beta' + K beta = (gamma/8) [B_theta (theta0, theta1c, theta1s, theta_tw)
//                               + B_omega (pbar, qbar) + B_lambda (mu_z, lambda0, lambda1c, lambda1s)]
// Hub loads: force = rho pi R^2 (Omega R)^2 (CX, CY, -CT) (CT up, along -z),
// shaft torque required Q = rho pi R^2 (Omega R)^2 R CQ.
"""


def generate_headers(flap, hub, flap_h, hub_h, fbk) -> dict:
    """{path relative to the repository: text} of the two generated headers."""
    version = sp.__version__
    main = (f"#pragma once\n{BANNER.format(version=version)}{CONVENTIONS}"
            "// The model's forms: hub axes (main rotor) and the flybar. The same rotor in hub-wind axes\n"
            f"// (mu along x), which only the tests use, is {WIND_HEADER.as_posix()}.\n"
            + """#include <Eigen/Core>

namespace simmodheli::closed_form {

template <class S>
struct FlapMatrices {
  Eigen::Matrix<S, 3, 3> C, K;
  Eigen::Matrix<S, 3, 4> B_theta;   // columns theta0, theta1c, theta1s, theta_tw
  Eigen::Matrix<S, 3, 2> B_omega;   // columns pbar, qbar
  Eigen::Matrix<S, 3, 4> B_lambda;  // columns mu_z, lambda0, lambda1c, lambda1s
};

template <class S>
struct HubLoadCoefficients {
  S CX, CY, CT, CQ;
};
""" + generate_hub_axes(flap_h, hub_h, fbk) + "\n}  // namespace simmodheli::closed_form\n")
    return {HEADER: main, WIND_HEADER: generate_wind_axes(flap, hub, version)}


def generate_wind_axes(flap, hub, version) -> str:
    # flap matrices: inputs mu, gamma, lambda_beta2 only
    fl = _matrix_assignments(flap, ("C", "K", "B_theta", "B_omega", "B_lambda"))
    hl = []
    for name in ("CX", "CY", "CT", "CQ"):
        e = sp.collect(hub[name], [sigma, lift_slope, cd0])
        hl.append((f"out.{name}", e))
    fields = ["mu", "mu_z", "lambda0", "lambda1c", "lambda1s", "pbar", "qbar",
              "theta0", "theta1c", "theta1s", "theta_tw", "beta0", "beta1c", "beta1s",
              "dbeta0", "dbeta1c", "dbeta1s", "sigma", "lift_slope", "cd0"]
    head = ("#pragma once\n" + BANNER.format(version=version) + CONVENTIONS
            + "// The hub-wind axes forms: x forward (mu >= 0), y starboard, z down. Only the tests use\n"
            "// them (the bindings' closed_form module); the model uses the hub-axes forms of\n"
            f"// {HEADER.as_posix()}, which equal these at mu_y = 0.\n"
            + """#include <simmodheli/components/detail/main_rotor_closed_form.hpp>

namespace simmodheli::closed_form {

/// Flapping matrices; lambda_beta2 = 1 + k_beta/(I_beta Omega^2) = 1 + gamma S_beta/8.
template <class S>
FlapMatrices<S> flap_matrices(const S& mu, const S& gamma, const S& lambda_beta2) {
  FlapMatrices<S> out;
""")
    mid = """  return out;
}

template <class S>
struct HubLoadInput {
  S mu, mu_z, lambda0, lambda1c, lambda1s, pbar, qbar;
  S theta0, theta1c, theta1s, theta_tw;
  S beta0, beta1c, beta1s;     // flapping (multiblade coordinates)
  S dbeta0, dbeta1c, dbeta1s;  // d beta / d psi of the multiblade coordinates (= beta_dot / Omega)
  S sigma, lift_slope, cd0;
};

/// Hub-load coefficients: n-blade multiblade average (n x 2 pi azimuth average) of the
/// blade-element forces, every term of the polynomial integrand kept.
template <class S>
HubLoadCoefficients<S> hub_loads(const HubLoadInput<S>& in) {
"""
    tail = """  return out;
}

}  // namespace simmodheli::closed_form
"""
    body1 = "\n".join(emit_block(fl)) + "\n"
    body2 = "  HubLoadCoefficients<S> out;\n" + "\n".join(emit_block(hl, fields=fields)) + "\n"
    return head + body1 + mid + body2 + tail


def _matrix_assignments(mats, names):
    out = []
    for name in names:
        M = mats[name]
        for i in range(M.rows):
            for j in range(M.cols):
                out.append((f"out.{name}({i}, {j})", sp.factor_terms(M[i, j])))
    return out


def generate_hub_axes(flap_h, hub_h, fbk) -> str:
    fl = _matrix_assignments(flap_h, ("C", "K", "B_theta", "B_omega", "B_lambda"))
    fields = ["mu_x", "mu_y", "mu_z", "lambda0", "lambda1c", "lambda1s", "pbar", "qbar",
              "theta0", "theta1c", "theta1s", "theta_tw", "beta0", "beta1c", "beta1s",
              "dbeta0", "dbeta1c", "dbeta1s", "sigma", "lift_slope", "cd0"]
    harm = [(f"const S {k}", v) for k, v in up_harmonics().items()]
    loads = horner_loads(derive_hub_loads_in_harmonics())
    tic = [(f"out[{i}]", sp.collect(e, [sigma, lift_slope]))
           for i, e in enumerate(thrust_inflow_coefficients(hub_h))]
    fb = _matrix_assignments(fbk, ("C", "K", "B_theta", "B_omega", "B_lambda"))
    forcing = flap_forcing(flap_h)
    return f"""
// ============================================================================ hub axes
// The same rotor in HUB (shaft) axes: x forward, y starboard, z down, with the in-plane
// advance ratio (mu_x, mu_y) = (u_hub, v_hub)/(Omega R); psi is the hub azimuth (from the tail
// in the direction of rotation). Polynomial in mu_x, mu_y (no wind angle, no sqrt), so
// automatic differentiation is exact at mu = 0. Blade element:
//   U_T = r + mu_x sin psi + mu_y cos psi
//   U_P = mu_z - lambda_i + r (pbar sin psi + qbar cos psi) - r beta' - beta (mu_x cos psi - mu_y sin psi)
// with lambda_i = lambda0 + r (lambda1c cos psi + lambda1s sin psi), pbar, qbar the hub-axes
// body rates over Omega, and every harmonic (beta1c/1s, theta1c/1s, lambda1c/1s) about the hub
// azimuth. With mu_x = mu cos psi_w, mu_y = mu sin psi_w (psi_w: direction of the in-plane
// air-relative hub velocity, from x towards y) the wind azimuth is psi_wind = psi + psi_w, so
//   (c, s)_hub = [[cos psi_w, sin psi_w], [-sin psi_w, cos psi_w]] (c, s)_wind   (harmonics)
//   (x, y)_hub = [[cos psi_w, -sin psi_w], [sin psi_w, cos psi_w]] (x, y)_wind  (vectors: p,q; CX,CY)
// and at mu_y = 0 these functions equal the wind-axes ones (flap_matrices, hub_loads).

/// Flapping matrices in hub axes (same struct and column meaning as flap_matrices;
/// B_omega columns pbar, qbar in hub axes; B_lambda columns mu_z, lambda0, lambda1c, lambda1s).
template <class S>
FlapMatrices<S> flap_matrices_hub(const S& mu_x, const S& mu_y, const S& gamma,
                                  const S& lambda_beta2) {{
  FlapMatrices<S> out;
{chr(10).join(emit_block(fl))}
  return out;
}}

/// The flap equation's forcing (gamma/8) [B_theta (theta0, theta1c, theta1s, theta_tw)
/// + B_omega (pbar, qbar) + B_lambda (mu_z, lambda0, lambda1c, lambda1s)] of flap_matrices_hub,
/// expanded: the model's every evaluation, without forming the matrices.
template <class S>
Eigen::Matrix<S, 3, 1> flap_forcing_hub(const S& mu_x, const S& mu_y, const S& gamma, const S& theta0,
                                        const S& theta1c, const S& theta1s, const S& theta_tw, const S& pbar,
                                        const S& qbar, const S& mu_z, const S& lambda0, const S& lambda1c,
                                        const S& lambda1s) {{
  Eigen::Matrix<S, 3, 1> out;
{chr(10).join(emit_block(forcing))}
  return out;
}}

template <class S>
struct HubLoadInputHub {{
  S mu_x, mu_y, mu_z, lambda0, lambda1c, lambda1s, pbar, qbar;
  S theta0, theta1c, theta1s, theta_tw;
  S beta0, beta1c, beta1s;     // flapping (multiblade coordinates, hub azimuth)
  S dbeta0, dbeta1c, dbeta1s;  // d beta / d psi of the multiblade coordinates (= beta_dot / Omega)
  S sigma, lift_slope, cd0;
}};

/// Hub-load coefficients in hub axes: force = rho pi R^2 (Omega R)^2 (CX, CY, -CT) with CX,
/// CY along hub x and y; torque as hub_loads.
template <class S>
HubLoadCoefficients<S> hub_loads_hub(const HubLoadInputHub<S>& in) {{
  // U_P = up0 + up0c cos psi + up0s sin psi + up0c2 cos 2psi + up0s2 sin 2psi
  //       + r (up1 + up1c cos psi + up1s sin psi); the loads in Horner's scheme in them
{chr(10).join(emit_block(harm, prefix="h", fields=fields))}
  HubLoadCoefficients<S> out;
{chr(10).join(emit_block(loads, fields=fields))}
  return out;
}}

/// C_T of hub_loads_hub at zero inflow and its slopes dC_T/d(lambda0, lambda1c, lambda1s):
/// C_T is affine in the inflow and does not depend on the flapping beta, only on its rates
/// (both checked by the generator), so these four numbers give C_T at every inflow.
template <class S>
Eigen::Matrix<S, 4, 1> thrust_inflow_coefficients_hub(const HubLoadInputHub<S>& in) {{
  Eigen::Matrix<S, 4, 1> out;
{chr(10).join(emit_block(tic, fields=fields))}
  return out;
}}

/// The thrust coefficient CT of hub_loads_hub alone (the inflow iteration needs only it), from
/// its affine form in the inflow.
template <class S>
S thrust_coefficient_hub(const HubLoadInputHub<S>& in) {{
  const Eigen::Matrix<S, 4, 1> c = thrust_inflow_coefficients_hub(in);
  return c[0] + c[1] * in.lambda0 + c[2] * in.lambda1c + c[3] * in.lambda1s;
}}

// ============================================================================ flybar
// Teetering two-paddle stabilizing bar (no coning, no spring, no hinge offset) turning at
// Omega, paddles from r1 = R1/R to r2 = R2/R, paddle pitch sc cos psi_f + ss sin psi_f (psi_f
// the paddle azimuth, measured like the main rotor's), same mu_x, mu_y, mu_z and inflow as the
// main rotor, hub axes. Bar flapping b = b1c cos psi_f + b1s sin psi_f (rows cos, sin):
//   b'' + C b' + K b = (gamma_f/8) [B_theta (sc, ss) + B_omega (pbar, qbar)
//                                   + B_lambda (mu_z, lambda0, lambda1c, lambda1s)]
// gamma_f = rho c_f a_f (R2^4 - R1^4) / I_beta_f (paper eq. (23)); the aerodynamic moment
// int_r1^r2 r (...) dr is normalised by (r2^4 - r1^4)/4. Every mu term carries
// kappa2 = (r2^2 - r1^2)/(r2^4 - r1^4) = 1/(r1^2 + r2^2) (paper eq. (22)); at mu_y = 0,
// C = [[g, 2], [-2, g]], K = g [[0, 1 + mu^2 kappa2/2], [-(1 - mu^2 kappa2/2), 0]], g = gamma_f/8
// (paper eqs. (17)-(18)).

template <class S>
struct FlybarMatrices {{
  Eigen::Matrix<S, 2, 2> C, K;
  Eigen::Matrix<S, 2, 2> B_theta;   // columns sc, ss (paddle cyclic pitch)
  Eigen::Matrix<S, 2, 2> B_omega;   // columns pbar, qbar
  Eigen::Matrix<S, 2, 4> B_lambda;  // columns mu_z, lambda0, lambda1c, lambda1s
}};

/// Flybar cyclic flapping matrices in hub axes; r1 < r2 (paddle span in units of the main
/// rotor radius; r1 = 0, r2 = 1 gives the main rotor's cyclic rows with S_beta = 0).
template <class S>
FlybarMatrices<S> flybar_matrices_hub(const S& mu_x, const S& mu_y, const S& gamma_f,
                                      const S& r1, const S& r2) {{
  FlybarMatrices<S> out;
  const S kappa2 = 1.0 / (r1 * r1 + r2 * r2);  // = (r2^2 - r1^2)/(r2^4 - r1^4), eq. (22)
{chr(10).join(emit_block(fb))}
  return out;
}}
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="derive and check, do not write")
    ap.add_argument("--root", type=Path, default=ROOT,
                    help=f"write {HEADER} and {WIND_HEADER} under this folder (default: the repository)")
    ap.add_argument("--print", action="store_true", help="print the matrices")
    args = ap.parse_args(argv)
    pin = pinned_sympy()
    if not args.check and sp.__version__ != pin:
        print(f"derive_main_rotor.py: sympy {sp.__version__} is installed, pyproject.toml pins {pin}: "
              f"pip install sympy=={pin} (the headers record the version they were derived with)", file=sys.stderr)
        return 2

    flap = derive_flapping()
    hub = derive_hub_loads()
    flap_h = derive_flapping_hub()
    hub_h = derive_hub_loads_hub()
    fb = derive_flybar()
    fbk = flybar_in_kappa2(fb)
    if args.print:
        for k, v in flap.items():
            print(k, "=")
            sp.pprint(v.applyfunc(sp.factor))
        for k, v in hub.items():
            print(k, "has", len(sp.Add.make_args(v)), "terms")
    ok = run_checks(flap, hub)
    ok &= run_checks_hub(flap, hub, flap_h, hub_h, fb, fbk)
    if args.print:
        for k, v in list(flap_h.items()) + [("flybar " + k, v) for k, v in fbk.items()]:
            print(k, "=")
            sp.pprint(v.applyfunc(sp.factor))
    if not ok:
        print("checks FAILED", file=sys.stderr)
        return 1
    if not args.check:
        for rel, text in generate_headers(flap, hub, flap_h, hub_h, fbk).items():
            path = args.root / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            print("wrote", path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
