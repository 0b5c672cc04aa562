"""Phase-plane analysis: velocity limits, switching points, boundary curves and the verdicts."""

from .boundary_curves import BoundaryCurve, integrate_curve
from .phase_plane import PhasePlane, build_phase_plane
from .reachability import ReachabilityVerdict, reachability_verdict
from .singular_positions import find_singular_positions
from .switching_points import SwitchingPoint, find_switching_points
from .verdict import Verification, verify_path

__all__ = [
    "BoundaryCurve", "PhasePlane", "ReachabilityVerdict", "SwitchingPoint", "Verification", "build_phase_plane",
    "find_singular_positions", "find_switching_points", "integrate_curve", "reachability_verdict", "verify_path",
]
