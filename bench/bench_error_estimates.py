"""The error estimates of the error-controlled ETDRK4 (``adaptive_etdrk4``) against the true
local error, per 20 ms sample, on cases with sudden inputs.

From the tight reference's state at each sample, one sample is integrated with ETDRK4 in 1,
2 and 4 equal steps (a NumPy transcription of ``numerics/etdrk4_step.hpp``: L the Jacobian
at the case's first state, frozen; the phi functions from the exponential of the augmented
matrix, Al-Mohy & Higham) and compared with the reference's next state. In the weighted max
norm of the default preset (``balanced``'s rtol and per-state atol) it prints per case:

* the true error of the result with 1, 2 and 4 steps a sample (medians over the samples);
* the embedded estimate (the fourth-order result minus the second-order one, the largest
  over the sample's steps) over the true error, with 1, 2 and 4 steps a sample;
* Richardson's step-doubling estimate of the 2-step result, (x_2 - x_1) / 15, over its true
  error, and the whole difference x_2 - x_1 over the 1-step result's true error.

Ratios are given as the 0th, 10th, 50th, 90th and 100th percentiles over the samples where
the 1-step error is above 5 % of the tolerance (where something happens). Cases:

* ``noise``: the paper's closed loop with the Monte Carlo's sensor noise (seed 7), its first
  2 s: the commands of a ``fast`` run, replayed open loop (the collective jumps by 1.5 deg
  rms a sample);
* ``doublet``: bench_accuracy.py's theta1c doublet from hover;
* ``collective-dump``: bench_fast_relinearization.py's collective dump to near-zero thrust.

It also prints the fraction of the samples whose 1-step result is beyond the tolerance (the
samples that need more than one step a sample), and the state where that error is largest.

``--flight`` measures what that costs globally: the Monte Carlo's flight (the paper's 12 s
closed loop with the sensor noise and the Dryden gusts, 5 m/s at 20 ft, seeds 3 and 7, no
parameter uncertainty) with ETDRK4 in one and in two fixed steps a sample (``fast`` and its
step bound halved) and with ``balanced``, against Fehlberg 8(7) at rtol 1e-10 with the same
noise and gusts: per state group the largest error over the group's peak excursion, and the
steps, evaluations and CPU time of each.

    python bench/bench_error_estimates.py [--cases noise,doublet,collective-dump] [--flight]
"""
from __future__ import annotations

import argparse
import collections
import time

import numpy as np
import scipy.linalg

import simmodheli as smh
from simmodheli import control, maneuvers
from simmodheli.cli.montecarlo import DEFAULT_NOISE

TIGHT = dict(rtol=1e-10, atol=1e-12, on_input_change="continue", method="fehlberg_13_7_8")
T = 0.02
STEPS = (1, 2, 4)


def case(name):
    """(heli, x0, U: the input of each 20 ms sample)."""
    if name == "noise":
        heli = smh.Helicopter()
        man = maneuvers.paper_maneuver()
        tp = heli.trim(speed=man.initial_speed)
        r = control.simulate_closed_loop(heli, control.design_lq(heli, tp), man, 2.0, noise=DEFAULT_NOISE, seed=7,
                                         accuracy="fast")
        return heli, np.asarray(tp.x), np.asarray(r.u)[:, :100]
    if name == "doublet":
        import bench_accuracy

        c = bench_accuracy.doublet_case(smh.Helicopter())
        return c.heli, c.x0, c.U
    import bench_fast_relinearization

    return bench_fast_relinearization.case(name)


def phi(A):
    """phi_0..phi_3 of A from the exponential of the augmented matrix."""
    n = A.shape[0]
    M = np.zeros((4 * n, 4 * n))
    M[:n, :n] = A
    for j in range(3):
        M[j * n:(j + 1) * n, (j + 1) * n:(j + 2) * n] = np.eye(n)
    E = scipy.linalg.expm(M)
    return [E[:n, j * n:(j + 1) * n] for j in range(4)]


class Etdrk4:
    """Cox & Matthews' ETDRK4 about L at x_L, with the embedded estimate of adaptive_etdrk4."""

    def __init__(self, heli, L, xL, h):
        self.heli, self.L, self.xL = heli, L, xL
        p0, p1, p2, p3 = phi(h * L)
        q0, q1, _, _ = phi(0.5 * h * L)
        self.E, self.E2, self.Q = p0, q0, 0.5 * h * q1
        self.B1, self.B2, self.B4 = h * (p1 - 3 * p2 + 4 * p3), h * (2 * p2 - 4 * p3), h * (4 * p3 - p2)

    def step(self, x, u):
        def N(y):
            return np.asarray(self.heli.derivatives(y, u)) - self.L @ (y - self.xL)

        d = x - self.xL
        n1 = N(x)
        a = self.E2 @ d + self.Q @ n1
        n2 = N(self.xL + a)
        b = self.E2 @ d + self.Q @ n2
        n3 = N(self.xL + b)
        c = self.E2 @ a + self.Q @ (2 * n3 - n1)
        n4 = N(self.xL + c)
        x_next = self.xL + self.E @ d + self.B1 @ n1 + self.B2 @ (n2 + n3) + self.B4 @ n4
        return x_next, self.B4 @ (n1 + n4 - n2 - n3)


def measure(name):
    heli, x0, U = case(name)
    opts, _ = control.accuracy_options(heli, "balanced")
    rtol, atol = opts.rtol, np.asarray(opts.atol_vector)
    sim = smh.Simulator(heli, x0, max_steps=10 ** 6, **TIGHT)
    ref = [x0]
    for j in range(U.shape[1]):
        ref.append(np.array(sim.step(U[:, j], T * (j + 1) - sim.t)))
    ref = np.array(ref).T
    L, _ = heli.jacobian(x0, U[:, 0])
    methods = {m: Etdrk4(heli, np.asarray(L), x0, T / m) for m in STEPS}
    rows, worst_state = [], []
    names = list(heli.state_names)
    for j in range(U.shape[1]):
        x, u, exact = ref[:, j], U[:, j], ref[:, j + 1]

        def norm(e):
            return np.max(np.abs(e) / (atol + rtol * np.abs(exact)))

        ends, est = {}, {}
        for m, method in methods.items():
            y, worst = x, 0.0
            for _ in range(m):
                y, e = method.step(y, u)
                worst = max(worst, norm(e))
            ends[m], est[m] = y, worst
        true = {m: norm(ends[m] - exact) for m in STEPS}
        worst_state.append(names[int(np.argmax(np.abs(ends[1] - exact) / (atol + rtol * np.abs(exact))))])
        diff = norm(ends[2] - ends[1])
        rows.append([true[m] for m in STEPS] + [est[m] / true[m] for m in STEPS]
                    + [diff / 15.0 / true[2], diff / true[1]])
    r = np.array(rows)
    active = r[:, 0] > 0.05
    print(f"=== {name}: {U.shape[1]} samples, {int(active.sum())} with a 1-step error above 5 % of the tolerance "
          f"(rtol {rtol:g}, the preset's atol)")
    beyond = r[:, 0] > 1.0
    print(f"  1-step result beyond the tolerance at {beyond.mean():.0%} of the samples, 2 steps at "
          f"{(r[:, 1] > 1.0).mean():.0%}; the state of the largest 1-step error: "
          + ", ".join(f"{n} {c}" for n, c in collections.Counter(worst_state).most_common(3)))
    print("  true error (tolerance units), median: " + ", ".join(
        f"{m} step{'s' if m > 1 else ''} {np.median(r[active, i]):.3g}" for i, m in enumerate(STEPS)))

    def pct(col):
        return " ".join(f"{v:.3g}" for v in np.percentile(r[active, col], [0, 10, 50, 90, 100]))

    for i, m in enumerate(STEPS):
        print(f"  embedded estimate / true, {m} step{'s' if m > 1 else ' '} a sample: {pct(3 + i)}")
    print(f"  Richardson (x2 - x1) / 15 / true error of x2:   {pct(6)}")
    print(f"  (x2 - x1) / true error of x1:                   {pct(7)}")


FLIGHT_CONFIGS = {"1 step a sample (fast)": dict(accuracy="fast"),
                  "2 steps a sample": dict(accuracy="fast", max_step=0.0101),
                  "balanced": dict(accuracy="balanced")}


def flight(seeds=(3, 7)):
    """The global error per group on the Monte Carlo's flight (--flight)."""
    from simmodheli import wind
    from simmodheli._accuracy_groups import group_errors

    heli = smh.Helicopter()
    man = maneuvers.paper_maneuver()
    lq = control.design_lq(heli, heli.trim(speed=man.initial_speed))
    gust = wind.DrydenTurbulence.low_altitude(airspeed=man.initial_speed, altitude=10.0, wind_20ft=5.0)
    for seed in seeds:
        kw = dict(noise=DEFAULT_NOISE, wind=gust, seed=seed)
        ref = control.simulate_closed_loop(heli, lq, man, man.t_final, method="fehlberg_13_7_8", accuracy="accurate",
                                           rtol=1e-10, atol=1e-12, max_steps=10 ** 6, **kw)
        print(f"=== the flight, seed {seed}: error over the peak excursion per group")
        for label, config in FLIGHT_CONFIGS.items():
            c0 = time.process_time()
            r = control.simulate_closed_loop(heli, lq, man, man.t_final, **config, **kw)
            cpu = time.process_time() - c0
            e = group_errors(heli.state_names, np.asarray(r.x), np.asarray(ref.x))
            print(f"  {label:24s} {r.stats['steps']:5d} steps {r.stats['rhs_evals']:5d} evaluations "
                  f"{1e3 * cpu:5.1f} ms CPU | " + ", ".join(f"{g} {100 * v:.2g} %" for g, v in e.items()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="noise,doublet,collective-dump")
    ap.add_argument("--flight", action="store_true", help="also the global error on the Monte Carlo's flight")
    args = ap.parse_args(argv)
    print("percentiles 0, 10, 50, 90, 100 over the active samples")
    for name in [c for c in args.cases.split(",") if c]:
        measure(name)
    if args.flight:
        flight()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
