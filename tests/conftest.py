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
