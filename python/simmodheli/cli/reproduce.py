"""``simmodheli reproduce``: the paper's figures, their CSV files and summary.md, written by
the library module :mod:`simmodheli.reproduce` into the output folder."""
from __future__ import annotations

import argparse

from .common import add_preset, load_airframe, output_folder

COMMANDS = {"reproduce": "the paper's Figs. 6-12 and 14-22 and summary.md (the main job)"}


def add_parsers(sub) -> None:
    p = sub.add_parser("reproduce", description="The paper's Figs. 6-12 and 14-22 as PNG and CSV, and summary.md "
                                                "with the published numbers beside the model's.")
    p.add_argument("--out", default="results", help="output folder (default: results)")
    add_preset(p)
    p.set_defaults(func=cmd_reproduce)


def cmd_reproduce(args: argparse.Namespace) -> int:
    from ..reproduce import run

    params = load_airframe(args.preset)
    with output_folder(args.out, "reproduce") as folder:
        args._folder = folder
        run(folder.staging, params, airframe=args.preset)
        text = (folder.staging / "summary.md").read_text()
    print(text)
    print(folder.report())
    return 0
