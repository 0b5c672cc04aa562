"""A verification's phase-plane curves as one long table (for pgfplots and spreadsheets).

Columns: ``curve`` (UVC, LVC, a boundary curve's type such as ``upper (a)``, or ``switching point``),
``index`` (which boundary curve of that type, in the order found), ``s``, ``sdot`` (1/s), and ``note``
(a boundary curve's end reason, a switching point's kind). Where the LVC is 0 it is omitted.
"""

from __future__ import annotations

import numpy as np


def curve_columns(result) -> dict[str, np.ndarray]:
    plane = result.plane
    curve, index, s, sdot, note = [], [], [], [], []

    def add(name: str, k: int, ss, vv, text: str) -> None:
        ss, vv = np.asarray(ss, dtype=float), np.asarray(vv, dtype=float)
        curve.extend([name] * ss.size), index.extend([k] * ss.size), s.extend(ss.tolist()), sdot.extend(vv.tolist())
        note.extend([text] * ss.size)

    admissible = plane.admissible
    add("UVC", 0, plane.s[admissible], plane.uvc[admissible], "")
    lvc = admissible & (plane.w_min > 0)
    add("LVC", 0, plane.s[lvc], plane.lvc[lvc], "")
    counts: dict[str, int] = {}
    for c in result.boundary_curves:
        k = counts.get(c.type, 0)
        counts[c.type] = k + 1
        add(c.type, k, c.s, c.sdot, c.end_reason)
    for k, p in enumerate(result.switching_points):
        add("switching point", k, [p.s], [p.sdot], f"{p.kind} on the {p.curve.upper()}")
    return {"curve": np.array(curve, dtype=object), "index": np.array(index, dtype=int), "s": np.array(s),
            "sdot": np.array(sdot), "note": np.array(note, dtype=object)}
