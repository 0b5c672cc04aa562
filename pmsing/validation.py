"""Range checks for the numbers users hand pmsing (options, API arguments): one message format.

Every check names the quantity and shows the value as the user wrote it (``margin 25 must be a
fraction in [0, 1), e.g. 0.25``), and rejects NaN and infinities unless the range is explicitly open.
"""

from __future__ import annotations

import math
from typing import Optional

from .exceptions import InputError


def show(value: object) -> str:
    """A number as a user would write it (no numpy repr, no trailing .0)."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        return str(value)[:40]
    if math.isfinite(number) and number == int(number) and abs(number) < 1e15:
        return str(int(number))
    return f"{number:.6g}"


def check_number(value: object, name: str, low: Optional[float] = None, high: Optional[float] = None,
                 low_open: bool = False, high_open: bool = False, integer: bool = False, hint: str = "",
                 error: type[Exception] = InputError) -> float:
    """``value`` as a finite float (or int with ``integer``) within [low, high] (ends open on request).

    Raises ``error`` (default :class:`InputError`) with one line: ``NAME VALUE must be RANGE[, HINT]``.
    """
    text = show(value)
    if isinstance(value, bool):
        raise error(f"{name} {text} must be a number")
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise error(f"{name} {text!r} is not a number") from None
    if not math.isfinite(number):
        raise error(f"{name} {text} must be a finite number")
    if integer and number != int(number):
        raise error(f"{name} {text} must be a whole number")
    bad = ((low is not None and (number < low or (low_open and number == low)))
           or (high is not None and (number > high or (high_open and number == high))))
    if bad:
        if low is not None and high is not None:
            span = f"{'(' if low_open else '['}{show(low)}, {show(high)}{')' if high_open else ']'}"
            what = f"in {span}"
        elif low is not None:
            what = f"{'>' if low_open else '≥'} {show(low)}"
        else:
            what = f"{'<' if high_open else '≤'} {show(high)}"
        kind = "a whole number" if integer else "a number"
        raise error(f"{name} {text} must be {kind} {what}" + (f", {hint}" if hint else ""))
    return int(number) if integer else number
