"""Property test: the 13-step verdict and the reachability verdict agree on random paths.

Random circles, lines and cubic splines in and around the leg pair's workspace (leg lengths kept
within the stroke), many of them crossing the singular line y = 0 (200 paths, seed 7); the families of
``benchmarks/path_families.py`` (circles, ellipses, lines, quadratics, splines, lines ending within
1 mm of y = 0) over three more seeds; and the three splines of seed 8 on which reachability once
called a path trackable that cannot stop at its end (an all-negative ṡ² interval clamped to {0}).
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np
import pytest

from pmsing.analysis import verify_path
from pmsing.path import PiecewiseExpressionPath, SplinePath

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "benchmarks"))
from path_families import acceptable, crosses_singular_line, random_path as family_path  # noqa: E402

COUNT = 200
GRID = 300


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
        if acceptable(path):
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


FAMILY_SEEDS = (1, 2, 3)
FAMILY_COUNT = 48


@pytest.mark.parametrize("seed", FAMILY_SEEDS)
def test_verdicts_agree_on_path_families(planar, seed):
    rng = np.random.default_rng([seed, 0])
    outcomes = []
    for k in range(FAMILY_COUNT):
        path = family_path(rng, k)
        result = verify_path(planar, path, grid_points=GRID)
        outcomes.append((path.name, result.trackable, result.reachability.trackable, result.verdicts_agree,
                         crosses_singular_line(path)))
    assert [o for o in outcomes if o[1] != o[2] or not o[3]] == []
    assert 5 < sum(o[1] for o in outcomes) < FAMILY_COUNT - 5
    assert sum(o[4] for o in outcomes) > FAMILY_COUNT // 4


def test_seed_8_splines_that_cannot_stop(planar):
    """Seed 8's splines 68, 152 and 185: the 13-step verdict (an upper (b) curve hits the s-axis at the
    end) is right; reachability agrees now that an all-negative interval is empty, not {0}."""
    rng = np.random.default_rng(8)
    paths = {k: random_path(rng, k) for k in range(186)}
    for k in (68, 152, 185):
        result = verify_path(planar, paths[k], grid_points=GRID)
        assert not result.trackable and not result.reachability.trackable, (k, result.reachability.reason)
        assert result.verdicts_agree


def test_sample_is_varied(outcomes):
    assert len(outcomes) == COUNT
    trackable = sum(a for _, a, _, _, _ in outcomes)
    crossing = sum(c for _, _, _, c, _ in outcomes)
    assert 20 < trackable < COUNT - 20  # both verdicts well represented
    assert crossing > 40  # many paths pass through the singular line y = 0
