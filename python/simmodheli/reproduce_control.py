"""The closed-loop part of ``simmodheli reproduce``: the paper's manoeuvre under the LQ
controller with integral action (Figs. 14-20 of Cunha & Silvestre 2003), and two
manoeuvres beyond the paper with the gain-scheduled controller (hover to 10 m/s and
back; a coordinated turn). Writes PNG figures and CSV files and returns the lines of
``summary.md``."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np

from . import control, maneuvers
from ._io import csv_column, write_csv
from ._plotting import pyplot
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
#: The unit of each column that is not an angle in degrees.
UNITS = {"u_c": "m/s", "u": "m/s", "altitude_c": "m", "altitude": "m", "v": "m/s", "w": "m/s", "p": "rad/s",
         "q": "rad/s", "r": "rad/s"}


def write_run_csv(path: Path, res) -> Path:
    """The CSV of a closed-loop run: time, references, states and commands as the figures
    show them (angles in degrees), each column named with its unit (``name [unit]``)."""
    cols = [_series(res, c) for c in COLUMNS]
    header = [csv_column("t", "s")] + [csv_column(c, UNITS.get(c, "deg")) for c in COLUMNS]
    return write_csv(path, header, ([f"{res.t[k]:.4f}"] + [f"{c[k]:.8g}" for c in cols] for k in range(res.t.size)))


#: Legend symbols (mathtext) of the plotted signals.
SYMBOLS = {"u_c": r"$u_c$", "u": r"$u$", "altitude_c": r"$h_c$", "altitude": r"$h$", "theta0": r"$\theta_0$",
           "theta0t": r"$\theta_{0t}$", "theta1c": r"$\theta_{1c}$", "theta1s": r"$\theta_{1s}$", "v": r"$v$",
           "w": r"$w$", "p": r"$p$", "q": r"$q$", "r": r"$r$", "r_c": r"$r_c = \dot\psi_c$", "phi": r"$\phi$",
           "theta": r"$\theta$", "psi": r"$\psi - \psi_0$", "psi_c": r"$\psi_c - \psi_0$"}


def _signal(res, key: str) -> np.ndarray:
    """_series and the references only the figures show: the heading reference from the
    start heading [deg] and the turn-rate reference (its derivative) [rad/s]."""
    if key == "psi_c":
        return (res["psi_c"] - res["psi"][0]) * DEG
    if key == "r_c":
        return np.gradient(res["psi_c"], res.t)
    return _series(res, key)


def _legend(ax, fontsize=None) -> None:
    # Outside the axes, on the right: a legend never covers a curve.
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=fontsize)


def _plot(ax, res, keys) -> None:
    for key in keys:
        reference = key.endswith("_c")
        ax.plot(res.t, _signal(res, key), "--" if reference else "-", label=SYMBOLS[key],
                lw=1.0 if reference else 1.5)


def _figure(plt, out: Path, name: str, title: str, res, keys: List[str], ylabel: str) -> None:
    fig, ax = plt.subplots(figsize=(6, 3.5))
    _plot(ax, res, keys)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True)
    _legend(ax)
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=120)
    plt.close(fig)


#: The panels of an overview: signals and the axis label.
PANELS = [(["u_c", "u"], "speed [m/s]"), (["altitude_c", "altitude"], "altitude [m]"),
          (["theta0", "theta0t", "theta1c", "theta1s"], "commands [deg]"), (["v", "w"], "velocity [m/s]"),
          (["p", "q", "r_c", "r"], "rates [rad/s]"), (["phi", "theta", "psi_c", "psi"], "attitude [deg]")]


def overview(plt, out: Path, name: str, title: str, res, ground_track: bool = False) -> None:
    """Six panels of a closed-loop run (references dashed; legends beside the panels) and,
    with ``ground_track``, the ground track (north against east) beside them."""
    if ground_track:
        fig = plt.figure(figsize=(15, 8))
        grid = fig.add_gridspec(3, 3, width_ratios=(1, 1, 1.1))
        axes = [fig.add_subplot(grid[i, j]) for i in range(3) for j in range(2)]
        for ax in axes[1:]:
            ax.sharex(axes[0])
        track = fig.add_subplot(grid[:, 2])
    else:
        fig, grid_axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
        axes = list(grid_axes.flat)
    for ax, (keys, label) in zip(axes, PANELS):
        _plot(ax, res, keys)
        ax.set_ylabel(label)
        ax.grid(True)
        _legend(ax, fontsize=8)
    for ax in axes[-2:]:
        ax.set_xlabel("time [s]")
    if ground_track:
        north, east = res["x"], res["y"]
        track.plot(east, north, label="flown")
        track.plot(east[0], north[0], "o", color="k", label="start")
        track.plot(east[-1], north[-1], "s", color="k", label="end")
        track.set_xlabel("east [m]")
        track.set_ylabel("north [m]")
        track.set_aspect("equal", adjustable="datalim")
        track.set_title("ground track")
        track.grid(True)
        track.legend(loc="best", fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=110)
    plt.close(fig)


def run(out: Path, heli: Helicopter) -> Tuple[Dict[str, object], List[str]]:
    plt = pyplot()
    report: Dict[str, object] = {}

    # --- Figs. 14-20: the paper's manoeuvre about V_c = 2 m/s -----------------------------
    tp = heli.trim(speed=2.0)
    design = control.design_lq(heli, tp)
    man = maneuvers.paper_maneuver()
    res = control.simulate_closed_loop(heli, design, man, man.t_final, x0=tp.x, u0=tp.u)
    report["paper"] = res
    report["design"] = design
    write_run_csv(out / "fig14_20_paper_maneuver.csv", res)
    figs = [
        ("fig14_forward_velocity", "Fig. 14: forward velocity", ["u_c", "u"], "[m/s]"),
        ("fig15_altitude", "Fig. 15: altitude (up, from the start)", ["altitude_c", "altitude"], "[m]"),
        ("fig16_collectives", "Fig. 16: collective commands", ["theta0", "theta0t"], "[deg]"),
        ("fig17_cyclics", "Fig. 17: cyclic commands", ["theta1c", "theta1s"], "[deg]"),
        ("fig18_linear_velocities", "Fig. 18: linear velocities", ["v", "w"], "[m/s]"),
        ("fig19_angular_velocities", "Fig. 19: angular velocities", ["p", "q", "r"], "[rad/s]"),
        ("fig20_euler_angles", "Fig. 20: Euler angles", ["phi", "theta", "psi"], "[deg]"),
    ]
    for name, title, keys, ylabel in figs:
        _figure(plt, out, name, title, res, keys, ylabel)

    # --- Beyond the paper: the scheduled controller -----------------------------------
    # Beyond the paper the reference feedforward is on: ramps and turns without steady error.
    sched = control.design_scheduled(heli, SCHEDULE_SPEEDS, reference_feedforward=True)
    report["scheduled"] = sched
    extra = {}
    for stem, title, m, track in (
            ("fig21_speed_sweep", "Fig. 21 (beyond the paper): scheduled LQ, hover to 10 m/s and back",
             maneuvers.speed_sweep(top_speed=10.0, acceleration=1.0), False),
            ("fig22_coordinated_turn", "Fig. 22 (beyond the paper): scheduled LQ, coordinated turn at 5 m/s, 0.2 rad/s",
             maneuvers.coordinated_turn(speed=5.0, turn_rate=0.2, t_turn=10.0), True)):
        r = control.simulate_closed_loop(heli, sched, m, m.t_final)
        extra[stem] = r
        write_run_csv(out / f"{stem}.csv", r)
        overview(plt, out, stem, title, r, ground_track=track)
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
    lines.append(f"| solver | | {res.stats['steps']} integrator steps for {res.t[-1]:.0f} s | |")
    for stem, r in report["extra"].items():
        lines.append(f"| {stem}: max altitude error [m], max \\|v\\| [m/s], commands [deg] | (beyond the paper) | "
                     f"{np.abs(r.error[0]).max():.3f}, {np.abs(r['v']).max():.3f}, "
                     f"{np.degrees(r.u.min()):.2f}..{np.degrees(r.u.max()):.2f} | {'ok' if r.success else 'failed'} |")
    lines += ["", "Figs. 21-22 use the gain-scheduled controller (designs at 0, 2, ..., 14 m/s) with the reference "
              "feedforward (the tracked states fed back as x - r), which follows ramps and turns without steady error.",
              "", "Figures: fig14..fig20 (paper manoeuvre), fig21 (hover to 10 m/s and back) and fig22 (coordinated "
              "turn) PNG files, with their CSV files."]
    return lines
