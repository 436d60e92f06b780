"""Benchmark: simmodheli.simulate (CVODE in C++) against scipy's solve_ivp(BDF) on the
bound right-hand side, for the same run.

The default ``simmodheli.Helicopter()`` (xtreme preset, dynamic flapping, second-order
bar, 22 states) from a hover-like state (10 m up, at rest) under a constant input, for
T seconds (2 s by default), with the same rtol/atol, output at every internal step:

* simmodheli.simulate(heli, x0, T, u)                         (exact Jacobian, in C++)
* solve_ivp(lambda t, x: heli.derivatives(x, u), method="BDF")  (finite-difference Jacobian)
* the same with jac=lambda t, x: heli.jacobian(x, u)[0]          (exact Jacobian via Python)

Prints the best wall time of several interleaved repetitions (time.perf_counter), the speed ratios
solve_ivp / simulate (target >= 20x), the step, rhs and Jacobian counts, and the largest
difference between the final states as a sanity check. Ratios are measured in one run on
one machine; the absolute times are only for context.

    python bench/bench_simulate.py [--t-final 2] [--repeat 5] [--rtol 1e-6] [--atol 1e-8]
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy.integrate import solve_ivp

import simmodheli
from benchutil import best_time  # bench/ is the script's folder, on sys.path

TARGET_RATIO = 20.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", type=float, default=2.0, help="simulated time [s] (default 2)")
    ap.add_argument("--repeat", type=int, default=5, help="repetitions, best taken (default 5)")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-8)
    args = ap.parse_args(argv)

    heli = simmodheli.Helicopter()
    x0 = heli.state(z=-10.0)
    u = np.array([0.09, 0.0, 0.0, 0.05])  # theta0 theta1c theta1s theta0t [rad], held constant
    T, rtol, atol = args.t_final, args.rtol, args.atol
    print(f"model: {heli!r}, default parameters (xtreme preset)")
    print(f"run: {T:g} s from hover-like x0 (z = -10 m, at rest), constant u = {u.tolist()}, "
          f"rtol = {rtol:g}, atol = {atol:g}, best of {args.repeat}")

    def run_simulate():
        return simmodheli.simulate(heli, x0, T, u, rtol=rtol, atol=atol)

    def fun(t, x):
        return heli.derivatives(x, u)

    def jac(t, x):
        return heli.jacobian(x, u)[0]

    def run_ivp():
        return solve_ivp(fun, (0.0, T), x0, method="BDF", rtol=rtol, atol=atol)

    def run_ivp_jac():
        return solve_ivp(fun, (0.0, T), x0, method="BDF", rtol=rtol, atol=atol, jac=jac)

    # Interleaved repetitions, so that a change of the machine's load during the run
    # affects the three alike; the best of each is kept.
    runs = {"sim": run_simulate, "ivp": run_ivp, "ivpj": run_ivp_jac}
    best = {k: float("inf") for k in runs}
    out = {}
    for _ in range(args.repeat):
        for k, fn in runs.items():
            t, out[k] = best_time(fn, 1)
            best[k] = min(best[k], t)
    (t_sim, res), (t_ivp, sol), (t_ivpj, solj) = ((best[k], out[k]) for k in ("sim", "ivp", "ivpj"))
    if not res.success:
        print(f"simulate failed: {res.message}")
        return 1
    for name, s in (("solve_ivp", sol), ("solve_ivp+jac", solj)):
        if not s.success:
            print(f"{name} failed: {s.message}")
            return 1

    # The cost of one bound call, for context.
    n_calls = 2000
    t_rhs, _ = best_time(lambda: [heli.derivatives(x0, u) for _ in range(n_calls)], 3)
    t_jac, _ = best_time(lambda: [heli.jacobian(x0, u) for _ in range(n_calls)], 3)

    xf = res.x[:, -1]
    rows = [
        ("simmodheli.simulate", t_sim, res.nsteps, res.nfev, res.njev, xf),
        ("solve_ivp BDF", t_ivp, sol.t.size - 1, sol.nfev, sol.njev, sol.y[:, -1]),
        ("solve_ivp BDF + jac", t_ivpj, solj.t.size - 1, solj.nfev, solj.njev, solj.y[:, -1]),
    ]
    print()
    print(f"{'':22s} {'wall [ms]':>10s} {'ratio':>8s} {'steps':>7s} {'rhs':>7s} {'jac':>5s} {'max|dx_final|':>14s}")
    for name, t, steps, nfev, njev, x_end in rows:
        ratio = t / t_sim
        diff = float(np.max(np.abs(x_end - xf)))
        print(f"{name:22s} {1e3 * t:10.2f} {ratio:8.1f} {steps:7d} {nfev:7d} {njev:5d} {diff:14.3g}")
    print("  ratio = wall time / wall time of simmodheli.simulate; rhs for simulate counts CVODE's "
          "evaluations (its Jacobian is exact, none for difference quotients); for solve_ivp, scipy's nfev")
    scale = float(np.max(np.abs(xf)))
    print(f"  final state: max |x| = {scale:.4g}; largest difference to simulate relative to it: "
          f"{max(float(np.max(np.abs(r[5] - xf))) for r in rows[1:]) / max(scale, 1e-300):.3g}")
    print(f"  bound calls from Python: heli.derivatives {1e6 * t_rhs / n_calls:.2f} us, "
          f"heli.jacobian {1e6 * t_jac / n_calls:.2f} us")
    print(f"  simulate per CVODE step: {1e6 * t_sim / max(res.nsteps, 1):.2f} us "
          f"({res.nfev} rhs, {res.njev} Jacobians, {res.stats['linear_solver_setups']} linear-solver setups)")

    r1, r2 = t_ivp / t_sim, t_ivpj / t_sim
    print()
    print(f"speed-up of simulate over solve_ivp BDF:       {r1:6.1f}x  (target >= {TARGET_RATIO:g}x: "
          f"{'met' if r1 >= TARGET_RATIO else 'NOT met'})")
    print(f"speed-up of simulate over solve_ivp BDF + jac: {r2:6.1f}x  (target >= {TARGET_RATIO:g}x: "
          f"{'met' if r2 >= TARGET_RATIO else 'NOT met'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
