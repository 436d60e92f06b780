"""Command line: ``simmodheli reproduce --out DIR`` (the paper's results) and ``simmodheli demo``."""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .demo import rigid_body_demo


def _write_csv(path: Path, header, rows) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def cmd_demo(args: argparse.Namespace) -> int:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report = rigid_body_demo(t_final=args.t_final)
    res = report["result"]
    _write_csv(out / "rigid_body_tumble.csv", ["t"] + list(res.state_names),
               np.column_stack([res.t, res.x.T]).tolist())
    lines = [
        f"SimModHeli {__version__}: rigid-body demonstration on the default airframe ({report['airframe']})",
        f"  torque-free tumble, {args.t_final:g} s, CVODE BDF with the exact Jacobian:"
        f" {res.stats['steps']} steps, {res.stats['rhs_evals']} rhs evaluations, {res.stats['jac_evals']} Jacobians",
        f"  kinetic energy drift        {report['energy_drift']:.3e} (relative)",
        f"  angular momentum drift      {report['momentum_drift']:.3e} (relative, earth axes)",
        f"  free fall, 2 s: z error     {report['free_fall_error']:.3e} m against 1/2 g t^2",
        f"  wrote {out / 'rigid_body_tumble.csv'}",
    ]
    text = "\n".join(lines)
    (out / "summary.md").write_text(text + "\n")
    print(text)
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import run

    out = Path(args.out)
    run(out)
    text = (out / "summary.md").read_text()
    print(text)
    print(f"wrote the figures, their CSV files and summary.md to {out}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="simmodheli", description=__doc__)
    parser.add_argument("--version", action="version", version=f"simmodheli {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", help="rigid-body demonstration on the default airframe")
    p.add_argument("--out", default="results", help="output folder (default: results)")
    p.add_argument("--t-final", type=float, default=20.0, help="simulated time [s]")
    p.set_defaults(func=cmd_demo)
    p = sub.add_parser("reproduce", help="the paper's Figs. 6-12 and summary.md for the default airframe")
    p.add_argument("--out", default="results", help="output folder (default: results)")
    p.set_defaults(func=cmd_reproduce)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
