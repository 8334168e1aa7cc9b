"""Headless matplotlib for the figure commands."""

from __future__ import annotations

from pathlib import Path

__all__ = ["pyplot", "save_figure"]


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, out: str | Path, dpi: int = 110, rect=None) -> Path:
    """Lay out (within ``rect`` of the figure, leaving the rest to e.g. a figure legend),
    write (making the folder) and close a figure; returns the path."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout(rect=rect)
    fig.savefig(out, dpi=dpi)
    pyplot().close(fig)
    return out
