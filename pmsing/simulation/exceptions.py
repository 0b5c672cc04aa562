"""Errors of closed-loop simulation."""

from ..exceptions import PmsingError


class SimulationError(PmsingError):
    """A simulation cannot be run as asked (e.g. it would exceed the bound on simulated time)."""
