"""Calibration of the xtreme preset against the paper's published numbers (MODEL.md section 6),
freeing only what those numbers determine, with an identifiability report.

Every other value is fixed, with its source in the preset's note: the mass properties and
the layout from the component model (python/simmodheli/presets/components/xtreme.toml,
python/simmodheli/mass_properties.py), public specifications, the X-Cell 60 scaled by size,
or physics (the paddle's lift slope from its aspect ratio, Helmbold's lifting-surface
formula; the blade profile drag from section data at the blade Reynolds number).

The free values (FREE) and the published numbers that determine them (TARGETS):

  * mixer_flybar_arm: the bar's share c2 of the blade cyclic sets the with-bar hover phugoid,
    damping ratio -0.61 and natural frequency 0.89 rad/s (one value against two numbers: its
    damping ratio stays within -0.63..-0.66 over every plausible bar geometry, its frequency
    follows c2 and the bar's Lock number, which is fixed by the estimated paddle);
  * fus_area_x: the fuselage's frontal drag area sets the pitch attitude at 14 m/s, -2.5 deg
    (Fig. 8: pitch ~ drag / thrust).

The flybarless hover phugoid (-0.50, 1.30 rad/s) is a target too, but no plausible value
moves its damping ratio by more than 0.01 from -0.57: it is reported, not fitted (given up:
docs/airframes.md). Two values are set to satisfy the paper's qualitative results, which
bound them without determining them (SET; the report prints the interval each result
allows): the hub stiffness for Fig. 11 (the flybarless longitudinal partition at 2 m/s is
stable only above a stiffness) and the lateral shaft tilt for Fig. 8 (the roll inside
-2.5..0 deg at every speed).

The weights are issue 4's tolerances (0.05 in damping ratio, 10 % in natural frequency,
0.5 deg in pitch) taken as two standard deviations. The other published results are
checked, not fitted (CHECKS): the trim ranges of Figs. 6-8, the 322 rad/s bar mode, the
partitions of Fig. 11 and the directions of Fig. 12.

    python tools/calibrate_xtreme.py --report        # the preset: targets, checks, identifiability
    python tools/calibrate_xtreme.py --fit [--write] # fit the free values (and write them into the preset)
    python tools/calibrate_xtreme.py --components    # write the component model's values into the preset

Identifiability (--report): the sensitivity matrix S of the weighted targets to the free
values' logarithms (central differences, 1 % steps), its singular values (a value moves the
targets by at least the smallest one, in standard deviations, per 100 % change), each free
value's standard error from the Gauss-Newton covariance (S^T S)^-1 and the correlations
above 0.9 between free values.
"""
from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np

import simmodheli as smh

DEG = 180.0 / math.pi
PRESET = Path(__file__).resolve().parents[1] / "python" / "simmodheli" / "presets" / "xtreme.toml"

# key: (lower, upper, why those bounds are physical)
FREE: Dict[str, Tuple[float, float, str]] = {
    "mixer_flybar_arm": (0.008, 0.040, "flybar control arm 8..40 mm: arm/horn 0.4..2"),
    "fus_area_x": (0.005, 0.10, "frontal drag area of a 1.5 m model fuselage, 0.005..0.1 m^2"),
}
# Values the paper bounds without determining them: key -> (the check that bounds it, why).
SET: Dict[str, Tuple[str, str]] = {
    "mr_hinge_stiffness": ("Fig. 11 (without bar)", "the flybarless longitudinal partition at 2 m/s is stable only "
                           "above a hub stiffness"),
    "mr_shaft_tilt_lat": ("Fig. 8: roll", "the roll at every speed inside -2.5..0 deg: roll ~ -T_tr / W - f tilt"),
}


@dataclass(frozen=True)
class Target:
    label: str
    paper: float
    sigma: float   # one standard deviation (half issue 4's tolerance)
    fitted: bool


TARGETS: Dict[str, Target] = {
    "free_zeta": Target("hover phugoid, flybarless: damping ratio", -0.50, 0.025, False),
    "free_wn": Target("hover phugoid, flybarless: natural frequency [rad/s]", 1.30, 0.065, False),
    "bar_zeta": Target("hover phugoid, with bar: damping ratio", -0.61, 0.025, True),
    "bar_wn": Target("hover phugoid, with bar: natural frequency [rad/s]", 0.89, 0.0445, True),
    "pitch_14": Target("pitch attitude at 14 m/s [deg] (Fig. 8)", -2.5, 0.25, True),
}
SPEEDS = np.arange(0.0, 15.0)
SWEEPS = {"mixer_l1": (0.018, 0.030), "flybar_R2": (0.365, 0.620), "flybar_paddle_mass": (0.029, 0.045)}
LON, LAT = ["u", "w", "q", "theta"], ["v", "p", "r", "phi"]


def paddle_lift_slope(span: float, chord: float) -> float:
    """Helmbold's lifting-surface slope of a wing of aspect ratio A = span / chord:
    a = 2 pi A / (2 + sqrt(A^2 + 4)) [1/rad] (Helmbold 1942; Anderson, Fundamentals of
    Aerodynamics, low-aspect-ratio wings)."""
    A = span / chord
    return 2.0 * math.pi * A / (2.0 + math.sqrt(A * A + 4.0))


def with_free(base: smh.Parameters, values: Dict[str, float]) -> smh.Parameters:
    """The preset with these values; the paddle's lift slope follows its geometry."""
    p = base.replace(**{k: float(v) for k, v in values.items()})
    return p.replace(flybar_lift_slope=paddle_lift_slope(p.flybar_R2 - p.flybar_R1, p.flybar_paddle_chord))


def phugoid(h: smh.Helicopter):
    return max((m for m in h.linearize(h.trim()).modes() if m.motion == "phugoid"), key=lambda m: m.eigenvalue.real)


def target_values(p: smh.Parameters) -> Dict[str, float]:
    # The phugoid is the same with the first- and the second-order bar and with quasi-steady
    # or dynamic flapping (the paper's finding, tests/python/test_linear.py): the small models.
    h = smh.Helicopter(p, flapping="quasi_steady", flybar="first_order")
    free, bar = phugoid(h.with_options(flybar="none")), phugoid(h)
    return {"free_zeta": free.damping_ratio, "free_wn": free.natural_frequency, "bar_zeta": bar.damping_ratio,
            "bar_wn": bar.natural_frequency, "pitch_14": h.trim(speed=14.0)["theta"] * DEG}


def weighted(values: Dict[str, float], fitted_only: bool = True) -> np.ndarray:
    return np.array([(values[k] - t.paper) / t.sigma for k, t in TARGETS.items() if t.fitted or not fitted_only])


def sensitivity(base: smh.Parameters, rel_step: float = 0.01) -> np.ndarray:
    """S[i, j] = d(weighted target i) / d(ln free value j), every target (fitted or not)."""
    x0 = {k: base[k] for k in FREE}
    cols = []
    for k in FREE:
        up = target_values(with_free(base, dict(x0, **{k: x0[k] * (1 + rel_step)})))
        dn = target_values(with_free(base, dict(x0, **{k: x0[k] * (1 - rel_step)})))
        cols.append((weighted(up, False) - weighted(dn, False)) / (math.log(1 + rel_step) - math.log(1 - rel_step)))
    return np.column_stack(cols)


def identifiability(base: smh.Parameters) -> dict:
    S_all = sensitivity(base)
    fitted = np.array([t.fitted for t in TARGETS.values()])
    S = S_all[fitted]
    sv = np.linalg.svd(S, compute_uv=False)
    cov = np.linalg.inv(S.T @ S)  # in ln(value)
    se_rel = np.sqrt(np.diag(cov))
    corr = cov / np.outer(se_rel, se_rel)
    names = list(FREE)
    high = [(names[i], names[j], float(corr[i, j])) for i in range(len(names)) for j in range(i + 1, len(names))
            if abs(corr[i, j]) > 0.9]
    values = np.array([base[k] for k in names])
    return {"S": S_all, "singular_values": sv, "standard_errors": values * se_rel, "relative_errors": se_rel,
            "correlations": corr, "high_correlations": high, "names": names}


def _fig11_lon_no_bar(p: smh.Parameters) -> float:
    h = smh.Helicopter(p, flapping="quasi_steady", flybar="none")
    return float(h.linearize(h.trim(speed=2.0)).select(LON).eigenvalues().real.max())


def _roll_range(p: smh.Parameters) -> Tuple[float, float]:
    phi = [pt["phi"] * DEG for pt in smh.Helicopter(p).trim_sweep(SPEEDS, progress=False)]
    return min(phi), max(phi)


def _bisect(f, lo: float, hi: float, n: int = 30) -> float:
    """The root of f on [lo, hi] (f(lo), f(hi) of opposite signs)."""
    flo = f(lo)
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0) == (flo > 0):
            lo, flo = mid, f(mid)
        else:
            hi = mid
    return 0.5 * (lo + hi)


def set_intervals(p: smh.Parameters) -> Dict[str, Tuple[float, float]]:
    """What the paper's qualitative results allow for the SET values, the others held: the
    hub stiffness from which Fig. 11's flybarless longitudinal partition is stable, and the
    lateral shaft tilts that keep the roll inside -2.5..0 deg at every speed (the roll moves
    with the tilt one for one, less the hub's share: the ends by the secant)."""
    k_min = _bisect(lambda k: _fig11_lon_no_bar(p.replace(mr_hinge_stiffness=k)), 20.0, 1000.0, 20)
    t0 = p.mr_shaft_tilt_lat
    lo0, hi0 = _roll_range(p)
    d = 0.5 / DEG
    lo1, hi1 = _roll_range(p.replace(mr_shaft_tilt_lat=t0 + d))
    slope_lo, slope_hi = (lo1 - lo0) / d, (hi1 - hi0) / d  # deg of roll per rad of tilt (negative)
    tilt_max = t0 + (-2.5 - lo0) / slope_lo   # the most starboard tilt: the lowest roll at -2.5
    tilt_min = t0 + (0.0 - hi0) / slope_hi    # the most port tilt: the highest roll at 0
    return {"mr_hinge_stiffness": (k_min, math.inf), "mr_shaft_tilt_lat": (tilt_min, tilt_max)}


def checks(p: smh.Parameters) -> List[Tuple[str, str, bool]]:
    """The published results that are checked, not fitted: (what, the model's numbers, pass)."""
    h = smh.Helicopter(p)
    out = []
    pts = h.trim_sweep(SPEEDS, progress=False)
    t = np.array([[pt[k] * DEG for k in ("theta0", "theta0t", "theta1c", "theta1s", "phi", "theta")] for pt in pts])
    col, cyc, phi = t[:, :2], t[:, 2:4], t[:, 4]
    out.append(("Fig. 6: collectives inside 0..5 deg", f"theta0 {t[:, 0].min():.2f}..{t[:, 0].max():.2f}, "
                f"theta0t {t[:, 1].min():.2f}..{t[:, 1].max():.2f}", bool(col.min() >= 0 and col.max() <= 5)))
    k = int(np.argmin(t[:, 0]))
    out.append(("Fig. 6: main collective falls then rises", f"minimum at {SPEEDS[k]:.0f} m/s", 0 < k < len(SPEEDS) - 1))
    out.append(("Fig. 7: cyclics inside -1..1.5 deg", f"theta1c {t[:, 2].min():.2f}..{t[:, 2].max():.2f}, "
                f"theta1s {t[:, 3].min():.2f}..{t[:, 3].max():.2f}", bool(cyc.min() >= -1 and cyc.max() <= 1.5)))
    out.append(("Fig. 8: roll inside -2.5..0 deg at every speed", f"{phi.min():.2f}..{phi.max():.2f}",
                bool(phi.min() >= -2.5 and phi.max() <= 0)))
    out.append(("Fig. 8: pitch at 14 m/s within 0.5 deg of -2.5", f"{t[-1, 5]:.2f}", abs(t[-1, 5] + 2.5) <= 0.5))
    fast = [m for m in h.linearize(h.trim()).modes() if m.name == "bar fast"]
    out.append(("Fig. 10: bar fast mode within 5 rad/s of 322", f"{abs(fast[0].eigenvalue):.1f} rad/s" if fast else "none",
                bool(fast) and abs(abs(fast[0].eigenvalue) - 322) <= 5))
    for label, hh, lon, lat in (
            ("without bar", h.with_options(flapping="quasi_steady", flybar="none"), LON, LAT),
            ("with bar", h.with_options(flapping="quasi_steady", flybar="first_order"),
             LON + ["beta1c_flybar"], LAT + ["beta1s_flybar"])):
        lm = hh.linearize(hh.trim(speed=2.0))
        full, l_lon, l_lat = (lm.eigenvalues().real.max(), lm.select(lon).eigenvalues().real.max(),
                              lm.select(lat).eigenvalues().real.max())
        out.append((f"Fig. 11 ({label}): 6-DoF unstable, partitions stable",
                    f"max Re {full:.3f} / {l_lon:.3f} / {l_lat:.3f}", full > 0 and l_lon < 0 and l_lat < 0))
    nominal = phugoid(h).eigenvalue
    for key, (lo, hi) in SWEEPS.items():
        lam = phugoid(smh.Helicopter(p.replace(**{key: hi}))).eigenvalue
        want = -1 if key == "flybar_paddle_mass" else 1
        inside = 0.4 <= lam.real <= 0.65 and 0.6 <= lam.imag <= 0.8
        out.append((f"Fig. 12: {key} -> {hi} moves the phugoid {'left' if want < 0 else 'right'}"
                    + ("" if key == "flybar_R2" else ", inside Re 0.4..0.65, Im 0.6..0.8"),
                    f"{nominal:.3f} -> {lam:.3f}",
                    want * (lam.real - nominal.real) > 0 and (key == "flybar_R2" or inside)))
    return out


def report(p: smh.Parameters) -> dict:
    vals = target_values(p)
    print("Targets (paper, model, (model - paper) / sigma):")
    for k, t in TARGETS.items():
        print(f"  {t.label:55s} {t.paper:7.3f} {vals[k]:8.4f} {(vals[k] - t.paper) / t.sigma:+6.2f}"
              f"{'' if t.fitted else '   (not fitted: no free value moves it)'}")
    ident = identifiability(p)
    print("Free values (bounds; standard error from the Gauss-Newton covariance):")
    for k, se, rel in zip(ident["names"], ident["standard_errors"], ident["relative_errors"]):
        lo, hi, why = FREE[k]
        print(f"  {k:22s} {p[k]:.5g}  +- {se:.2g} ({100 * rel:.1f} %)   bounds {lo:g}..{hi:g}: {why}")
    print("Sensitivity of the weighted targets to ln(free value), rows " + ", ".join(TARGETS) + ":")
    print("  " + np.array2string(ident["S"], precision=3, suppress_small=True).replace("\n", "\n  "))
    print("Singular values (fitted targets):", np.array2string(ident["singular_values"], precision=4))
    print("Correlations above 0.9:", ident["high_correlations"] or "none")
    intervals = set_intervals(p)
    print("Values set to satisfy a qualitative result (not identifiable: the interval it allows, the others held):")
    for k, (check, why) in SET.items():
        lo, hi = intervals[k]
        unit = DEG if k.startswith("mr_shaft") else 1.0
        print(f"  {k:22s} {p[k] * unit:.4g} in [{lo * unit:.4g}, {hi * unit:.4g}]{' deg' if unit != 1.0 else ''}: "
              f"{check}: {why}")
    print("Checks:")
    res = checks(p)
    for what, model, ok in res:
        print(f"  [{'pass' if ok else 'FAIL'}] {what}: {model}")
    return {"targets": vals, "identifiability": ident, "checks": res, "set_intervals": intervals}


def fit(base: smh.Parameters) -> smh.Parameters:
    from scipy.optimize import least_squares

    names = list(FREE)
    lo = np.log([FREE[k][0] for k in names])
    hi = np.log([FREE[k][1] for k in names])

    def res(z):
        return weighted(target_values(with_free(base, dict(zip(names, np.exp(z))))))

    z0 = np.clip(np.log([base[k] for k in names]), lo + 1e-6, hi - 1e-6)
    sol = least_squares(res, z0, bounds=(lo, hi), diff_step=1e-3, x_scale=1.0)
    fitted = with_free(base, dict(zip(names, np.exp(sol.x))))
    for k, z in zip(names, sol.x):
        at = min(z - lo[names.index(k)], hi[names.index(k)] - z) < 1e-3
        print(f"{k} = {fitted[k]:.5g}   (was {base[k]:.5g}){'  AT A BOUND' if at else ''}")
    return fitted


def write(p: smh.Parameters, keys) -> None:
    """Puts these keys' values (6 significant digits, 0 below 1e-12 m) into the preset's text (the notes are
    kept: they are maintained by hand)."""
    text = PRESET.read_text()
    for k in keys:
        v = float(f"{p[k]:.6g}")
        v = 0.0 if abs(v) < 1e-12 else v  # rounding noise of a balance (the c.g. on the shaft)
        text, n = re.subn(rf"^{k} = {{ value = [^,]+,", f"{k} = {{ value = {v!r},", text, flags=re.M)
        if n != 1:
            raise ValueError(f"{PRESET}: key {k} not found once")
    PRESET.write_text(text)


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    base = smh.load_preset("xtreme")
    if "--components" in args:  # mass properties and layout from presets/components/xtreme.toml
        from simmodheli.mass_properties import model_parameters

        values = model_parameters("xtreme")
        write(base.replace(**values), list(values))
        return 0
    if "--fit" in args:
        p = fit(base)
        report(p)
        if "--write" in args:
            write(p, list(FREE))
        return 0
    report(base)
    return 0


if __name__ == "__main__":
    sys.exit(main())
