"""Trackability maps of studies (``pmsing plot-study``)."""

from __future__ import annotations

import os
from typing import Optional

import numpy as np

from .figure_file import new_figure, save_figure


def plot_line_study(frame, filename: Optional[str | os.PathLike[str]] = None, title: str = ""):
    """Crossing point × crossing angle of a ``line`` study: red untrackable, grey outside the workspace
    or failed, and trackable cases coloured by their time-optimal duration (or green without plans)."""
    import matplotlib.colors as colors

    xs, angles = np.unique(frame["point_x"]), np.unique(frame["angle_deg"])
    index_x = {v: k for k, v in enumerate(xs)}
    index_a = {v: k for k, v in enumerate(angles)}
    status = np.full((angles.size, xs.size), np.nan)
    duration = np.full((angles.size, xs.size), np.nan)
    for _, row in frame.iterrows():
        i, j = index_a[row["angle_deg"]], index_x[row["point_x"]]
        if row["error"]:
            status[i, j] = 0
        elif row["trackable"]:
            status[i, j] = 2
            if row.get("duration") is not None and np.isfinite(row.get("duration") or np.nan):
                duration[i, j] = row["duration"]
        else:
            status[i, j] = 1
    fig = new_figure(filename, (9.5, 6.0))
    ax = fig.add_subplot()
    extent = (xs[0], xs[-1], angles[0], angles[-1]) if xs.size > 1 and angles.size > 1 else None
    categorical = colors.ListedColormap(["#c8c8c8", "#d62728", "#2ca02c"])
    ax.imshow(status, origin="lower", aspect="auto", cmap=categorical, vmin=-0.5, vmax=2.5, extent=extent,
              interpolation="nearest")
    legend = [("outside the workspace / failed", "#c8c8c8"), ("untrackable", "#d62728")]
    if np.any(np.isfinite(duration)):
        image = ax.imshow(duration, origin="lower", aspect="auto", cmap="viridis", extent=extent,
                          interpolation="nearest")
        fig.colorbar(image, ax=ax, label="time-optimal duration (s)")
    else:
        legend.append(("trackable", "#2ca02c"))
    for label, colour in legend:
        ax.plot([], [], "s", color=colour, ms=9, label=label)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, fontsize=8, frameon=False)
    ax.set_xlabel("crossing point x (m)")
    ax.set_ylabel("crossing angle (degrees from the x axis)")
    counts = {"trackable": int(np.sum(status == 2)), "untrackable": int(np.sum(status == 1)),
              "outside/failed": int(np.sum(status == 0))}
    ax.set_title(title or ("trackability of straight crossings — " + ", ".join(f"{k} {v}" for k, v in counts.items())),
                 fontsize=10)
    fig.tight_layout()
    save_figure(fig, filename)
    return fig


def plot_design_study(frame, x_name: str, y_name: str, filename: Optional[str | os.PathLike[str]] = None,
                      title: str = ""):
    """Design parameter × design parameter: colour = the fraction of the path library trackable (robust
    studies: robustly within the tolerance), each cell annotated with it and, where all paths pass,
    the slowest plan's duration (s)."""
    xs, ys = np.unique(frame[x_name]), np.unique(frame[y_name])
    fraction = np.full((ys.size, xs.size), np.nan)
    slowest = np.full((ys.size, xs.size), np.nan)
    failed = np.zeros((ys.size, xs.size), dtype=bool)
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            cell = frame[(frame[x_name] == x) & (frame[y_name] == y)]
            if len(cell) and (cell["error"] != "").all():
                failed[i, j] = True  # e.g. the path leaves this design's workspace
            elif len(cell):
                ok = cell["trackable"] == True  # noqa: E712
                fraction[i, j] = float(ok.sum()) / len(cell)
                if ok.all() and "duration" in cell and cell["duration"].notna().all():
                    slowest[i, j] = float(cell["duration"].max())
    fig = new_figure(filename, (8.0, 6.0))
    ax = fig.add_subplot()
    image = ax.imshow(fraction, origin="lower", aspect="auto", cmap="RdYlGn", vmin=0.0, vmax=1.0,
                      interpolation="nearest")
    fig.colorbar(image, ax=ax, label="fraction of the path library trackable")
    ax.imshow(np.where(failed, 1.0, np.nan), origin="lower", aspect="auto", cmap="Greys", vmin=0.0, vmax=4.0,
              interpolation="nearest")
    for i in range(ys.size):
        for j in range(xs.size):
            if failed[i, j]:
                ax.text(j, i, "failed:\noutside the\nworkspace", ha="center", va="center", fontsize=7)
            if np.isnan(fraction[i, j]):
                continue
            text = f"{fraction[i, j]:.0%}" + (f"\n{slowest[i, j]:.3f} s" if np.isfinite(slowest[i, j]) else "")
            ax.text(j, i, text, ha="center", va="center", fontsize=8)
    ax.set_xticks(range(xs.size), [f"{v:.3g}" for v in xs])
    ax.set_yticks(range(ys.size), [f"{v:.3g}" for v in ys])
    ax.set_xlabel(x_name.replace("_", " ") + (" (m)" if x_name.endswith("radius") else ""))
    ax.set_ylabel(y_name.replace("_", " ") + (" (m)" if y_name.endswith("radius") else ""))
    ax.set_title(title or f"trackability by design — {int(np.nansum(fraction == 1))} of {fraction.size} designs track "
                          f"every path ({int(failed.sum())} failed)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, filename)
    return fig
