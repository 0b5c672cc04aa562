"""Phase-plane figures: the counterparts of the thesis's Figures 2.10, 2.16, 2.24, 2.26, 2.27, 2.29–2.32.

UVC as a thick line, LVC as a thin line, boundary curves coloured and labelled by type (upper solid,
lower dashed), switching points as markers, singular positions as dotted verticals, locally
untrackable regions shaded; optionally the phase portrait's slope arrows (s̈_min/ṡ and s̈_max/ṡ).
"""

from __future__ import annotations

import os
from typing import Optional

import numpy as np

from ..analysis.verdict import Verification
from .figure_file import new_figure, save_figure

_COLOURS = {
    "upper (a)": "#1f77b4", "upper (b)": "#ff7f0e", "upper (c)": "#2ca02c", "upper (d)": "#d62728",
    "lower (a)": "#9467bd", "lower (b)": "#8c564b", "lower (c)": "#e377c2", "lower (d)": "#17becf",
}


def _portrait(ax, verification: Verification, sdot_top: float, count: int = 28) -> None:
    plane = verification.plane
    nodes = np.linspace(0, len(plane) - 1, count).astype(int)
    length = 0.018 * (plane.s[-1] - plane.s[0])
    aspect = sdot_top / (plane.s[-1] - plane.s[0])
    for k in nodes:
        if not plane.admissible[k]:
            continue
        for sdot in np.linspace(0.04, 0.96, 14) * sdot_top:
            w = sdot * sdot
            lo, hi = plane.sddot(k, w)
            if np.isnan(lo):
                continue
            for value, colour in ((lo, "#bbbbbb"), (hi, "#888888")):
                slope = value / sdot  # dṡ/ds
                direction = np.array([1.0, slope / aspect])
                direction /= np.linalg.norm(direction)
                ax.plot([plane.s[k], plane.s[k] + length * direction[0]],
                        [sdot, sdot + length * direction[1] * aspect], color=colour, lw=0.6, zorder=1)


def plot_verification(verification: Verification, filename: Optional[str | os.PathLike[str]] = None,
                      portrait: bool = False, title: Optional[str] = None, trajectories=(),
                      ylim: Optional[float] = None):
    """Draw the phase plane of a verification; save to ``filename`` (PNG, SVG, PDF) if given.

    ``trajectories``: (label, PhaseTrajectory) pairs drawn over the phase plane. ``ylim`` clips the
    view at that ṡ (1/s) — the UVC spikes near singular poses otherwise squash the plot; the analysis is
    never clipped. The legend sits below the axes, so it hides no data; the failure point of an
    untrackable verdict is marked, and the view extends 1 % beyond the path's ends, so singular
    positions there stay visible.
    """
    fig = new_figure(filename, (10, 6.0))
    ax = fig.add_subplot()
    draw_phase_plane(ax, verification, portrait=portrait, title=title, trajectories=trajectories, ylim=ylim)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), fontsize=7, ncol=5, frameon=False)
    fig.tight_layout()
    save_figure(fig, filename)
    return fig


def draw_phase_plane(ax, verification: Verification, portrait: bool = False, title: Optional[str] = None,
                     trajectories=(), ylim: Optional[float] = None) -> float:
    """Draw a verification's phase plane on ``ax`` (labelled for a legend); returns the ṡ shown at
    the top."""
    plane = verification.plane
    s = plane.s
    uvc = np.where(plane.capped(), np.nan, plane.uvc)
    finite = uvc[np.isfinite(uvc)]
    curve_top = max((float(np.nanmax(c.sdot)) for c in verification.boundary_curves if c.sdot.size), default=0.0)
    sdot_top = 1.1 * max(float(finite.max()) if finite.size else 1.0, curve_top, 1e-6)
    for a, b in plane.untrackable_intervals():
        ax.axvspan(a, b, color="#f4cccc", zorder=0, label="locally untrackable" if a == plane.untrackable_intervals()[0][0] else None)
    if portrait:
        _portrait(ax, verification, sdot_top)
    ax.plot(s, uvc, color="black", lw=2.4, label="UVC", zorder=3)
    lvc = np.where(plane.admissible & (plane.w_min > 0), plane.lvc, np.nan)
    if np.any(np.isfinite(lvc)):
        ax.plot(s, lvc, color="black", lw=1.0, label="LVC", zorder=3)
    seen = set()
    for curve in verification.boundary_curves:
        style = "-" if curve.type.startswith("upper") else "--"
        label = curve.type if curve.type not in seen else None
        seen.add(curve.type)
        ax.plot(curve.s, curve.sdot, style, color=_COLOURS.get(curve.type, "grey"), lw=1.3, label=label, zorder=4)
    for k, (label, trajectory) in enumerate(trajectories):
        ax.plot(trajectory.s, trajectory.sdot, color=("#111111", "#e6550d", "#31a354")[k % 3], lw=2.0, ls="-.",
                label=f"{label} ({trajectory.duration:.3f} s)", zorder=6)
    labelled: set[str] = set()
    for p in verification.switching_points:
        tangency = p.kind.startswith("tangency")
        label = "tangency/critical point" if tangency else "discontinuity point"
        ax.plot(p.s, p.sdot, "o" if tangency else "s", ms=6, mfc="white", mec="black", zorder=5,
                label=None if label in labelled else label)
        labelled.add(label)
    for k, value in enumerate(plane.singular_s):
        ax.axvline(value, color="#666666", ls=":", lw=1.0, zorder=2, label="singular position" if k == 0 else None)
    top = sdot_top if ylim is None else float(ylim)
    if not verification.trackable and verification.failure_s is not None:
        where = float(verification.failure_s[0])
        ax.plot(where, 0.015 * top, "X", ms=11, color="#cc0000", mec="white", zorder=7, clip_on=False,
                label=f"failure at s = {where:.4g}")
    if portrait:
        ax.plot([], [], color="#bbbbbb", lw=1.2, label="slope of s̈_min (portrait)")
        ax.plot([], [], color="#888888", lw=1.2, label="slope of s̈_max (portrait)")
    span = s[-1] - s[0]
    ax.set_xlim(s[0] - 0.01 * span, s[-1] + 0.01 * span)
    ax.set_ylim(0, top)
    ax.set_xlabel("s")
    ax.set_ylabel("ṡ (1/s)" + (f", clipped at {top:g}" if ylim is not None else ""))
    verdict = "trackable" if verification.trackable else f"untrackable: {verification.reason}"
    name = os.path.basename(str(plane.dynamics.path.name))
    ax.set_title(title or f"{name} on {plane.dynamics.robot.name} — {verdict}", fontsize=10)
    ax.grid(alpha=0.25)
    return top
