"""Benchmark: simmodheli's trim, trim sweep and linearization (C++) against the same
problems solved in Python with scipy over the bound right-hand side.

The default ``simmodheli.Helicopter()`` (xtreme preset, dynamic flapping, second-order
bar, 22 states):

1. one trim, ``heli.trim(speed=5.0)`` from the default start, against
   ``scipy.optimize.root(method="hybr")`` on the same square problem written in Python
   over ``heli.derivatives`` (unknowns: the 4 inputs, phi, theta, psi and the states
   12..n; equations: the derivatives of u v w p q r, the sideslip asin(v/V) = 0 and the
   derivatives of the states 12..n; start theta0 = theta0t = 0.08, the rest 0), once with
   scipy's finite-difference Jacobian and once with the exact one assembled from
   ``heli.jacobian`` by the chain rule (target: the trim within 5 ms);
2. the 15-point sweep ``heli.trim_sweep(range(15), progress=False)`` against the same
   scipy loop with continuation (target: within 50 ms);
3. one linearization ``heli.linearize(tp)`` against central differences in Python over
   ``heli.derivatives`` in every state and input (target: within 0.2 ms).

Prints the best wall time of several interleaved repetitions (time.perf_counter), the
ratio of each baseline to simmodheli's call, the largest differences between the
solutions (a sanity check) and whether the targets are met. Ratios are measured in one
run on one machine; the absolute times depend on the machine and its load.

    python bench/bench_trim.py [--repeat 10]
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np
from scipy.optimize import root

import simmodheli
from benchutil import best_time  # bench/ is the script's folder, on sys.path

TARGET_TRIM = 5e-3        # [s], one trim
TARGET_SWEEP = 50e-3      # [s], the 15-point sweep
TARGET_LINEARIZE = 0.2e-3  # [s], one linearization
START_COLLECTIVE = 0.08   # theta0 = theta0t at the default start, as in cpp/src/trim.cpp
XTOL = 1e-10              # relative step tolerance, the default of heli.trim


def interleaved(runs: dict, rounds: int) -> tuple:
    """Best time and last result of each (fn, calls per round) in `runs`, over `rounds`
    interleaved rounds, so that a change of the machine's load affects all alike."""
    best = {k: float("inf") for k in runs}
    out = {}
    for _ in range(rounds):
        for k, (fn, calls) in runs.items():
            t, out[k] = best_time(fn, calls)
            best[k] = min(best[k], t)
    return best, out


# --- the rotation and its derivatives (R = Rz(psi) Ry(theta) Rx(phi), Z-Y-X) -----------------
def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]), np.array([[0.0, 0.0, 0.0], [0.0, -s, -c], [0.0, c, -s]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]), np.array([[-s, 0.0, c], [0.0, 0.0, 0.0], [-c, 0.0, -s]])


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 0.0]])


class ScipyTrim:
    """The straight-and-level trim at speed V as a square problem in Python over the bound
    right-hand side, as in cpp/src/trim.cpp: z = (theta0, theta1c, theta1s, theta0t, phi,
    theta, [psi], states 12..n); psi and the sideslip equation only when V > 0 (at V = 0
    the sideslip is undefined and the heading free)."""

    def __init__(self, heli, speed: float):
        self.heli = heli
        self.V = float(speed)
        self.n = heli.n_states
        self.heading = self.V > 0.0
        self.off = 7 if self.heading else 6
        self.nz = self.off + self.n - 12
        self.ve = np.array([self.V, 0.0, 0.0])  # track along north, level: V (cos 0, 0, -sin 0)
        self.nfev = 0
        self.njev = 0

    def start(self, prev=None) -> np.ndarray:
        """The default start, or (continuation) the previous solution's (x, u)."""
        z = np.zeros(self.nz)
        if prev is None:
            z[0] = z[3] = START_COLLECTIVE
            return z
        x, u = prev
        z[:4] = u
        z[4], z[5] = x[6], x[7]
        if self.heading:
            z[6] = x[8]
        z[self.off:] = x[12:]
        return z

    def assemble(self, z):
        u = z[:4]
        phi, theta = z[4], z[5]
        psi = z[6] if self.heading else 0.0
        R = simmodheli.rotation_body_to_earth(phi, theta, psi)
        x = np.zeros(self.n)
        x[0:3] = R.T @ self.ve  # eq. (26); p = q = r = 0 without a turn
        x[6], x[7], x[8] = phi, theta, psi
        x[12:] = z[self.off:]
        return x, u

    def residual(self, z):
        self.nfev += 1
        x, u = self.assemble(z)
        f = self.heli.derivatives(x, u)
        if not self.heading:
            return np.concatenate([f[0:6], f[12:]])
        beta = math.asin(min(1.0, max(-1.0, x[1] / self.V)))
        return np.concatenate([f[0:6], [beta], f[12:]])

    def jacobian(self, z):
        """The exact Jacobian of the residual: df/dz = A dx/dz + B du/dz (heli.jacobian)."""
        self.njev += 1
        x, u = self.assemble(z)
        A, B = self.heli.jacobian(x, u)
        phi, theta = z[4], z[5]
        psi = z[6] if self.heading else 0.0
        (Rx, dRx), (Ry, dRy), (Rz, dRz) = _rx(phi), _ry(theta), _rz(psi)
        # v = R^T ve = Rx^T Ry^T Rz^T ve
        dxdz = np.zeros((self.n, self.nz))
        dxdz[0:3, 4] = dRx.T @ Ry.T @ Rz.T @ self.ve
        dxdz[0:3, 5] = Rx.T @ dRy.T @ Rz.T @ self.ve
        dxdz[6, 4] = dxdz[7, 5] = 1.0
        if self.heading:
            dxdz[0:3, 6] = Rx.T @ Ry.T @ dRz.T @ self.ve
            dxdz[8, 6] = 1.0
        dxdz[12:, self.off:] = np.eye(self.n - 12)
        J = A @ dxdz
        J[:, :4] += B
        if not self.heading:
            return np.vstack([J[0:6], J[12:]])
        s = x[1] / self.V
        dbeta = dxdz[1] / (self.V * math.sqrt(max(1e-300, 1.0 - s * s)))
        return np.vstack([J[0:6], dbeta[None, :], J[12:]])

    def solve(self, exact_jacobian: bool, prev=None):
        """(x, u, scipy result); raises RuntimeError when scipy finds no trim."""
        sol = root(self.residual, self.start(prev), jac=self.jacobian if exact_jacobian else None,
                   method="hybr", options={"xtol": XTOL})
        x, u = self.assemble(sol.x)
        res = float(np.linalg.norm(self.residual(sol.x)))
        self.nfev -= 1
        if not sol.success or not res <= 1e-8 * max(1.0, 9.81):
            raise RuntimeError(f"scipy root at V = {self.V:g}: {sol.message} (residual norm {res:.3g})")
        return x, u.copy(), sol


def scipy_trim(heli, speed, exact_jacobian):
    p = ScipyTrim(heli, speed)
    x, u, sol = p.solve(exact_jacobian)
    return x, u, p.nfev, p.njev


def scipy_sweep(heli, speeds, exact_jacobian):
    out, prev, nfev, njev = [], None, 0, 0
    for v in speeds:
        p = ScipyTrim(heli, v)
        x, u, _ = p.solve(exact_jacobian, prev)
        prev = (x, u)
        out.append(prev)
        nfev += p.nfev
        njev += p.njev
    return out, nfev, njev


def central_differences(heli, x, u):
    """(A, B) by central differences over heli.derivatives in every state and input."""
    n, m = x.size, u.size
    A, B = np.empty((n, n)), np.empty((n, m))
    step = np.finfo(float).eps ** (1.0 / 3.0)
    for j in range(n):
        h = step * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        A[:, j] = (heli.derivatives(xp, u) - heli.derivatives(xm, u)) / (2.0 * h)
    for j in range(m):
        h = step * max(1.0, abs(u[j]))
        up, um = u.copy(), u.copy()
        up[j] += h
        um[j] -= h
        B[:, j] = (heli.derivatives(x, up) - heli.derivatives(x, um)) / (2.0 * h)
    return A, B


def verdict(t, target):
    return "met" if t <= target else "NOT met"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10, help="interleaved rounds, best taken (default 10)")
    args = ap.parse_args(argv)
    rounds = max(1, args.repeat)

    heli = simmodheli.Helicopter()
    print(f"model: {heli!r}, default parameters (xtreme preset)")
    # The chain rule's rotation must be the library's.
    for ang in ((0.1, -0.2, 0.3), (-0.7, 0.4, 2.0)):
        Rm = _rz(ang[2])[0] @ _ry(ang[1])[0] @ _rx(ang[0])[0]
        assert np.allclose(Rm, simmodheli.rotation_body_to_earth(*ang), atol=1e-14), "rotation convention"
    V = 5.0
    speeds = list(range(15))
    print(f"trim: V = {V:g} m/s level, from theta0 = theta0t = {START_COLLECTIVE:g} rad, the rest 0; "
          f"sweep: V = {speeds[0]}..{speeds[-1]} m/s with continuation; xtol = {XTOL:g}; "
          f"best of {rounds} interleaved rounds")

    # Check the scipy Jacobian against finite differences once (catches a chain-rule slip).
    p = ScipyTrim(heli, V)
    z0 = p.start() + 0.01 * np.arange(p.nz) / p.nz
    Jfd = np.empty((p.nz, p.nz))
    for j in range(p.nz):
        h = 1e-6
        zp, zm = z0.copy(), z0.copy()
        zp[j] += h
        zm[j] -= h
        Jfd[:, j] = (p.residual(zp) - p.residual(zm)) / (2 * h)
    jac_err = float(np.max(np.abs(p.jacobian(z0) - Jfd)) / max(1.0, np.max(np.abs(Jfd))))

    # 1. one trim
    b1, o1 = interleaved({
        "trim": (lambda: heli.trim(speed=V), 5),
        "root": (lambda: scipy_trim(heli, V, False), 1),
        "rootj": (lambda: scipy_trim(heli, V, True), 1),
    }, rounds)
    tp = o1["trim"]

    # 2. the sweep
    b2, o2 = interleaved({
        "sweep": (lambda: heli.trim_sweep(speeds, progress=False), 2),
        "loop": (lambda: scipy_sweep(heli, speeds, False), 1),
        "loopj": (lambda: scipy_sweep(heli, speeds, True), 1),
    }, rounds)

    # 3. one linearization
    b3, o3 = interleaved({
        "lin": (lambda: heli.linearize(tp), 50),
        "fd": (lambda: central_differences(heli, tp.x, tp.u), 5),
    }, rounds)
    lin = o3["lin"]
    A_fd, B_fd = o3["fd"]
    keep = [heli.state_index(s) for s in lin.state_names]
    dA = float(np.max(np.abs(A_fd[np.ix_(keep, keep)] - lin.A)))
    dB = float(np.max(np.abs(B_fd[keep] - lin.B)))
    A_full, _ = heli.jacobian(tp.x, tp.u)
    dA_full = float(np.max(np.abs(A_fd - A_full)))

    # The table
    du_trim = {k: float(np.max(np.abs(o1[k][1] - tp.u))) for k in ("root", "rootj")}
    du_sweep = {k: max(float(np.max(np.abs(xu[1] - t.u))) for xu, t in zip(o2[k][0], o2["sweep"]))
                for k in ("loop", "loopj")}
    sw = o2["sweep"]
    sw_nfev = sum(t.function_evaluations for t in sw)
    sw_njev = sum(t.jacobian_evaluations for t in sw)
    rows = [
        ("1. heli.trim(speed=5)", b1["trim"], b1["trim"], tp.function_evaluations, tp.jacobian_evaluations, None),
        ("   scipy root hybr", b1["root"], b1["trim"], o1["root"][2], o1["root"][3], du_trim["root"]),
        ("   scipy root hybr + jac", b1["rootj"], b1["trim"], o1["rootj"][2], o1["rootj"][3], du_trim["rootj"]),
        ("2. heli.trim_sweep(15)", b2["sweep"], b2["sweep"], sw_nfev, sw_njev, None),
        ("   scipy loop", b2["loop"], b2["sweep"], o2["loop"][1], o2["loop"][2], du_sweep["loop"]),
        ("   scipy loop + jac", b2["loopj"], b2["sweep"], o2["loopj"][1], o2["loopj"][2], du_sweep["loopj"]),
        ("3. heli.linearize(tp)", b3["lin"], b3["lin"], 0, 1, None),
        ("   central differences", b3["fd"], b3["lin"], 2 * (heli.n_states + 4), 0, None),
    ]
    print()
    print(f"{'':26s} {'wall [ms]':>10s} {'ratio':>8s} {'rhs':>6s} {'jac':>5s} {'max|du|':>10s}")
    for name, t, t_ref, nfev, njev, du in rows:
        d = "" if du is None else f"{du:10.3g}"
        print(f"{name:26s} {1e3 * t:10.3f} {t / t_ref:8.1f} {nfev:6d} {njev:5d} {d:>10s}")
    print("  ratio = wall time / wall time of simmodheli's call in the same group; rhs and jac: "
          "right-hand-side and Jacobian evaluations (for scipy without jac, rhs includes its difference quotients);")
    print("  max|du| = largest difference of the trimmed inputs [rad] from simmodheli's (over the 15 points for the sweep)")
    print(f"  exact trim Jacobian by the chain rule vs central differences at a test point: "
          f"max relative difference {jac_err:.3g}")
    print(f"  linearization: max|A_fd - A| = {dA:.3g} over the {len(keep)} kept states "
          f"(max|A| = {float(np.max(np.abs(lin.A))):.4g}), max|B_fd - B| = {dB:.3g}; "
          f"all {heli.n_states} states vs heli.jacobian: {dA_full:.3g}")

    print()
    print(f"speed-up of heli.trim over scipy root hybr:         {b1['root'] / b1['trim']:6.1f}x, "
          f"+ jac: {b1['rootj'] / b1['trim']:6.1f}x")
    print(f"speed-up of heli.trim_sweep over the scipy loop:     {b2['loop'] / b2['sweep']:6.1f}x, "
          f"+ jac: {b2['loopj'] / b2['sweep']:6.1f}x")
    print(f"speed-up of heli.linearize over central differences: {b3['fd'] / b3['lin']:6.1f}x")
    print()
    print(f"one trim:          {1e3 * b1['trim']:8.3f} ms (target <= {1e3 * TARGET_TRIM:g} ms: "
          f"{verdict(b1['trim'], TARGET_TRIM)})")
    print(f"15-point sweep:    {1e3 * b2['sweep']:8.3f} ms (target <= {1e3 * TARGET_SWEEP:g} ms: "
          f"{verdict(b2['sweep'], TARGET_SWEEP)})")
    print(f"one linearization: {1e3 * b3['lin']:8.3f} ms (target <= {1e3 * TARGET_LINEARIZE:g} ms: "
          f"{verdict(b3['lin'], TARGET_LINEARIZE)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
