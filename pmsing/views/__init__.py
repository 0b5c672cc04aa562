"""Views of results: phase-plane plots (matplotlib)."""

from .phase_plane_plot import plot_verification

__all__ = ["plot_verification"]
