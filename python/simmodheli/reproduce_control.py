"""The closed-loop part of ``simmodheli reproduce``: the paper's manoeuvre under the LQ
controller with integral action (Figs. 14-20 of Cunha & Silvestre 2003), and two
manoeuvres beyond the paper with the gain-scheduled controller (hover to 10 m/s and
back; a coordinated turn). Writes PNG figures and CSV files and returns the lines of
``summary.md``."""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np

from . import control, maneuvers
from .helicopter import Helicopter

DEG = 180.0 / math.pi
SCHEDULE_SPEEDS = np.arange(0.0, 14.01, 2.0)

# MODEL.md section 6: the ranges the paper's Figs. 16-20 span.
PAPER_RANGES = {
    "collectives [deg] (Fig. 16)": (("theta0", "theta0t"), DEG, 2.5, 5.0),
    "cyclics [deg] (Fig. 17)": (("theta1c", "theta1s"), DEG, -0.2, 1.0),
    "v, w [m/s] (Fig. 18)": (("v", "w"), 1.0, -1.2, 0.2),
    "p, q, r [rad/s] (Fig. 19)": (("p", "q", "r"), 1.0, -0.06, 0.06),
    "Euler angles [deg] (Fig. 20)": (("phi", "theta", "psi"), DEG, -3.0, 3.0),
}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _series(res, name: str) -> np.ndarray:
    """A signal for the figures: angles in degrees, the heading as its change from the
    start, the altitude positive up from the start."""
    if name == "altitude":
        return -(res["z"] - res["z"][0])
    if name == "altitude_c":
        return -(res["z_c"] - res["z"][0])
    if name == "psi":
        return (res["psi"] - res["psi"][0]) * DEG
    if name in ("phi", "theta", "theta0", "theta0t", "theta1c", "theta1s"):
        return res[name] * DEG
    return res[name]


COLUMNS = ["u_c", "u", "altitude_c", "altitude", "theta0", "theta0t", "theta1c", "theta1s", "v", "w", "p", "q",
           "r", "phi", "theta", "psi"]
UNITS = {"u_c": "mps", "u": "mps", "altitude_c": "m", "altitude": "m", "v": "mps", "w": "mps", "p": "radps",
         "q": "radps", "r": "radps"}


def _write(out: Path, stem: str, res) -> None:
    cols = [_series(res, c) for c in COLUMNS]
    header = ["t_s"] + [f"{c}_{UNITS.get(c, 'deg')}" for c in COLUMNS]
    with (out / f"{stem}.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for k in range(res.t.size):
            w.writerow([f"{res.t[k]:.4f}"] + [f"{c[k]:.8g}" for c in cols])


def _figure(plt, out: Path, name: str, title: str, res, series: List[Tuple[str, str]], ylabel: str) -> None:
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for key, label in series:
        ax.plot(res.t, _series(res, key), label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=120)
    plt.close(fig)


def _overview(plt, out: Path, name: str, title: str, res) -> None:
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex=True)
    panels = [([("u_c", "u_c"), ("u", "u")], "[m/s]"), ([("altitude_c", "h_c"), ("altitude", "h")], "[m]"),
              ([("theta0", "θ0"), ("theta0t", "θ0t"), ("theta1c", "θ1c"), ("theta1s", "θ1s")], "[deg]"),
              ([("v", "v"), ("w", "w")], "[m/s]"), ([("p", "p"), ("q", "q"), ("r", "r")], "[rad/s]"),
              ([("phi", "φ"), ("theta", "θ"), ("psi", "ψ - ψ0")], "[deg]")]
    for ax, (series, unit) in zip(axes.flat, panels):
        for key, label in series:
            ax.plot(res.t, _series(res, key), label=label)
        ax.set_ylabel(unit)
        ax.grid(True)
        ax.legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=110)
    plt.close(fig)


def run(out: Path, heli: Helicopter) -> Tuple[Dict[str, object], List[str]]:
    plt = _plt()
    report: Dict[str, object] = {}

    # --- Figs. 14-20: the paper's manoeuvre about V_c = 2 m/s -----------------------------
    tp = heli.trim(speed=2.0)
    design = control.design_lq(heli, tp)
    man = maneuvers.paper_maneuver()
    res = control.simulate_closed_loop(heli, design, man, man.t_final, x0=tp.x, u0=tp.u)
    report["paper"] = res
    report["design"] = design
    _write(out, "fig14_20_paper_maneuver", res)
    figs = [
        ("fig14_forward_velocity", "Fig. 14: forward velocity", [("u_c", "u_c"), ("u", "u")], "[m/s]"),
        ("fig15_altitude", "Fig. 15: altitude (up, from the start)", [("altitude_c", "h_c"), ("altitude", "h")], "[m]"),
        ("fig16_collectives", "Fig. 16: collective commands", [("theta0", "θ0"), ("theta0t", "θ0t")], "[deg]"),
        ("fig17_cyclics", "Fig. 17: cyclic commands", [("theta1c", "θ1c"), ("theta1s", "θ1s")], "[deg]"),
        ("fig18_linear_velocities", "Fig. 18: linear velocities", [("v", "v"), ("w", "w")], "[m/s]"),
        ("fig19_angular_velocities", "Fig. 19: angular velocities", [("p", "p"), ("q", "q"), ("r", "r")], "[rad/s]"),
        ("fig20_euler_angles", "Fig. 20: Euler angles", [("phi", "φ"), ("theta", "θ"), ("psi", "ψ - ψ0")], "[deg]"),
    ]
    for name, title, series, ylabel in figs:
        _figure(plt, out, name, title, res, series, ylabel)

    # --- Beyond the paper: the scheduled controller -----------------------------------
    # Beyond the paper the reference feedforward is on: ramps and turns without steady error.
    sched = control.design_scheduled(heli, SCHEDULE_SPEEDS, reference_feedforward=True)
    report["scheduled"] = sched
    extra = {}
    for stem, title, m in (("fig21_speed_sweep", "Scheduled LQ: hover to 10 m/s and back",
                            maneuvers.speed_sweep(top_speed=10.0, acceleration=1.0)),
                           ("fig22_coordinated_turn", "Scheduled LQ: coordinated turn, 5 m/s, 0.2 rad/s",
                            maneuvers.coordinated_turn(speed=5.0, turn_rate=0.2, t_turn=10.0))):
        r = control.simulate_closed_loop(heli, sched, m, m.t_final)
        extra[stem] = r
        _write(out, stem, r)
        _overview(plt, out, stem, title, r)
    report["extra"] = extra
    return report, summary_lines(report)


def _range(res, names, scale) -> Tuple[float, float]:
    vals = np.concatenate([_series(res, n) if n in ("psi",) else res[n] * scale for n in names])
    return float(vals.min()), float(vals.max())


def summary_lines(report: Dict[str, object]) -> List[str]:
    res, design = report["paper"], report["design"]
    lines = ["", "## Closed loop: the paper's manoeuvre (Figs. 14-20)", "",
             "LQ state feedback with four integrators on e = (z_c - z, psi_c - psi, u_c - u, v_c - v), designed at "
             "the trim V = 2 m/s, 50 Hz, D-methodology implementation with anti-windup, actuators saturated at "
             "+-8 deg; the full nonlinear model integrated by CVODE between the samples. The heading is shown as "
             "its change from the trim heading.", "",
             "| what | paper | model | |", "|---|---|---|---|"]
    cross = ", ".join(f"{c.actuator} {c.highest:.1f}" for c in design.crossovers)
    lines.append(f"| loop crossover at each actuator [rad/s] | <= 30 | {cross} | "
                 f"{'met' if design.meets_bandwidth else 'NOT met'} |")
    for label, (names, scale, lo, hi) in PAPER_RANGES.items():
        a, b = _range(res, names, scale)
        inside = lo <= a and b <= hi
        lines.append(f"| {label} | {lo:g}..{hi:g} | {a:.3g}..{b:.3g} | {'inside' if inside else 'outside'} |")
    # The changes from the trim, for the ranges whose paper values include the trim.
    for label, names, axis in (("cyclics, largest change during the manoeuvre [deg]", ("theta1c", "theta1s"),
                                 "within Fig. 17's 1.2"),
                                ("roll, change during the manoeuvre [deg]", ("phi",), "within Fig. 20's 6")):
        span = max(float(np.ptp(res[n]) * DEG) for n in names)
        limit = 1.2 if "17" in axis else 6.0
        lines.append(f"| {label} | {axis} | {span:.2f} | {'inside' if span <= limit else 'outside'} |")
    e = res.error
    lines.append(f"| altitude tracking, max and final error [m] | (Fig. 15) | {np.abs(e[0]).max():.3f}, {abs(e[0, -1]):.4f} | |")
    lines.append(f"| forward speed tracking, max and final error [m/s] | (Fig. 14) | {np.abs(e[2]).max():.3f}, "
                 f"{abs(e[2, -1]):.4f} | |")
    lines.append(f"| solver | | {res.stats['steps']} CVODE steps for {res.t[-1]:.0f} s | |")
    for stem, r in report["extra"].items():
        lines.append(f"| {stem}: max altitude error [m], max \\|v\\| [m/s], commands [deg] | (beyond the paper) | "
                     f"{np.abs(r.error[0]).max():.3f}, {np.abs(r['v']).max():.3f}, "
                     f"{np.degrees(r.u.min()):.2f}..{np.degrees(r.u.max()):.2f} | {'ok' if r.success else 'failed'} |")
    lines += ["", "Figs. 21-22 use the gain-scheduled controller (designs at 0, 2, ..., 14 m/s) with the reference "
              "feedforward (the tracked states fed back as x - r), which follows ramps and turns without steady error.",
              "", "Figures: fig14..fig20 (paper manoeuvre), fig21 (hover to 10 m/s and back) and fig22 (coordinated "
              "turn) PNG files, with their CSV files."]
    return lines
