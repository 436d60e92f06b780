"""The package's version, for every module that records it (the package's ``__version__``
is this one): the installed distribution's, else the compiled core's (a build tree)."""
from importlib import metadata as _metadata

from . import _core

try:
    __version__ = _metadata.version("simmodheli")
except _metadata.PackageNotFoundError:  # running from a build tree
    __version__ = _core.__version__
