"""Simulation of the real closed chain: Pinocchio's constrained forward dynamics on the full tree."""

from .exceptions import SimulationError
from .plant import ClosedChainPlant, PlantParameters

__all__ = ["ClosedChainPlant", "PlantParameters", "SimulationError"]
