"""``simmodheli demo``: the rigid-body demonstration (:mod:`simmodheli.demo`) as a CSV and
a summary."""
from __future__ import annotations

import argparse
import math

import numpy as np

from .common import csv_column, output_folder, write_csv

#: Longest demo run [s] (50 samples per second are kept in memory and written).
DEMO_MAX_T_FINAL = 3600.0
COMMANDS = {"demo": "a rigid-body demonstration (torque-free tumble, free fall)"}


def add_parsers(sub) -> None:
    p = sub.add_parser("demo", description="A rigid-body demonstration on the default airframe's mass properties.")
    p.add_argument("--out", default="results/demo", help="output folder (default: results/demo)")
    p.add_argument("--t-final", type=float, default=20.0,
                   help=f"simulated time [s], in (0, {DEMO_MAX_T_FINAL:g}] (default: 20)")
    p.set_defaults(func=cmd_demo)


def cmd_demo(args: argparse.Namespace) -> int:
    from .._version import __version__
    from .._tables import STATE_UNITS
    from ..demo import rigid_body_demo

    t_final = args.t_final
    if not (math.isfinite(t_final) and 0 < t_final <= DEMO_MAX_T_FINAL):
        raise ValueError(f"--t-final {t_final:g}: must be a number of seconds in (0, {DEMO_MAX_T_FINAL:g}]")
    with output_folder(args.out, "demo") as folder:
        args._folder = folder
        out = folder.staging
        report = rigid_body_demo(t_final=t_final)
        res = report["result"]
        write_csv(out / "rigid_body_tumble.csv",
                  [csv_column("t", "s")] + [csv_column(s, STATE_UNITS[s]) for s in res.state_names],
                  np.column_stack([res.t, res.x.T]).tolist())
        lines = [
            f"# SimModHeli {__version__}: rigid-body demonstration on the default airframe ({report['airframe']})",
            "",
            f"- torque-free tumble, {t_final:g} s, CVODE BDF with the exact Jacobian: {res.stats['steps']} steps, "
            f"{res.stats['rhs_evals']} rhs evaluations, {res.stats['jac_evals']} Jacobians",
            f"- kinetic energy drift: {report['energy_drift']:.3e} (relative)",
            f"- angular momentum drift: {report['momentum_drift']:.3e} (relative, earth axes)",
            f"- free fall, 2 s: z error {report['free_fall_error']:.3e} m against 1/2 g t^2",
        ]
        text = "\n".join(lines)
        (out / "summary.md").write_text(text + "\n")
    print(text)
    print(folder.report())
    return 0
