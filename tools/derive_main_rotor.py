#!/usr/bin/env python3
"""Derive the main rotor's closed-form flapping matrices and hub loads (harmonic balance)
and write them out as generated C++ (cpp/include/simmodheli/detail/main_rotor_closed_form.hpp).

Developer tool only: needs sympy, which is NOT a dependency of the simmodheli package.

    python3 -m venv /tmp/symenv && /tmp/symenv/bin/pip install sympy numpy
    /tmp/symenv/bin/python tools/derive_main_rotor.py            # derive, check, write header
    /tmp/symenv/bin/python tools/derive_main_rotor.py --check    # derive and check only

Conventions (docs/main_rotor.md): rigid centre-spring blade, linear aerodynamics, linear
twist, no hinge offset, no root cut-out or tip loss, no reverse flow; rotor anticlockwise
seen from above, azimuth psi from the tail in the direction of rotation; hub-wind axes
x forward (mu >= 0 along x), y starboard, z down; normalised radius r in [0, 1].
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import sympy as sp
from sympy.printing.cxx import CXX17CodePrinter

ROOT = Path(__file__).resolve().parents[1]
HEADER = ROOT / "cpp/include/simmodheli/detail/main_rotor_closed_form.hpp"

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


# ----------------------------------------------------------------------------- C++ output
class ScalarPrinter(CXX17CodePrinter):
    """Prints for a generic scalar S: only + - * /, integer powers as products, double literals."""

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


def cxx(expr) -> str:
    return _printer.doprint(expr)


def emit_block(assignments, indent="  "):
    """assignments: list of (lhs C++ string, sympy expr); returns C++ lines using one CSE pass."""
    exprs = [e for _, e in assignments]
    syms = sp.numbered_symbols("x")
    repl, reduced = sp.cse(exprs, symbols=syms, optimizations="basic")
    lines = [f"{indent}const S {cxx(sym)} = {cxx(e)};" for sym, e in repl]
    lines += [f"{indent}{lhs} = {cxx(e)};" for (lhs, _), e in zip(assignments, reduced)]
    return lines


def generate_header(flap, hub) -> str:
    # flap matrices: inputs mu, gamma, lambda_beta2 only
    fl = []
    for name in ("C", "K", "B_theta", "B_omega", "B_lambda"):
        M = flap[name]
        for i in range(M.rows):
            for j in range(M.cols):
                fl.append((f"out.{name}({i}, {j})", sp.factor_terms(M[i, j])))
    hl = []
    for name in ("CX", "CY", "CT", "CQ"):
        e = sp.collect(hub[name], [sigma, lift_slope, cd0])
        hl.append((f"out.{name}", e))
    fields = ["mu", "mu_z", "lambda0", "lambda1c", "lambda1s", "pbar", "qbar",
              "theta0", "theta1c", "theta1s", "theta_tw", "beta0", "beta1c", "beta1s",
              "dbeta0", "dbeta1c", "dbeta1s", "sigma", "lift_slope", "cd0"]
    unpack = [f"  const S& {f} = in.{f};" for f in fields]
    used = set().union(*[e.free_symbols for _, e in hl])
    unpack = [u + ("" if sp.Symbol(f) in used or any(x.name == f for x in used)
                   else "  // unused") for u, f in zip(unpack, fields)]
    unpack = [u if not u.endswith("// unused") else u.replace("const S&", "[[maybe_unused]] const S&")
              for u in unpack]

    head = f'''#pragma once
// GENERATED by tools/derive_main_rotor.py -- DO NOT EDIT BY HAND.
// Regenerate with:  python tools/derive_main_rotor.py   (needs sympy; see docs/main_rotor.md)
//
// Closed-form main rotor (harmonic balance of the single-blade flap equation and exact
// multiblade azimuth averages of the blade-element hub loads). Conventions: rigid
// centre-spring blade, linear aerodynamics, linear twist theta_tw (tip minus root), no
// hinge offset, no root cut-out or tip loss, no reverse flow; rotor anticlockwise seen
// from above, azimuth psi from the tail in the direction of rotation; hub-wind axes
// x forward (mu >= 0), y starboard, z down; ' = d/dpsi.
//
// Flapping (rows coning, cos, sin):
//   beta'' + C beta' + K beta = (gamma/8) [B_theta (theta0, theta1c, theta1s, theta_tw)
//                               + B_omega (pbar, qbar) + B_lambda (mu_z, lambda0, lambda1c, lambda1s)]
// Hub loads: force = rho pi R^2 (Omega R)^2 (CX, CY, -CT) in hub-wind axes (CT up, along -z),
// shaft torque required Q = rho pi R^2 (Omega R)^2 R CQ.
#include <Eigen/Core>

namespace simmodheli::closed_form {{

template <class S>
struct FlapMatrices {{
  Eigen::Matrix<S, 3, 3> C, K;
  Eigen::Matrix<S, 3, 4> B_theta;   // columns theta0, theta1c, theta1s, theta_tw
  Eigen::Matrix<S, 3, 2> B_omega;   // columns pbar, qbar
  Eigen::Matrix<S, 3, 4> B_lambda;  // columns mu_z, lambda0, lambda1c, lambda1s
}};

/// Flapping matrices; lambda_beta2 = 1 + k_beta/(I_beta Omega^2) = 1 + gamma S_beta/8.
template <class S>
FlapMatrices<S> flap_matrices(const S& mu, const S& gamma, const S& lambda_beta2) {{
  FlapMatrices<S> out;
'''
    mid = '''  return out;
}

template <class S>
struct HubLoadInput {
  S mu, mu_z, lambda0, lambda1c, lambda1s, pbar, qbar;
  S theta0, theta1c, theta1s, theta_tw;
  S beta0, beta1c, beta1s;     // flapping (multiblade coordinates)
  S dbeta0, dbeta1c, dbeta1s;  // d beta / d psi of the multiblade coordinates (= beta_dot / Omega)
  S sigma, lift_slope, cd0;
};

template <class S>
struct HubLoadCoefficients {
  S CX, CY, CT, CQ;
};

/// Hub-load coefficients: n-blade multiblade average (n x 2 pi azimuth average) of the
/// blade-element forces, every term of the polynomial integrand kept.
template <class S>
HubLoadCoefficients<S> hub_loads(const HubLoadInput<S>& in) {
'''
    tail = '''  return out;
}

}  // namespace simmodheli::closed_form
'''
    body1 = "\n".join(emit_block(fl)) + "\n"
    body2 = ("\n".join(unpack) + "\n  HubLoadCoefficients<S> out;\n"
             + "\n".join(emit_block(hl)) + "\n")
    return head + body1 + mid + body2 + tail


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="derive and check, do not write")
    ap.add_argument("--output", type=Path, default=HEADER)
    ap.add_argument("--print", action="store_true", help="print the matrices")
    args = ap.parse_args(argv)

    flap = derive_flapping()
    hub = derive_hub_loads()
    if args.print:
        for k, v in flap.items():
            print(k, "=")
            sp.pprint(v.applyfunc(sp.factor))
        for k, v in hub.items():
            print(k, "has", len(sp.Add.make_args(v)), "terms")
    ok = run_checks(flap, hub)
    if not ok:
        print("checks FAILED", file=sys.stderr)
        return 1
    if not args.check:
        args.output.parent.mkdir(parents=True, exist_ok=True)
        args.output.write_text(generate_header(flap, hub))
        print("wrote", args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
