"""matplotlib for the package's figures: the Agg backend (files, no screen), imported only
when a figure is drawn, so that the library imports without matplotlib."""
from __future__ import annotations

from pathlib import Path


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, dpi: int = 110, **savefig) -> Path:
    """Write ``fig`` to ``path`` whole or not at all (in the format of its suffix), then close it."""
    from ._io import write_atomic

    path = Path(path)
    try:
        return write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".") or "png",
                                                          **savefig))
    finally:
        pyplot().close(fig)
