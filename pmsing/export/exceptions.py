"""Errors of the exports."""

from ..exceptions import PmsingError


class ExportError(PmsingError):
    """An export cannot be written as asked (format, missing optional library, bad rate)."""
