"""Property test: the 13-step verdict and the reachability verdict agree on 200 random paths.

Random circles, lines and cubic splines in and around the leg pair's workspace (leg lengths kept
within the stroke), many of them crossing the singular line y = 0.
"""

from __future__ import annotations

import numpy as np
import pytest

from pmsing.analysis import verify_path
from pmsing.path import PathError, PiecewiseExpressionPath, SplinePath

BASES = np.array([[0.0, 0.0], [1.0, 0.0]])
COUNT = 200
GRID = 300


def _inside(points: np.ndarray) -> bool:
    legs = np.linalg.norm(points[:, None, :] - BASES[None], axis=2)
    return bool(np.all((legs > 0.37) & (legs < 0.68)))


def random_path(rng: np.random.Generator, k: int):
    while True:
        kind = k % 3
        if kind == 0:
            c = rng.uniform([0.42, -0.1], [0.58, 0.15])
            radius, phase, span = rng.uniform(0.03, 0.1), rng.uniform(0, 2 * np.pi), rng.uniform(2, 7)
            path = PiecewiseExpressionPath([0, span], [[f"{c[0]} + {radius}*cos(s + {phase})",
                                                        f"{c[1]} + {radius}*sin(s + {phase})"]], name=f"circle{k}")
        elif kind == 1:
            a, b = rng.uniform([0.4, -0.15], [0.6, 0.2], size=(2, 2))
            if np.linalg.norm(b - a) < 0.03:
                continue
            path = PiecewiseExpressionPath([0, 1], [[f"{a[0]} + {b[0] - a[0]}*s", f"{a[1]} + {b[1] - a[1]}*s"]],
                                           name=f"line{k}")
        else:
            path = SplinePath(rng.uniform([0.4, -0.15], [0.6, 0.2], size=(4, 2)), name=f"spline{k}")
        if not _inside(path.sample(np.linspace(path.s_start, path.s_end, 200))[0]):
            continue
        try:
            path.check()
        except PathError:
            continue
        return path


@pytest.fixture(scope="module")
def outcomes(planar):
    rng = np.random.default_rng(7)
    results = []
    for k in range(COUNT):
        path = random_path(rng, k)
        result = verify_path(planar, path, grid_points=GRID)
        crosses = bool(np.any(np.diff(np.sign(path.sample(np.linspace(path.s_start, path.s_end, 200))[0][:, 1]))))
        results.append((path.name, result.trackable, result.reachability.trackable, crosses, result.reason))
    return results


def test_verdicts_agree(outcomes):
    disagreements = [(name, reason) for name, a, b, _, reason in outcomes if a != b]
    assert not disagreements


def test_sample_is_varied(outcomes):
    assert len(outcomes) == COUNT
    trackable = sum(a for _, a, _, _, _ in outcomes)
    crossing = sum(c for _, _, _, c, _ in outcomes)
    assert 20 < trackable < COUNT - 20  # both verdicts well represented
    assert crossing > 40  # many paths pass through the singular line y = 0
