"""Random planar paths for the leg pair, in families: circles, ellipses, lines, quadratics, splines.

All stay inside the workspace (leg lengths within the stroke); many cross the singular line y = 0,
and a share of the lines and quadratics *end* within 1e-3 m of it, where the end's stop is hardest.
Used by ``benchmarks/verdict_agreement.py`` and the property tests.
"""

from __future__ import annotations

import numpy as np

from pmsing.path import PathError, PiecewiseExpressionPath, SplinePath

BASES = np.array([[0.0, 0.0], [1.0, 0.0]])
FAMILIES = ("circle", "ellipse", "line", "quadratic", "spline", "line-ending-at-y0")


def inside(points: np.ndarray) -> bool:
    legs = np.linalg.norm(points[:, None, :] - BASES[None], axis=2)
    return bool(np.all((legs > 0.37) & (legs < 0.68)))


def _candidate(rng: np.random.Generator, family: str, k: int):
    if family == "circle":
        c = rng.uniform([0.42, -0.1], [0.58, 0.15])
        radius, phase, span = rng.uniform(0.03, 0.1), rng.uniform(0, 2 * np.pi), rng.uniform(2, 7)
        return PiecewiseExpressionPath([0, span], [[f"{c[0]} + {radius}*cos(s + {phase})",
                                                    f"{c[1]} + {radius}*sin(s + {phase})"]], name=f"circle{k}")
    if family == "ellipse":
        c = rng.uniform([0.42, -0.1], [0.58, 0.12])
        a, b = rng.uniform(0.02, 0.1, size=2)
        tilt, span = rng.uniform(0, np.pi), rng.uniform(1.5, 6)
        ct, st = np.cos(tilt), np.sin(tilt)
        return PiecewiseExpressionPath([0, span], [[f"{c[0]} + {a * ct}*cos(s) - {b * st}*sin(s)",
                                                    f"{c[1]} + {a * st}*cos(s) + {b * ct}*sin(s)"]], name=f"ellipse{k}")
    if family in ("line", "line-ending-at-y0"):
        a, b = rng.uniform([0.4, -0.15], [0.6, 0.2], size=(2, 2))
        if family == "line-ending-at-y0":
            b[1] = rng.uniform(-1e-3, 1e-3)
        if np.linalg.norm(b - a) < 0.03:
            return None
        return PiecewiseExpressionPath([0, 1], [[f"{a[0]} + {b[0] - a[0]}*s", f"{a[1]} + {b[1] - a[1]}*s"]],
                                       name=f"{family}{k}")
    if family == "quadratic":
        a, v = rng.uniform([0.42, -0.12], [0.58, 0.15]), rng.uniform(-0.15, 0.15, size=2)
        curvature = rng.uniform(-0.2, 0.2, size=2)
        if np.linalg.norm(v) < 0.03:
            return None
        return PiecewiseExpressionPath([0, 1], [[f"{a[0]} + {v[0]}*s + {curvature[0]}*s^2",
                                                 f"{a[1]} + {v[1]}*s + {curvature[1]}*s^2"]], name=f"quadratic{k}")
    return SplinePath(rng.uniform([0.4, -0.15], [0.6, 0.2], size=(4, 2)), name=f"spline{k}")


def acceptable(path) -> bool:
    """A drawn path is kept when it stays in the workspace and passes the path checks."""
    if path is None or not inside(path.sample(np.linspace(path.s_start, path.s_end, 200))[0]):
        return False
    try:
        path.check()
    except PathError:
        return False
    return True


def random_path(rng: np.random.Generator, k: int, families=FAMILIES):
    """Path number k (its family cycles through ``families``), redrawn until it is acceptable."""
    family = families[k % len(families)]
    while True:
        path = _candidate(rng, family, k)
        if acceptable(path):
            return path


def crosses_singular_line(path) -> bool:
    y = path.sample(np.linspace(path.s_start, path.s_end, 400))[0][:, 1]
    return bool(np.any(np.diff(np.sign(y)) != 0))
