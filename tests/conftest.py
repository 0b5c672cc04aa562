"""Shared fixtures: the two robots shipped in robots/ and the thesis's path 2."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from pmsing.model import ClosedChainRobot, load_robot

ROOT = pathlib.Path(__file__).resolve().parent.parent
ROBOTS = ROOT / "robots"
PLANAR = ROBOTS / "planar_2rpr.urdf"
STEWART = ROBOTS / "stewart_platform.urdf"

#: Stewart platform rotated by 90° about the vertical at home height: a Type-II singular pose
#: (Fichter's singularity of the semi-regular hexagonal design), documented in the README.
STEWART_SINGULAR_X = np.array([0.0, 0.0, 0.7, 0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)])


def path2(s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Thesis path 2 (Table 2.1): r, r', r'' at s."""
    c, n = np.cos(s), np.sin(s)
    return (
        np.array([0.47 + 0.095 * c, 0.03 + 0.095 * n]),
        np.array([-0.095 * n, 0.095 * c]),
        np.array([-0.095 * c, -0.095 * n]),
    )


@pytest.fixture(scope="session")
def planar() -> ClosedChainRobot:
    return load_robot(PLANAR)


@pytest.fixture(scope="session")
def stewart() -> ClosedChainRobot:
    return load_robot(STEWART)


@pytest.fixture(params=["planar", "stewart"])
def robot(request: pytest.FixtureRequest) -> ClosedChainRobot:
    return request.getfixturevalue(request.param)


def assert_switching_points_on_dense_scan(dynamics, result, spacing: float, tolerance: float, at_least: int,
                                          curve: str = "uvc") -> None:
    """Every tangency/critical point of a verification on the UVC (or ``curve="lvc"``) is where a
    dense scan of the exact rows (``spacing`` in s, one grid step either side, W′ by finite
    differences, no root finding) sees f = 2 ū − W′ turn from sink to source (UVC: > 0 to < 0;
    LVC: < 0 to > 0), within ``tolerance`` in s."""
    from pmsing.analysis.switching_points import _feasible_sddot
    from pmsing.feasibility.canonical import w_interval

    step = float(result.plane.s[1] - result.plane.s[0])
    points = [p for p in result.switching_points if p.curve == curve and p.kind == "tangency/critical"]
    assert len(points) >= at_least
    side = 1 if curve == "uvc" else 0
    for p in points:
        grid = np.linspace(p.s - step, p.s + step, int(round(2 * step / spacing)) + 1)
        W, U = np.empty(grid.size), np.empty(grid.size)
        for i, s in enumerate(grid):
            rows = dynamics.rows_at_s(float(s), None, result.plane.sdot_upper_bound)
            W[i] = w_interval(rows.P, rows.q)[side]
            U[i] = _feasible_sddot(rows, W[i])
        f = (2.0 * U - np.gradient(W, grid)) * (1.0 if curve == "uvc" else -1.0)
        turns = grid[:-1][(f[:-1] > 0) & (f[1:] < 0)]
        assert turns.size and np.min(np.abs(turns - p.s)) <= tolerance, (p, turns)
