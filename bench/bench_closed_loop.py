"""Benchmark: the sampled-data closed loop (simmodheli.control.simulate_closed_loop, all in
C++) on the paper's 12 s manoeuvre, against the same loop written in Python over
scipy's solve_ivp(BDF), and against a tight reference run for accuracy.

The default ``simmodheli.Helicopter()`` (xtreme preset, 22 states) trimmed at 2 m/s, the
LQ controller of ``control.design_lq`` at that trim (50 Hz), the manoeuvre of
``maneuvers.paper_maneuver()`` (climb 2 m, then accelerate to 2.6 m/s), from the trim.

* ``simulate_closed_loop`` with each accuracy preset of ``control.ACCURACY_PRESETS``
  ("fast", "balanced", "accurate");
* the baseline: the same loop in Python, one ``solve_ivp(method="BDF")`` per sample on
  the bound ``heli.derivatives(x, u)`` with ``jac = heli.jacobian(x, u)[0]``, the preset's
  tolerances (whatever its method), and the D controller in numpy:
  ``u_k = clip(u_{k-1} - Kx (x_k - x_{k-1}) - T Ki e_k)``,
  ``e = (z_c - z, psi_c - psi, u_c - u, v_c - v)`` (heading wrapped);
* the reference: ``simulate_closed_loop`` with the accurate preset's method at rtol 1e-9, atol 1e-11.

It prints the best wall time (time.perf_counter) of ``--repeat`` (5) interleaved
repetitions (the Python baseline, which is slow, ``--baseline-repeat`` (1) times), the
real-time factor (12 s / wall), the ratio of the baseline to each simmodheli run, CVODE's
counters and the cost per step, and the largest deviation from the reference over the
manoeuvre of u, w, z, theta and the four commands. Ratios are measured in one run on one
machine; absolute times are only for context.

**Target:** at least 1000 times faster than real time (12 s in 12 ms), checked on the
"fast" preset (``--target-preset``); the script says ``met`` or ``NOT met``.

    python bench/bench_closed_loop.py [--repeat 5] [--target-preset fast]
        [--baseline-repeat 1] [--no-baseline]
"""
from __future__ import annotations

import argparse
import sys

import numpy as np
from scipy.integrate import solve_ivp

import simmodheli
from simmodheli import control, maneuvers
from benchutil import best_time  # bench/ is the script's folder, on sys.path

TARGET_RTF = 1000.0
CHECKED = ("u", "w", "z", "theta")


def python_loop(heli, ctl, refs, x0, u0, T, n_samples, rtol, atol):
    """The sampled-data loop in Python: solve_ivp(BDF) per sample, the D controller in numpy.
    Returns (x at the samples (n, N+1), commands (4, N+1), steps, rhs calls, Jacobian calls)."""
    names = list(heli.state_names)
    tracked = [names.index(s) for s in control.TRACKED]
    fb = list(ctl.feedback_index)
    Kx, Ki = np.asarray(ctl.Kx), np.asarray(ctl.Ki)
    lo, hi = np.asarray(ctl.u_min), np.asarray(ctl.u_max)
    n = x0.size
    X = np.empty((n, n_samples + 1))
    U = np.empty((4, n_samples + 1))
    x, u, x_prev = x0.copy(), u0.copy(), x0[fb].copy()
    steps = nfev = njev = 0

    def update(k, x):
        nonlocal u, x_prev
        e = refs[:, k] - x[tracked]
        e[1] = np.remainder(e[1] + np.pi, 2 * np.pi) - np.pi
        xf = x[fb]
        u = np.clip(u - Kx @ (xf - x_prev) - T * (Ki @ e), lo, hi)
        x_prev = xf
        X[:, k], U[:, k] = x, u

    update(0, x)
    for k in range(n_samples):
        uk = u.copy()
        sol = solve_ivp(lambda t, y: heli.derivatives(y, uk), (k * T, (k + 1) * T), x, method="BDF",
                        jac=lambda t, y: heli.jacobian(y, uk)[0], rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at sample {k}: {sol.message}")
        steps += sol.t.size - 1
        nfev += sol.nfev
        njev += sol.njev
        x = sol.y[:, -1]
        update(k + 1, x)
    return X, U, steps, nfev, njev


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="repetitions of the C++ runs, best taken (default 5)")
    ap.add_argument("--baseline-repeat", type=int, default=1, help="repetitions of the Python loop (default 1)")
    ap.add_argument("--no-baseline", action="store_true", help="skip the (slow) Python/solve_ivp loops")
    ap.add_argument("--target-preset", default="fast", choices=tuple(control.ACCURACY_PRESETS),
                    help="the accuracy preset checked against the 1000x target (default fast)")
    args = ap.parse_args(argv)

    heli = simmodheli.Helicopter()
    tp = heli.trim(speed=2.0)
    ctl = control.design_lq(heli, tp)
    man = maneuvers.paper_maneuver()
    t_final = 12.0
    x0, u0 = np.array(tp.x), np.array(tp.u)
    names = list(heli.state_names)
    print(f"model: {heli!r}, default parameters (xtreme preset); trim at 2 m/s; LQ controller at "
          f"{1 / ctl.sample_time:g} Hz; paper manoeuvre, {t_final:g} s; best of {args.repeat}")

    def loop(preset, **kw):
        return lambda: control.simulate_closed_loop(heli, ctl, man, t_final, x0=x0, u0=u0, accuracy=preset,
                                                    max_steps=10 ** 6, **kw)

    ref = loop("accurate", rtol=1e-9, atol=1e-11)()
    if not ref.success:
        print(f"reference run failed: {ref.message}")
        return 1

    presets = list(control.ACCURACY_PRESETS)
    runs = {f"accuracy={p}": loop(p) for p in presets}
    best = {k: float("inf") for k in runs}
    out = {}
    for _ in range(args.repeat):  # interleaved, so that a change of load affects all alike
        for k, fn in runs.items():
            t, out[k] = best_time(fn, 1)
            best[k] = min(best[k], t)

    def deviations(X, U):
        d = [float(np.max(np.abs(X[names.index(s)] - ref[s]))) for s in CHECKED]
        return d + [float(np.degrees(np.max(np.abs(U - ref.u))))]

    # The baseline: the same loop in Python with the same tolerances as each preset
    # ("accurate" only with --baseline-repeat > 1: it takes tens of seconds).
    base = {}
    if not args.no_baseline:
        refs = np.asarray(man(ref.t, x0[names.index("z")], x0[names.index("psi")]))
        for p in presets:
            if p == "accurate" and args.baseline_repeat < 2:
                continue
            opts, _ = control.accuracy_options(heli, p)
            rt = opts.rtol
            at = np.asarray(opts.atol_vector) if np.asarray(opts.atol_vector).size else opts.atol
            base[p] = best_time(lambda: python_loop(heli, ctl, refs, x0, u0, ctl.sample_time, ref.t.size - 1, rt, at),
                                max(1, args.baseline_repeat // 2 if p == "accurate" else args.baseline_repeat))

    head = (f"{'':36s} {'wall [ms]':>9s} {'x RT':>7s} {'py/this':>8s} {'steps':>6s} {'us/step':>7s} "
            f"{'jac':>4s} {'setups':>6s} | max deviation from the reference: " + " ".join(f"{s + ' ':>8s}" for s in CHECKED)
            + "  u_cmd [deg]")
    print()
    print(head)
    for p in presets:
        k = f"accuracy={p}"
        r, t = out[k], best[k]
        if not r.success:
            print(f"{k:36s} failed: {r.message}")
            continue
        st = r.stats
        dev = deviations(r.x, r.u)
        ratio = f"{base[p][0] / t:8.0f}" if p in base else f"{'-':>8s}"
        print(f"{k:36s} {1e3 * t:9.2f} {t_final / t:7.0f} {ratio} {st['steps']:6d} {1e6 * t / st['steps']:7.2f} "
              f"{st['jac_evals']:4d} {st['linear_solver_setups']:6d} | {'':34s}"
              + " ".join(f"{v:8.1e}" for v in dev[:4]) + f"  {dev[4]:8.1e}")
        if p in base:
            t_py, (X, U, steps, nfev, njev) = base[p]
            dev = deviations(X, U)
            print(f"{'  Python loop, same tolerances':36s} {1e3 * t_py:9.1f} {t_final / t_py:7.1f} {1:8.0f} {steps:6d} "
                  f"{1e6 * t_py / steps:7.1f} {njev:4d} {'-':>6s} | {'':34s}"
                  + " ".join(f"{v:8.1e}" for v in dev[:4]) + f"  {dev[4]:8.1e}")
    print(f"  x RT = {t_final:g} s / wall time; py/this = wall time of the Python loop (solve_ivp BDF + exact "
          "Jacobian, one call per sample, the same tolerances) / this row's; us/step = wall / CVODE steps")
    print(f"  reference: the accurate preset at rtol 1e-9, atol 1e-11: {ref.stats['steps']} steps; manoeuvre spans: "
          + ", ".join(f"{s} {np.ptp(ref[s]):.3g}" for s in CHECKED)
          + f", commands {np.degrees(np.ptp(ref.u, axis=1)).max():.3g} deg")

    key = f"accuracy={args.target_preset}"
    rtf = t_final / best[key]
    print()
    print(f"real-time factor of simulate_closed_loop ({key}): {rtf:7.0f}x  (target >= {TARGET_RTF:g}x: "
          f"{'met' if rtf >= TARGET_RTF and out[key].success else 'NOT met'})")
    for p in presets:
        print(f"  {p}: {t_final / best['accuracy=' + p]:.0f}x real time"
              + (f", {base[p][0] / best['accuracy=' + p]:.0f}x faster than the Python loop" if p in base else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
