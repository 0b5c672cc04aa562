"""Trackability maps of studies (``pmsing plot-study``)."""

from __future__ import annotations

import os
from typing import Optional

import numpy as np

from .figure_file import new_figure, save_figure


#: Axis labels of the line and arc families' parameters.
PATH_PARAMETER_LABELS = {"point_x": "crossing point x (m)", "point_y": "point y (m)",
                         "angle_deg": "crossing angle (degrees from the x axis)", "length": "length (m)",
                         "curvature": "curvature (1/m, positive: turning left)"}


def plot_line_study(frame, filename: Optional[str | os.PathLike[str]] = None, title: str = "",
                    x_name: str = "point_x", y_name: str = "angle_deg"):
    """Two path parameters of a ``line`` or ``arc`` study (default crossing point × crossing angle): red
    untrackable, grey outside the workspace or failed, and trackable cases coloured by their
    time-optimal duration (or green without plans). One case per cell: the other parameters fixed."""
    import matplotlib.colors as colors

    xs, angles = np.unique(frame[x_name]), np.unique(frame[y_name])
    index_x = {v: k for k, v in enumerate(xs)}
    index_a = {v: k for k, v in enumerate(angles)}
    status = np.full((angles.size, xs.size), np.nan)
    duration = np.full((angles.size, xs.size), np.nan)
    for _, row in frame.iterrows():
        i, j = index_a[row[y_name]], index_x[row[x_name]]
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
    ax.set_xlabel(PATH_PARAMETER_LABELS.get(x_name, x_name))
    ax.set_ylabel(PATH_PARAMETER_LABELS.get(y_name, y_name))
    counts = {"trackable": int(np.sum(status == 2)), "untrackable": int(np.sum(status == 1)),
              "outside/failed": int(np.sum(status == 0))}
    kind = "circular arcs" if "curvature" in frame.columns else "straight crossings"
    ax.set_title(title or (f"trackability of {kind} — " + ", ".join(f"{k} {v}" for k, v in counts.items())),
                 fontsize=10)
    fig.tight_layout()
    save_figure(fig, filename)
    return fig


def design_label(name: str) -> str:
    """An axis label for a Stewart design parameter, with its unit."""
    unit = ("m" if name.endswith(("radius", "height")) or name.startswith("stroke") else
            "kg" if name.endswith("mass") else "N" if name.startswith("force") else
            "degrees" if name.endswith("_deg") else "")
    text = name.removesuffix("_deg").replace("_", " ")
    return f"{text} ({unit})" if unit else text


def design_cells(frame, x_name: str, y_name: str):
    """A design study's grid: (xs, ys, failed, cells) with ``cells`` the (i, j, rows) of every design
    that has rows and is not failed — failed: every row of the design is an error (e.g. the path leaves
    its workspace)."""
    xs, ys = np.unique(frame[x_name]), np.unique(frame[y_name])
    failed = np.zeros((ys.size, xs.size), dtype=bool)
    cells = []
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            cell = frame[(frame[x_name] == x) & (frame[y_name] == y)]
            if len(cell) and (cell["error"] != "").all():
                failed[i, j] = True
            elif len(cell):
                cells.append((i, j, cell))
    return xs, ys, failed, cells


def _design_axes(ax, xs, ys, failed, x_name: str, y_name: str) -> None:
    """The failed designs greyed, the design values as ticks, the parameters with units as labels."""
    ax.imshow(np.where(failed, 1.0, np.nan), origin="lower", aspect="auto", cmap="Greys", vmin=0.0, vmax=4.0,
              interpolation="nearest")
    ax.set_xticks(range(xs.size), [f"{v:.3g}" for v in xs])
    ax.set_yticks(range(ys.size), [f"{v:.3g}" for v in ys])
    ax.set_xlabel(design_label(x_name))
    ax.set_ylabel(design_label(y_name))


def plot_design_study(frame, x_name: str, y_name: str, filename: Optional[str | os.PathLike[str]] = None,
                      title: str = ""):
    """Design parameter × design parameter: colour = the fraction of the path library trackable (robust
    studies: robustly within the tolerance), each cell annotated with it and, where all paths pass,
    the slowest plan's duration (s)."""
    xs, ys, failed, cells = design_cells(frame, x_name, y_name)
    fraction = np.full((ys.size, xs.size), np.nan)
    slowest = np.full((ys.size, xs.size), np.nan)
    for i, j, cell in cells:
        ok = cell["trackable"] == True  # noqa: E712
        fraction[i, j] = float(ok.sum()) / len(cell)
        if ok.all() and "duration" in cell and cell["duration"].notna().all():
            slowest[i, j] = float(cell["duration"].max())
    fig = new_figure(filename, (8.0, 6.0))
    ax = fig.add_subplot()
    image = ax.imshow(fraction, origin="lower", aspect="auto", cmap="RdYlGn", vmin=0.0, vmax=1.0,
                      interpolation="nearest")
    fig.colorbar(image, ax=ax, label="fraction of the path library trackable")
    _design_axes(ax, xs, ys, failed, x_name, y_name)
    for i in range(ys.size):
        for j in range(xs.size):
            if failed[i, j]:
                ax.text(j, i, "failed:\noutside the\nworkspace", ha="center", va="center", fontsize=7)
            if np.isnan(fraction[i, j]):
                continue
            text = f"{fraction[i, j]:.0%}" + (f"\n{slowest[i, j]:.3f} s" if np.isfinite(slowest[i, j]) else "")
            ax.text(j, i, text, ha="center", va="center", fontsize=8)
    ax.set_title(title or f"trackability by design — {int(np.nansum(fraction == 1))} of {fraction.size} designs track "
                          f"every path ({int(failed.sum())} failed)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, filename)
    return fig


#: A simulate study's figure shows each group's members as points up to this many groups, else the
#: distribution of the groups' tracked fractions.
MAX_STRIP_GROUPS = 30


def member_groups(frame) -> list[tuple[str, object]]:
    """A simulate study's rows grouped by case without the member (path, payload, design): (label, rows)
    in the study's order. The case's inputs are the columns between ``case_id`` and ``compute``."""
    columns = list(frame.columns)
    inputs = [c for c in columns[columns.index("case_id") + 1:columns.index("compute")]
              if c not in ("member", "path_digest", "spline_seed", "low", "high", "waypoints")]
    groups: dict = {}
    for position, (_, row) in enumerate(frame.iterrows()):
        key = tuple(row[c] for c in inputs)
        groups.setdefault(key, []).append(position)
    out = []
    for key, positions in groups.items():
        parts = []
        for name, value in zip(inputs, key):
            if isinstance(value, float):
                parts.append(f"{name.replace('_deg', '')} {value:.4g}{' kg' if name == 'payload' else ''}")
            else:
                parts.append(str(value) if name == "path" else f"{name} {value}")
        out.append((", ".join(parts), frame.iloc[positions]))
    return out


def plot_member_study(frame, filename: Optional[str | os.PathLike[str]] = None, title: str = ""):
    """A simulate study: per path (and payload, design) the maximum deviation of every member's run
    (green: tracked — end reached within the tolerance; red: not; vertices as squares, random members
    as dots; failed runs at the top), the tolerance as a line and each group's tracked count. With more
    than MAX_STRIP_GROUPS groups: the histogram of the groups' tracked fractions."""
    groups = member_groups(frame)
    tolerance = float(frame["tolerance"].dropna().iloc[0]) if frame["tolerance"].notna().any() else float("nan")
    tracked_all = int((frame["trackable"] == True).sum())  # noqa: E712
    fig = new_figure(filename, (max(7.0, min(16.0, 1.2 + 0.75 * len(groups))), 5.5))
    ax = fig.add_subplot()
    if len(groups) <= MAX_STRIP_GROUPS:
        finite = np.concatenate([frame[c].dropna().to_numpy(dtype=float) for c in ("max_deviation", "predicted_deviation")])
        finite = finite[np.isfinite(finite)]
        top = max(float(finite.max()) * 1e3 if finite.size else 0.0, tolerance * 1e3 if np.isfinite(tolerance) else 0.0)
        ceiling = 1.12 * top if top > 0 else 1.0
        rng = np.random.default_rng(0)  # the points' horizontal jitter only
        for x, (_, rows) in enumerate(groups):
            deviation = rows["max_deviation"].to_numpy(dtype=float) * 1e3
            failed = (rows["error"] != "").to_numpy() | ~np.isfinite(deviation)
            deviation = np.where(failed, ceiling, deviation)
            tracked = (rows["trackable"] == True).to_numpy()  # noqa: E712
            vertex = (rows["member_kind"] == "vertex").to_numpy()
            jitter = x + rng.uniform(-0.25, 0.25, len(rows))
            for mask, marker in ((vertex, "s"), (~vertex, "o")):
                for ok, colour in ((True, "#2ca02c"), (False, "#d62728")):
                    chosen = mask & (tracked == ok)
                    ax.plot(jitter[chosen], deviation[chosen], marker, color=colour, ms=4 if marker == "o" else 5,
                            alpha=0.8, ls="none")
            ax.text(x, 1.04 * ceiling, f"{int(tracked.sum())}/{len(rows)}", ha="center", va="bottom", fontsize=8)
            predicted = rows["predicted_deviation"].dropna().to_numpy(dtype=float)
            if predicted.size and np.isfinite(predicted[0]):  # the robust plan's worst predicted deviation
                ax.plot([x - 0.32, x + 0.32], [predicted[0] * 1e3] * 2, color="#1f77b4", lw=2)
        if np.isfinite(tolerance):
            ax.axhline(tolerance * 1e3, color="k", ls="--", lw=1)
            ax.text(-0.55, tolerance * 1e3, f"tolerance {tolerance * 1e3:g} mm", va="bottom", ha="left", fontsize=8)
        ax.set_xticks(range(len(groups)), [label for label, _ in groups], rotation=20 if len(groups) > 4 else 0,
                      ha="right" if len(groups) > 4 else "center", fontsize=8)
        ax.set_xlim(-0.6, len(groups) - 0.4)
        ax.set_ylim(0.0, 1.12 * ceiling)
        ax.set_ylabel("maximum deviation (mm)")
        for label, colour, marker in (("tracked", "#2ca02c", "o"), ("not tracked", "#d62728", "o"),
                                      ("vertex", "0.4", "s"), ("random member", "0.4", "o")):
            ax.plot([], [], marker, color=colour, ms=6, label=label, ls="none")
        if frame["predicted_deviation"].notna().any():
            ax.plot([], [], color="#1f77b4", lw=2, label="predicted (robust plan, worst vertex)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16 if len(groups) > 4 else -0.08), ncol=3,
                  fontsize=8, frameon=False)
    else:
        fractions = [float((rows["trackable"] == True).sum()) / len(rows) for _, rows in groups]  # noqa: E712
        ax.hist(fractions, bins=np.linspace(0.0, 1.0, 21), color="#1f77b4", edgecolor="white")
        ax.set_xlabel("fraction of the members tracked")
        ax.set_ylabel(f"cases (of {len(groups)})")
    ax.set_title(title or f"tracking over the set's members — {tracked_all} of {len(frame)} runs tracked"
                          + (f" within {tolerance * 1e3:g} mm" if np.isfinite(tolerance) else ""), fontsize=10)
    fig.tight_layout()
    save_figure(fig, filename)
    return fig


def design_payload_limits(frame, x_name: str, y_name: str
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(xs, ys, limit, failed, gap) of a design study with a payload axis. A case's set holds every
    payload from the set's low end up to the case's, so a robust verdict at payload p covers all
    smaller ones: a design's limit is the largest payload of the axis at which every path of the
    library is robustly trackable (nan where none is). ``gap`` marks designs where a smaller payload
    was refused all the same (the reserve search is not monotone in the set: docs/robustness.md §6);
    ``failed`` where every row of the design is an error."""
    xs, ys, failed, cells = design_cells(frame, x_name, y_name)
    payloads = np.unique(frame["payload"])
    limit = np.full((ys.size, xs.size), np.nan)
    gap = np.zeros((ys.size, xs.size), dtype=bool)
    for i, j, cell in cells:
        passing = [p for p in payloads if len(cell[cell["payload"] == p])
                   and (cell[cell["payload"] == p]["trackable"] == True).all()]  # noqa: E712
        if passing:
            limit[i, j] = max(passing)
            gap[i, j] = len(passing) < int(np.sum(payloads <= max(passing)))
    return xs, ys, limit, failed, gap


def plot_design_payload_limits(frame, x_name: str, y_name: str, filename: Optional[str | os.PathLike[str]] = None,
                               title: str = ""):
    """Design parameter × design parameter coloured by the payload limit on the study's payload axis
    (:func:`design_payload_limits`); a design that carries the axis's largest payload is marked "≥", one
    where a smaller payload was refused all the same "*"."""
    xs, ys, limit, failed, gap = design_payload_limits(frame, x_name, y_name)
    payloads = np.unique(frame["payload"])
    fig = new_figure(filename, (8.0, 6.0))
    ax = fig.add_subplot()
    image = ax.imshow(limit, origin="lower", aspect="auto", cmap="viridis", vmin=float(payloads[0]),
                      vmax=float(payloads[-1]), interpolation="nearest")
    fig.colorbar(image, ax=ax, label="payload limit on the study's axis (kg)")
    none = np.where(np.isnan(limit) & ~failed, 1.0, np.nan)
    ax.imshow(none, origin="lower", aspect="auto", cmap="Reds", vmin=0.0, vmax=1.5, interpolation="nearest")
    _design_axes(ax, xs, ys, failed, x_name, y_name)
    for i in range(ys.size):
        for j in range(xs.size):
            if failed[i, j]:
                text = "failed:\noutside the\nworkspace"
            elif np.isnan(limit[i, j]):
                text = f"< {payloads[0]:g} kg"
            else:
                text = ("≥ " if limit[i, j] == payloads[-1] else "") + f"{limit[i, j]:g} kg" + ("*" if gap[i, j] else "")
            ax.text(j, i, text, ha="center", va="center", fontsize=8,
                    color="white" if np.isfinite(limit[i, j]) and limit[i, j] < 0.5 * (payloads[0] + payloads[-1])
                    else "black")
    ax.set_title(title or "payload limit by design (payloads " + ", ".join(f"{p:g}" for p in payloads)
                 + " kg; every path robustly trackable)", fontsize=10)
    if gap.any():
        fig.text(0.01, 0.01, "* a smaller payload was refused: the reserve search is not monotone in the set; the "
                 "larger set's plan covers the smaller payloads", fontsize=7)
    fig.tight_layout(rect=(0, 0.03 if gap.any() else 0, 1, 1))
    save_figure(fig, filename)
    return fig
