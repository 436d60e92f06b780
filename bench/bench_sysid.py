"""System identification: a 5-parameter frequency-domain fit of the X-Treme to three records
(hover, 5 m/s and 10 m/s, each flown closed loop with Morelli's orthogonal multisines on the
four actuators at once, 90 s at 50 Hz, sensor noise), with the model's responses from the
exact (automatic-differentiation) linearization, against the same fit with the linearization
by central differences, in the same run. Target: under 30 s on the 2-core machine.

    python bench/bench_sysid.py
"""
from __future__ import annotations

import time

import numpy as np

import simmodheli as smh
from simmodheli import control, sysid

FREE = {"mr_hinge_stiffness": 1.25, "Ixx": 0.85, "Iyy": 1.15, "Izz": 1.2, "mr_lift_slope": 0.9}
NOISE = {"p": 0.005, "q": 0.005, "r": 0.005, "w": 0.02, "u": 0.02, "v": 0.02,
         "phi": 0.002, "theta": 0.002, "psi": 0.002}
TARGET_S = 30.0


def records():
    p = smh.load_preset("xtreme")
    truth = smh.Helicopter(p.replace(**{k: f * p[k] for k, f in FREE.items()}))
    out = []
    for k, speed in enumerate((0.0, 5.0, 10.0)):
        tp = truth.trim(speed=speed)
        lq = control.design_lq(truth, tp)
        t = np.arange(4500) * lq.sample_time
        sig = sysid.multisine(t, n_inputs=4, f_min_hz=0.1, f_max_hz=6.0,
                              magnitude=np.radians([3.0, 1.5, 1.5, 3.0]), seed=k)
        out.append(sysid.sweep_flight(truth, lq, ["theta0", "theta1c", "theta1s", "theta0t"], trim=tp,
                                      duration=90.0, signal=sig, noise=NOISE, seed=k, accuracy="fast"))
    return truth, out


def main() -> None:
    t0 = time.perf_counter()
    truth, recs = records()
    t1 = time.perf_counter()
    print(f"three 90 s multisine flights: {t1 - t0:.2f} s")
    heli = smh.Helicopter()
    results = {}
    for lin in ("exact", "finite_difference"):
        t = time.perf_counter()
        res = sysid.fit(heli, recs, free=list(FREE), linearization=lin)
        results[lin] = (time.perf_counter() - t, res)
    te, re_ = results["exact"]
    tf, rf = results["finite_difference"]
    print(f"5-parameter fit to 3 records, exact linearization: {te:.2f} s ({re_.nfev} model evaluations, "
          f"J average {re_.J_average:.3g})")
    print(f"same fit, finite-difference linearization: {tf:.2f} s ({rf.nfev} evaluations): "
          f"{tf / te:.2f}x the exact one's time")
    for k in FREE:
        print(f"  {k}: truth {truth.params[k]:.5g}, exact {re_.estimates[k]:.5g} +- {re_.cr_bound[k]:.2g} "
              f"({re_.cr_percent[k]:.1f} %), finite differences {rf.estimates[k]:.5g}")
    print(f"target: the exact fit under {TARGET_S:g} s: {'met' if te < TARGET_S else 'NOT met'} ({te:.1f} s)")


if __name__ == "__main__":
    main()
