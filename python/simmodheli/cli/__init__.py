"""The command line, ``simmodheli COMMAND``: one module per command (reproduce, fly, demo,
fmu, montecarlo, and sysid's sweep and identify), ``common`` for what they share (the
arguments, output folders, CSV files, figures) and ``commands`` for the parser and
:func:`main`. Only this package and ``simmodheli.__main__`` import it: the library never
imports the command line."""
from ..parameters import load_airframe  # noqa: F401  (its home is simmodheli.parameters)
from .commands import build_parser, main

__all__ = ["build_parser", "load_airframe", "main"]
