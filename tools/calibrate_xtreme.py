"""Calibration of the estimated values of the `xtreme` preset against the paper's published
numbers (MODEL.md section 6), by bounded least squares (scipy.optimize.least_squares).

Only values marked "estimated (to be calibrated)" move, each inside physically plausible
bounds; the published targets are weighted by the tolerances of issue 4 (0.05 in damping
ratio, 10 % in natural frequency) and the trim ranges of Figs. 6-8.

    python tools/calibrate_xtreme.py            # prints the calibrated values and the fit
"""
import math

import numpy as np
from scipy.optimize import least_squares

import simmodheli as smh

DEG = 180 / math.pi
# key: (lower, upper) bounds; physically plausible for a 1.8 m, 8.5 kg model helicopter.
FREE = {
    "Ixx": (0.15, 0.45),
    "Iyy": (0.30, 0.90),
    "mr_hub_z": (-0.35, -0.20),
    "mr_hinge_stiffness": (30.0, 200.0),
    "flybar_R1": (0.20, 0.33),
    "fus_area_x": (0.01, 0.10),
    "tr_radius": (0.13, 0.20),
    "tr_chord": (0.025, 0.050),
}
TARGETS = {"free": (-0.50, 1.30), "bar": (-0.61, 0.89)}


def phugoid(h):
    ms = [m for m in h.linearize(h.trim()).modes() if m.name == "phugoid"]
    return max(ms, key=lambda m: m.eigenvalue.real)


def residuals(z, base):
    p = base.replace(**{k: float(v) for k, v in zip(FREE, z)})
    h = smh.Helicopter(p)
    out = []
    try:
        for key, hh in (("free", h.with_options(flybar="none")), ("bar", h)):
            m = phugoid(hh)
            zt, wt = TARGETS[key]
            out += [(m.damping_ratio - zt) / 0.05, (m.natural_frequency / wt - 1) / 0.10]
        pts = h.trim_sweep([0.0, 7.0, 14.0], progress=False)
        th0t = max(pt["theta0t"] for pt in pts) * DEG
        cyc = np.array([[pt["theta1c"], pt["theta1s"]] for pt in pts]) * DEG
        out.append((pts[-1]["theta"] * DEG + 2.5) / 0.5)           # Fig. 8: -2.5 deg at 14 m/s
        out.append(max(0.0, th0t - 5.0))                            # Fig. 6: inside 0..5 deg
        out.append(max(0.0, cyc.max() - 1.5) + max(0.0, -1.0 - cyc.min()))  # Fig. 7
    except (smh.SolverError, ValueError):
        return np.full(7, 1e3)
    return np.array(out)


def main():
    base = smh.load_preset("xtreme")
    z0 = np.array([base[k] for k in FREE])
    lo, hi = np.array([b[0] for b in FREE.values()]), np.array([b[1] for b in FREE.values()])
    r0 = residuals(z0, base)
    sol = least_squares(residuals, np.clip(z0, lo, hi), bounds=(lo, hi), args=(base,), diff_step=1e-3,
                        max_nfev=300)
    print("start residuals", np.round(r0, 3))
    print("fit residuals  ", np.round(sol.fun, 3), "cost", sol.cost)
    for k, v in zip(FREE, sol.x):
        print(f"{k} = {v:.4g}   (was {base[k]:.4g})")


if __name__ == "__main__":
    main()
