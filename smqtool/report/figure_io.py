"""Saving figures: the one place a report figure becomes a file or PNG bytes.

Plot functions in :mod:`smqtool.report` take data and return a
:class:`matplotlib.figure.Figure` (object API with the Agg canvas, never pyplot:
no global backend state); the caller decides where it goes, in the manner of
python-control's split between ``timeresp`` (numerics) and ``timeplot`` (figures).
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from smqtool._atomic import atomic_path
from smqtool.errors import ArgumentError

__all__ = ["figure_png", "save_figure"]

#: Formats :func:`save_figure` writes, by suffix.
FORMATS = ("png", "pdf", "svg")


def save_figure(fig: Figure, path: str | os.PathLike[str], dpi: int = 100) -> Path:
    """Write ``fig`` to ``path`` atomically (temporary file, then rename); the format is the suffix's.

    Parameters
    ----------
    fig : Figure
    path : path
        ``.png``, ``.pdf`` or ``.svg`` (no suffix: PNG).
    dpi : int
        Resolution of raster formats [dots per inch].

    Returns
    -------
    Path
        ``path``.
    """
    target = Path(path)
    fmt = target.suffix.lstrip(".").lower() or "png"
    if fmt not in FORMATS:
        raise ArgumentError("format", f"{fmt!r} is not one of {', '.join(FORMATS)}")
    FigureCanvasAgg(fig)  # a figure made with Figure() has no canvas of its own until it is given one
    extra: dict[str, Any] = {"pil_kwargs": {"optimize": True}} if fmt == "png" else {}
    with atomic_path(target) as tmp:
        fig.savefig(tmp, dpi=dpi, format=fmt, **extra)
    return target


def figure_png(fig: Figure, dpi: int = 90) -> bytes:
    """``fig`` as PNG bytes (for embedding in a self-contained HTML report)."""
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()
