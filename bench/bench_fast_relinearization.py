"""The `fast` preset (ETDRK4) where the rotor modes move: an X-Cell throttle cut with the
collective to -2 deg in 0.5 s (rotor speed "throttle"), and a collective dump to near-zero
thrust at constant speed; per state group the max error over the group's peak excursion
against a tight run, with L frozen (relinearization_threshold 0), with the preset's rule
(L taken again where Omega / mr_omega moved by 3 %) and other thresholds, and the
Jacobians taken. Then the paper's manoeuvre: its Jacobians and wall time.
  python bench/bench_fast_relinearization.py [--thresholds 0,preset,0.05,0.01] [--cases ...]"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

import simmodheli as smh
from simmodheli import _core, control, maneuvers
from simmodheli._accuracy_groups import group_errors
from simmodheli._solver_settings import run_options

TIGHT = dict(rtol=1e-10, atol=1e-12, on_input_change="continue", method="fehlberg_13_7_8")


def case(name):
    """(heli, x0, U: inputs per 20 ms sample)."""
    xcell = smh.load_preset("xcell60")
    n = 100  # 2 s
    ramp = np.clip((np.arange(n) + 1) * 0.02 / 0.5, 0.0, 1.0)
    if name == "throttle-cut":
        heli = smh.Helicopter(xcell, rotor_speed="throttle")
        tp = heli.trim(altitude=100.0)
        U = np.repeat(np.asarray(tp.u)[:, None], n, axis=1)
        U[4] = 0.0
        U[0] = tp.u[0] + ramp * (math.radians(-2.0) - tp.u[0])
    elif name == "collective-dump":  # at constant speed
        heli = smh.Helicopter(xcell)
        tp = heli.trim(altitude=100.0)
        U = np.repeat(np.asarray(tp.u)[:, None], n, axis=1)
        U[0] = tp.u[0] + ramp * (math.radians(0.0) - tp.u[0])
    else:
        raise ValueError(f"case = {name!r}: expected throttle-cut or collective-dump")
    return heli, np.asarray(tp.x), U


def run(heli, x0, U, threshold=None, **kw):
    opts, policy = run_options(heli, max_steps=10 ** 7, **kw)  # kw: solver settings by name
    if threshold is not None:
        opts.relinearization_threshold = threshold
    sim = _core.Simulator(heli.core, x0, 0.0, opts, policy)
    X = [x0]
    for j in range(U.shape[1]):
        X.append(np.array(sim.step(U[:, j], 0.02 * (j + 1) - sim.t)))
    return np.array(X).T, sim.stats.as_dict()


def errors(heli, x, ref):
    return group_errors(heli.state_names, x, ref)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--thresholds", default="0,preset")
    ap.add_argument("--cases", default="throttle-cut,collective-dump,paper")
    a = ap.parse_args()
    ths = [None if t == "preset" else float(t) for t in a.thresholds.split(",")]
    for name in a.cases.split(","):
        if name == "paper":
            continue
        heli, x0, U = case(name)
        ref, _ = run(heli, x0, U, **TIGHT)
        om = heli.state_names.index("omega") if "omega" in heli.state_names else None
        if om is not None:
            print(f"{name}: omega {ref[om, 0]:.0f} -> {ref[om, -1]:.0f} rad/s")
        for th in ths:
            x, st = run(heli, x0, U, threshold=th, accuracy="fast")
            e = errors(heli, x, ref)
            print(f"  threshold {'preset' if th is None else th}: jac_evals {st['jac_evals']}; "
                  + ", ".join(f"{g} {v:.2g}" for g, v in e.items()))
    if "paper" in a.cases:
        heli = smh.Helicopter()
        tp = heli.trim(speed=2.0)
        ctl = control.design_lq(heli, tp)
        man = maneuvers.paper_maneuver()
        ref = control.simulate_closed_loop(heli, ctl, man, 12.0, x0=tp.x, u0=tp.u, **TIGHT)
        r0 = control.simulate_closed_loop(heli, ctl, man, 12.0, x0=tp.x, u0=tp.u, accuracy="fast")
        print("paper: preset jac_evals", r0.stats["jac_evals"], "steps", r0.stats["steps"],
              {g: f"{v:.2g}" for g, v in errors(heli, r0.x, ref.x).items()})
        best = {}
        for rep in range(5):
            for lab in ("preset",):
                t0 = time.perf_counter()
                control.simulate_closed_loop(heli, ctl, man, 12.0, x0=tp.x, u0=tp.u, accuracy="fast")
                best[lab] = min(best.get(lab, 1e9), time.perf_counter() - t0)
        print("paper wall time (best of 5):", {k: f"{v * 1e3:.1f} ms" for k, v in best.items()})


if __name__ == "__main__":
    main()
