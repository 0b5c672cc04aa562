"""Brent's scalar methods: a bracketed root (inverse quadratic interpolation, secant, bisection) and a
bounded minimum (golden section with parabolic steps). R. P. Brent, *Algorithms for Minimization
without Derivatives*, 1973, ch. 4 and 5.

pmsing implements these two short, classic algorithms instead of importing them from
``scipy.optimize``, whose import costs 0.2–0.4 s — more than a typical ``pmsing verify --json`` spends
on its analysis (see docs/design.md, *A quick CLI*). The tests check both against scipy's
implementations over many random functions.
"""

from __future__ import annotations

import math
from typing import Callable, Generator, Optional

from .exceptions import PmsingError

_EPS = 2.220446049250313e-16
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))  # the golden section's smaller fraction
_SQRT_EPS = math.sqrt(_EPS)


class BracketError(PmsingError, ValueError):
    """f(a) and f(b) do not have opposite signs, or an end is not finite."""


class NotConvergedError(PmsingError, RuntimeError):
    """The iteration limit was reached before the tolerance."""


def find_root(f: Callable[[float], float], a: float, b: float, xtol: float = 2e-12, rtol: float = 4 * _EPS,
              maxiter: int = 100, fa: Optional[float] = None, fb: Optional[float] = None) -> float:
    """A root of f in [a, b], where f(a) and f(b) differ in sign: |x − x*| ≤ xtol + rtol·|x|.

    Each step keeps a bracket [b, c] with f(b) f(c) ≤ 0 and |f(b)| ≤ |f(c)|, tries inverse quadratic
    interpolation (or the secant through the last two points) and falls back to bisection whenever the
    interpolated step would not halve the bracket fast enough — so it never needs more than about
    (log₂((b − a)/tol))² evaluations and usually far fewer. ``fa``, ``fb``: f(a) and f(b) when the
    caller has them (not evaluated again).
    """
    fa = float(f(a)) if fa is None else float(fa)
    fb = float(f(b)) if fb is None else float(fb)
    if fa == 0.0:
        return float(a)
    if fb == 0.0:
        return float(b)
    if not (math.isfinite(fa) and math.isfinite(fb)) or (fa > 0) == (fb > 0):
        raise BracketError(f"f(a) = {fa:.3g} and f(b) = {fb:.3g} do not bracket a root")
    a, b = float(a), float(b)
    c, fc = b, fb
    d = e = b - a
    for _ in range(maxiter):
        if (fb > 0) == (fc > 0):  # the root lies between a and b: c takes a's place
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):  # b is the best estimate
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 0.5 * (xtol + rtol * abs(b))
        half = 0.5 * (c - b)
        if abs(half) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            ratio = fb / fa
            if a == c:  # secant
                p, q = 2.0 * half * ratio, 1.0 - ratio
            else:  # inverse quadratic interpolation through (a, fa), (b, fb), (c, fc)
                qa, rb = fa / fc, fb / fc
                p = ratio * (2.0 * half * qa * (qa - rb) - (b - a) * (rb - 1.0))
                q = (qa - 1.0) * (rb - 1.0) * (ratio - 1.0)
            if p > 0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * half * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q  # accept the interpolation
            else:
                d = e = half  # bisect
        else:
            d = e = half
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, half)
        fb = float(f(b))
        if not math.isfinite(fb):
            raise BracketError(f"f({b:.17g}) is not finite")
    raise NotConvergedError(f"no root to {xtol:g} in [{min(b, c):.17g}, {max(b, c):.17g}] after {maxiter} steps")


def minimize_bounded(f: Callable[[float], float], a: float, b: float, xatol: float = 1e-5,
                     maxiter: int = 500) -> tuple[float, float]:
    """(x, f(x)) at a local minimum of f on [a, b], to |x − x*| ≲ xatol (Brent's ``fmin``).

    Only interior points are evaluated; a minimum at an end is approached to within about xatol. When
    the iteration limit is reached first, the best point found is returned (callers compare values).
    """
    steps = minimize_bounded_steps(a, b, xatol, maxiter)
    x = next(steps)
    while True:
        try:
            x = steps.send(float(f(x)))
        except StopIteration as done:
            return done.value


def minimize_bounded_steps(a: float, b: float, xatol: float = 1e-5, maxiter: int = 500
                           ) -> Generator[float, float, tuple[float, float]]:
    """:func:`minimize_bounded` as a generator: it yields each point to evaluate, is sent f there,
    and returns (x, f(x)) — so that several searches can advance together and have their points
    evaluated in one batch (the same steps and values as the function, which drives it)."""
    a, b = float(a), float(b)
    x = w = v = a + _GOLDEN * (b - a)
    fx = fw = fv = float((yield x))
    d = e = 0.0
    for _ in range(maxiter):
        middle = 0.5 * (a + b)
        tol1 = _SQRT_EPS * abs(x) + xatol / 3.0
        tol2 = 2.0 * tol1
        if abs(x - middle) <= tol2 - 0.5 * (b - a):
            break
        golden = True
        if abs(e) > tol1:  # try a parabola through x, w, v
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0:
                p = -p
            q = abs(q)
            previous, e = e, d
            if abs(p) < abs(0.5 * q * previous) and q * (a - x) < p < q * (b - x):
                d = p / q
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = tol1 if x < middle else -tol1
                golden = False
        if golden:
            e = (b - x) if x < middle else (a - x)
            d = _GOLDEN * e
        u = x + (d if abs(d) >= tol1 else math.copysign(tol1, d))
        fu = float((yield u))
        if fu <= fx:
            if u < x:
                b = x
            else:
                a = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    return x, fx
