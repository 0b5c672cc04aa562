"""Robust trackability: verdicts, trajectories and limits for a set of plants (thesis ch. 4.2).

Data flow: an uncertainty file (:mod:`.uncertainty_file`) → the path dynamics linear in the plant's
parameters (:mod:`.parameter_model`) → the robust feasible sets and the singular crossings' bands
(:mod:`.robust_sets`) → the predicted deviation of the closed loop (:mod:`.deviation`) → the robust
verdict, plan and limits (:mod:`.robust_analysis`). The derivation is in docs/robustness.md.
"""

from .exceptions import RobustAnalysisError, UncertaintyError
from .uncertainty_file import Member, UncertaintySet, load_uncertainty, parse_uncertainty

__all__ = ["Member", "RobustAnalysisError", "UncertaintyError", "UncertaintySet", "load_uncertainty",
           "parse_uncertainty"]
