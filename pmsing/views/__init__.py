"""Views of results: phase-plane plots (matplotlib) and meshcat scenes and animations."""

from .phase_plane_plot import plot_verification

__all__ = ["plot_verification"]
