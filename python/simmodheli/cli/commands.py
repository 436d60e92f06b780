"""simmodheli: flight dynamics of model-scale helicopters with a Bell-Hiller bar.

Each command writes into --out; its files are whole or absent (written aside and moved
into place when the run succeeds, summary.md last). Bad input and OS errors are one line
on stderr and exit code 2; Ctrl-C exits 130 and SIGTERM 143, leaving --out as it was.
"""
from __future__ import annotations

import argparse
import sys

from . import demo, fly, fmu, montecarlo, reproduce, sysid
from .._io import run_command

#: The command modules, in the order --help lists them: each has COMMANDS (name: one line)
#: and add_parsers(sub).
MODULES = (reproduce, fly, demo, fmu, montecarlo, sysid)


def command_lines() -> dict:
    """Every command's name and its line in --help, in order."""
    return {name: line for m in MODULES for name, line in m.COMMANDS.items()}


def build_parser() -> argparse.ArgumentParser:
    from .._version import __version__

    head, tail = __doc__.split("\n\n", 1)
    # The commands are listed once, here: their parsers have no help= of their own, which
    # argparse would list a second time under COMMAND.
    listing = "Commands:\n" + "\n".join(f"  {name:<11} {line}" for name, line in command_lines().items())
    parser = argparse.ArgumentParser(prog="simmodheli", description=head, epilog=f"{listing}\n\n{tail.strip()}",
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"simmodheli {__version__}",
                        help="print the version and exit")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                help="one of the commands below; simmodheli COMMAND --help for its options")
    for m in MODULES:
        m.add_parsers(sub)
    missing = set(sub.choices) ^ set(command_lines())
    assert not missing, f"commands without a line in --help, or lines without a command: {sorted(missing)}"
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from .._core import SolverError

    args._folder = None
    return run_command(args.command, lambda: args.func(args), expected=(ValueError, SolverError),
                       folder=lambda: args._folder)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
