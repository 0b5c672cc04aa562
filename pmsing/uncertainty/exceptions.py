"""Errors of the robust analysis (one line each, like every pmsing input error)."""

from __future__ import annotations

from ..exceptions import InputError, PmsingError


class UncertaintyError(InputError):
    """An uncertainty file, set or option that cannot be used (names the file and the entry)."""


class RobustAnalysisError(PmsingError):
    """The robust analysis cannot answer (e.g. no member admits the path at all)."""
