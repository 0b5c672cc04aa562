"""Options and output shared by the robust variants of verify, plan, simulate and ``limits``."""

from __future__ import annotations

import argparse
import re

#: Accepted tolerance: a length with unit m, cm, mm or µm/um (bare numbers are metres).
_LENGTH = re.compile(r"^\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(m|cm|mm|um|µm)?\s*$")
_UNITS = {None: 1.0, "m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "µm": 1e-6}
MAX_TOLERANCE = 1.0  # m


def length(text: str) -> float:
    """'2mm', '2 mm', '0.002' (m) → metres; one-line error otherwise."""
    match = _LENGTH.match(str(text))
    if not match:
        raise argparse.ArgumentTypeError(f"tolerance {text!r} must be a length such as 2mm or 0.002 (m)")
    value = float(match.group(1)) * _UNITS[match.group(2)]
    if not 0.0 < value <= MAX_TOLERANCE:
        raise argparse.ArgumentTypeError(f"tolerance {text!r} must be in (0, {MAX_TOLERANCE:g} m]")
    return value


def add_uncertainty_arguments(parser: argparse.ArgumentParser, required: bool = False) -> None:
    parser.add_argument("--uncertainty", metavar="FILE", required=required,
                        help="YAML uncertainty set (mass_scale, bodies, payload, damping, derating): answer for "
                             "every plant in it (see docs/robustness.md)")
    parser.add_argument("--tolerance", type=length, default=2e-3, metavar="LENGTH",
                        help="largest acceptable predicted path deviation, e.g. 2mm (default 2mm)")
    from ..simulation.closed_loop import CONTROL_RATE, MAX_CONTROL_RATE, MIN_CONTROL_RATE
    from .arguments import number

    parser.add_argument("--control-rate", type=number("control rate", MIN_CONTROL_RATE, MAX_CONTROL_RATE),
                        default=None, metavar="HZ",
                        help=f"with --uncertainty: the rig's control rate in [{MIN_CONTROL_RATE:g}, "
                             f"{MAX_CONTROL_RATE:g}] Hz, which the deviations are predicted for (forces held over "
                             f"each period; default {CONTROL_RATE:g}); the plan records it")


def control_rate(args: argparse.Namespace) -> float:
    """``--control-rate`` (default CONTROL_RATE); refused without ``--uncertainty``, where nothing
    depends on it."""
    from ..simulation.closed_loop import CONTROL_RATE
    from ..uncertainty import UncertaintyError

    if args.control_rate is None:
        return CONTROL_RATE
    if not getattr(args, "uncertainty", None):
        raise UncertaintyError("--control-rate needs --uncertainty: only the robust predictions depend on the "
                               "control rate (simulate takes it as --rate)")
    return float(args.control_rate)


def load_set(args: argparse.Namespace, robot):
    from ..uncertainty import load_uncertainty
    from ..uncertainty.uncertainty_file import check_names

    uset = load_uncertainty(args.uncertainty)
    check_names(uset, robot)
    return uset


def print_robust(result, path, robot) -> None:
    """The human summary of a :class:`~pmsing.uncertainty.robust_analysis.RobustResult`."""
    verdict = "ROBUSTLY TRACKABLE" if result.robust_trackable else "NOT ROBUSTLY TRACKABLE"
    print(f"path       {path.name} on {robot.name}; set: {result.uncertainty.describe()} ({len(result.members)} members)")
    print(f"verdict    {verdict} within {result.tolerance * 1e3:g} mm at {result.control_rate:g} Hz control: "
          f"{result.reason}")
    for c in result.crossings:
        print(f"crossing   s = {c.s:.4f}  sdot = {c.sdot:.3g}  band [{c.band[0]:.4f}, {c.band[1]:.4f}]  "
              f"predicted deviation {c.predicted_deviation * 1e3:.3g} mm")
    worst = result.worst
    if worst is not None:
        print(f"worst      {worst.member.describe()}: predicted {worst.predicted_deviation * 1e3:.3g} mm "
              f"({worst.reason})")
    if result.trajectory is not None:
        print(f"plan       duration {result.trajectory.duration:.4g} s, feedback reserve {result.reserve:.3g}")
    print(f"elapsed    {result.timings.get('total', 0.0):.1f} s")


__all__ = ["add_uncertainty_arguments", "control_rate", "length", "load_set", "print_robust"]
