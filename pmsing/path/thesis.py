"""The thesis's six paths (Table 2.1, corrected as in the reading notes), s ∈ [−2, 5].

They are written in pmsing's own expression grammar, so their derivatives are exact and they go
through the same code as users' path files. Path 1 uses sin for y (the OCR's second cos would make
r′ vanish at s = 0, π); path 5 is C¹ with r″ jumps at s = 0 and π.
"""

from __future__ import annotations

import math

from .exceptions import PathSpecError
from .expression_path import PiecewiseExpressionPath

THESIS_PATHS: dict[int, tuple[list[float], list[list[str]]]] = {
    1: ([-2.0, 5.0], [["0.47 + 0.085*cos(s)", "0.05 + 0.085*sin(s)"]]),
    2: ([-2.0, 5.0], [["0.47 + 0.095*cos(s)", "0.03 + 0.095*sin(s)"]]),
    3: ([-2.0, 5.0], [["0.47 + 0.085*cos(s)", "-0.073 + 0.085*sin(s)"]]),
    4: ([-2.0, 5.0], [["0.47 + 0.085*cos(s - pi/4)", "0.095 + 0.085*sin(s - pi/4)"]]),
    5: (
        [-2.0, 0.0, math.pi, 5.0],
        [
            ["0.56 + 0.075*s", "-0.075 - 0.04*s^2"],
            ["0.56 + 0.075*cos(s - pi/2)", "0.075*sin(s - pi/2)"],
            ["0.56 - 0.075*(s - pi)", "0.075 + 0.04*(s - pi)^2"],
        ],
    ),
    6: ([-2.0, 5.0], [["0.5 - 0.02*s", "0.005*(s - 1.5)^3 - 0.005"]]),
}


def thesis_path(number: int) -> PiecewiseExpressionPath:
    """Thesis path 1…6 for the planar leg pair (x, y in m)."""
    if number not in THESIS_PATHS:
        raise PathSpecError(f"thesis path {number} does not exist (1 to 6)")
    bounds, pieces = THESIS_PATHS[number]
    return PiecewiseExpressionPath(bounds, pieces, name=f"thesis:{number}", kind="translation")
