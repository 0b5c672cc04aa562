"""The thesis's two algorithms for the extremal path accelerations at one (s, ṡ) (2.1.2).

Both solve a_c s̈ + b_c = J τ, τ_min ≤ τ ≤ τ_max (2.5) for the range [s̈_min, s̈_max] of s̈ for which
some admissible τ exists. Algorithm I intersects the line a_c s̈ with the facets of the transformed
force box and works at singular and non-singular J (square J); Algorithm II needs J invertible.
pmsing's production path is the exact canonical form of :mod:`.canonical`, which these cross-check.
"""

from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np

from .exceptions import FeasibilityError

#: Facet systems with |det[a_c, −T_i]| below this are degenerate or parallel to a_c: skipped (ε_d).
FACET_DETERMINANT_TOLERANCE = 1e-9
#: A facet is crossed when every h_cj lies in [−this, 1 + this].
FACET_MEMBERSHIP_TOLERANCE = 1e-9


@dataclasses.dataclass(frozen=True)
class FacetCrossing:
    """One facet system's solution h_c = [s̈, h_c2 … h_cn] (2.8, 2.9) and whether the line crosses it."""

    actuator: int
    bound: str  # "min" (h_i = 0) or "max" (h_i = 1)
    h_c: np.ndarray
    crosses: bool


@dataclasses.dataclass(frozen=True)
class ExtremalAccelerations:
    """[s̈_min, s̈_max], or ``feasible=False`` when no admissible τ exists."""

    sddot_min: float
    sddot_max: float
    feasible: bool
    facets: tuple[FacetCrossing, ...] = ()

    def __repr__(self) -> str:
        if not self.feasible:
            return "ExtremalAccelerations(infeasible)"
        return f"ExtremalAccelerations([{self.sddot_min:.6g}, {self.sddot_max:.6g}])"


def _check(a_c, b_c, J, tau_min, tau_max):
    a_c, b_c = np.asarray(a_c, float).reshape(-1), np.asarray(b_c, float).reshape(-1)
    J = np.atleast_2d(np.asarray(J, float))
    tau_min, tau_max = np.asarray(tau_min, float).reshape(-1), np.asarray(tau_max, float).reshape(-1)
    n = a_c.size
    if b_c.size != n or J.shape[0] != n or tau_min.size != J.shape[1] or tau_max.size != J.shape[1]:
        raise FeasibilityError(
            f"shapes do not match: a_c {a_c.shape}, b_c {b_c.shape}, J {J.shape}, limits {tau_min.shape}"
        )
    for name, value in (("a_c", a_c), ("b_c", b_c), ("J", J), ("tau_min", tau_min), ("tau_max", tau_max)):
        if not np.all(np.isfinite(value)):
            raise FeasibilityError(f"{name} is not finite")
    if np.any(tau_min >= tau_max):
        raise FeasibilityError("every actuator needs tau_min < tau_max")
    return a_c, b_c, J, tau_min, tau_max


def algorithm_one(a_c, b_c, J, tau_min, tau_max) -> ExtremalAccelerations:
    """Algorithm I (facets, 2.6–2.9): valid for singular and non-singular square J.

    τ = τ_min + t h, h ∈ [0, 1]ⁿ (2.6), t = diag(τ_max − τ_min); a_c s̈ = T h + (J τ_min − b_c) (2.7).
    For facet i, [a_c, −T_i] h_c = J τ_min − b_c (min, h_i = 0; 2.8) or J(τ_min + t_i) − b_c
    (max, h_i = 1; 2.9), T_i = J t without column i. The line crosses the facet if h_cj ∈ [0, 1].
    """
    a_c, b_c, J, tau_min, tau_max = _check(a_c, b_c, J, tau_min, tau_max)
    n = a_c.size
    if J.shape[1] != n:
        raise FeasibilityError("Algorithm I needs a square J")
    t = np.diag(tau_max - tau_min)
    base = J @ tau_min - b_c
    crossings: list[FacetCrossing] = []
    values: list[float] = []
    for i in range(n):
        T_i = J @ np.delete(t, i, axis=1)
        A = np.column_stack([a_c, -T_i])
        if abs(np.linalg.det(A)) < FACET_DETERMINANT_TOLERANCE * max(1.0, np.abs(A).max() ** n):
            continue
        for bound, rhs in (("min", base), ("max", base + J @ t[:, i])):
            h_c = np.linalg.solve(A, rhs)
            others = h_c[1:]
            crosses = bool(np.all(others >= -FACET_MEMBERSHIP_TOLERANCE) and np.all(others <= 1 + FACET_MEMBERSHIP_TOLERANCE))
            crossings.append(FacetCrossing(i, bound, h_c, crosses))
            if crosses:
                values.append(float(h_c[0]))
    if not values:
        return ExtremalAccelerations(np.nan, np.nan, False, tuple(crossings))
    return ExtremalAccelerations(min(values), max(values), True, tuple(crossings))


def algorithm_two(a_c, b_c, J, tau_min, tau_max) -> ExtremalAccelerations:
    """Algorithm II (2.10–2.13), J invertible: â s̈ + b̂ = τ with â = J⁻¹a_c, b̂ = J⁻¹b_c."""
    a_c, b_c, J, tau_min, tau_max = _check(a_c, b_c, J, tau_min, tau_max)
    if J.shape[0] != J.shape[1]:
        raise FeasibilityError("Algorithm II needs a square J")
    try:
        a_hat = np.linalg.solve(J, a_c)
        b_hat = np.linalg.solve(J, b_c)
    except np.linalg.LinAlgError:
        raise FeasibilityError("Algorithm II needs an invertible J (use Algorithm I or the canonical form)") from None
    lower, upper = -np.inf, np.inf
    for i in range(a_c.size):
        if a_hat[i] > 0:
            lo, hi = (tau_min[i] - b_hat[i]) / a_hat[i], (tau_max[i] - b_hat[i]) / a_hat[i]
        elif a_hat[i] < 0:
            lo, hi = (tau_max[i] - b_hat[i]) / a_hat[i], (tau_min[i] - b_hat[i]) / a_hat[i]
        else:  # â_i = 0: no bound on s̈, but b̂_i itself must be admissible
            if not tau_min[i] <= b_hat[i] <= tau_max[i]:
                return ExtremalAccelerations(np.nan, np.nan, False)
            continue
        lower, upper = max(lower, lo), min(upper, hi)
    if upper < lower:
        return ExtremalAccelerations(np.nan, np.nan, False)
    return ExtremalAccelerations(float(lower), float(upper), True)


def joint_bounds(a_c, b_c, J, tau_min, tau_max) -> np.ndarray:
    """Algorithm II's per-actuator intervals of s̈ (rows [lo, hi]; ±inf where â_i = 0)."""
    a_c, b_c, J, tau_min, tau_max = _check(a_c, b_c, J, tau_min, tau_max)
    a_hat, b_hat = np.linalg.solve(J, a_c), np.linalg.solve(J, b_c)
    out = np.full((a_c.size, 2), [-np.inf, np.inf])
    for i in range(a_c.size):
        if a_hat[i] != 0:
            ends = sorted(((tau_min[i] - b_hat[i]) / a_hat[i], (tau_max[i] - b_hat[i]) / a_hat[i]))
            out[i] = ends
    return out


def pseudo_inverse(J: np.ndarray, sigma_tolerance: float) -> np.ndarray:
    """J# from the SVD J = U Σ Vᵀ, singular values below σ_tol dropped (2.15, 2.16)."""
    U, S, Vt = np.linalg.svd(np.atleast_2d(J))
    keep = S > sigma_tolerance
    return (Vt[: S.size][keep].T / S[keep]) @ U[:, : S.size][:, keep].T


def inverse_dynamics(J, a_c, b_c, sddot: float, sigma_tolerance: float = 1e-9,
                     required: Optional[np.ndarray] = None) -> np.ndarray:
    """τ = J#(a_c s̈ + b_c) (2.14); exact at full rank, consistent at a singularity only for the feasible s̈."""
    force = np.asarray(a_c) * sddot + np.asarray(b_c) if required is None else required
    return pseudo_inverse(J, sigma_tolerance) @ force
