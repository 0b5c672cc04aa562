"""Figures without pyplot state (safe on headless machines), saved atomically as PNG, SVG or PDF."""

from __future__ import annotations

import os
from typing import Optional

#: Formats a figure file may have (by extension).
FIGURE_FORMATS = ("png", "svg", "pdf")


def new_figure(filename: Optional[str | os.PathLike[str]], size: tuple[float, float], dpi: int = 120):
    """A figure to save (no pyplot: nothing global, no display needed), or with ``filename`` None a
    pyplot figure the caller's backend shows (inline in notebooks)."""
    if filename is None:
        import matplotlib.pyplot as plt

        return plt.figure(figsize=size, dpi=dpi)
    from matplotlib.figure import Figure

    return Figure(figsize=size, dpi=dpi)


def figure_format(filename: str | os.PathLike[str]) -> str:
    """The format of a figure file from its extension; refuses anything but .png, .svg, .pdf."""
    from ..files import OutputFileError

    fmt = os.path.splitext(os.fspath(filename))[1].lstrip(".").lower() or "png"
    if fmt not in FIGURE_FORMATS:
        raise OutputFileError(f"plot {filename}: the format .{fmt} is not one of .png, .svg, .pdf")
    return fmt


def save_figure(fig, filename: Optional[str | os.PathLike[str]]) -> None:
    """Write the figure when a filename is given (atomically: a failed write leaves no partial file)."""
    if filename is None:
        return
    from ..files import write_with

    fmt = figure_format(filename)
    write_with(filename, lambda path: fig.savefig(path, format=fmt), "plot")
