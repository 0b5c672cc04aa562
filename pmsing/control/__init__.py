"""Tracking controllers: conventional computed-torque (2.29, 2.30) and modified (Dahl–Nielsen, 3.1–3.7)."""

from .controllers import ConventionalController, ControllerGains, ModifiedController

__all__ = ["ControllerGains", "ConventionalController", "ModifiedController"]
