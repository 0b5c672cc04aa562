"""Trapezoidal velocity profiles: the "typical planner" baseline (thesis Fig. 2.37).

ṡ rises at a constant s̈ = A from rest over the first ``ramp`` fraction of the path, cruises at
ṡ_peak, and falls at −A over the last fraction: ṡ² = ṡ_peak² · min(1, (s − s0)/(ρL), (sf − s)/(ρL)),
A = ṡ_peak² / (2ρL). It ignores the dynamics, so near singularities it demands unbounded forces.
"""

from __future__ import annotations

import numpy as np

from ..path.base import Path
from ..validation import check_number
from .exceptions import TrajectoryError
from .profile import PhaseTrajectory

DEFAULT_PEAK_SDOT = 10.0
DEFAULT_RAMP = 0.2
#: Largest accepted cruise ṡ (1/s): beyond it ṡ², s̈ and the forces overflow nothing but mean nothing.
MAX_PEAK_SDOT = 1e4


def plan_trapezoid(path: Path, sdot_peak: float = DEFAULT_PEAK_SDOT, ramp: float = DEFAULT_RAMP,
                   nodes_per_phase: int = 100) -> PhaseTrajectory:
    sdot_peak = check_number(sdot_peak, "sdot-peak", 0.0, MAX_PEAK_SDOT, low_open=True, error=TrajectoryError)
    ramp = check_number(ramp, "ramp", 0.0, 0.5, low_open=True, error=TrajectoryError)
    s0, sf = path.s_start, path.s_end
    length = ramp * (sf - s0)
    accel = sdot_peak**2 / (2.0 * length)
    s1, s2 = s0 + length, sf - length
    parts = [(s0, s1, accel), (s1, s2, 0.0), (s2, sf, -accel)]
    s_out, w_out, u_out = [], [], []
    for lo, hi, u in parts:
        if hi <= lo:
            continue
        grid = np.linspace(lo, hi, nodes_per_phase)
        w = np.where(u > 0, 2 * u * (grid - s0), np.where(u < 0, -2 * u * (sf - grid), sdot_peak**2))
        s_out += list(grid)
        w_out += list(w)
        u_out += [u] * grid.size
    w_out[0], w_out[-1] = 0.0, 0.0
    return PhaseTrajectory(np.array(s_out), np.sqrt(np.maximum(w_out, 0.0)), np.array(u_out), "trapezoid", path.name,
                           meta={"sdot_peak": sdot_peak, "ramp": ramp})
