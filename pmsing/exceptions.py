"""Root of pmsing's exception hierarchy: every error pmsing raises on purpose derives from it."""


class PmsingError(Exception):
    """Base class of every error raised deliberately by pmsing."""


class InputError(PmsingError, ValueError):
    """A number or option given by the user is out of its documented range (names it, with its value)."""
