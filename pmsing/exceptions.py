"""Root of pmsing's exception hierarchy: every error pmsing raises on purpose derives from it."""


class PmsingError(Exception):
    """Base class of every error raised deliberately by pmsing."""
