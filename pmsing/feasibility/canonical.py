"""The exact feasible set in the (s̈, ṡ²) plane: a convex polygon per s, as half-planes.

At each s the path dynamics (2.5) with b_c = c ṡ² + g read a u + c w + g = J τ, with u = s̈, w = ṡ²
and τ_min ≤ τ ≤ τ_max. Eliminating τ exactly, for any rank of J, gives rows α u + β w ≤ q:

* J = U Σ Vᵀ (SVD), rank r: singular values ≤ σ_tol·σ_max (the thesis's σ_tol, 2.15) count as 0.
* Left null space U_⊥ (force singularity): U_⊥ᵀ(a u + c w + g) = 0 — the required force must have no
  component in the singular direction; written as two opposite rows. At a singular s this turns the
  polygon into a segment: for each w there is one s̈ (s̈_min = s̈_max, thesis 2.2.3).
* τ = V_r Σ_r⁻¹ U_rᵀ (a u + c w + g) + V_⊥ t with t free (the actuator forces that produce no task
  force); the box on τ gives 2·n_a rows in (u, w, t), and Fourier–Motzkin elimination of t leaves rows
  in (u, w) only. With J invertible this is Algorithm II's slabs; nothing divides by a vanishing σ.

Added rows: w ≥ 0, w ≤ ṡ_ub², |u| ≤ ``SDDOT_CAP``. Rows are normalised to ‖(α, β)‖ = 1.
Queries are exact for the rows: the s̈ interval at given w, and the w-interval [w_min, w_max] of the
polygon (Fourier–Motzkin on u), which gives the velocity limit curves without any search over ṡ.
"""

from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np

from .exceptions import FeasibilityError

#: Relative singular-value threshold σ_tol/σ_max below which J is treated as rank deficient.
SINGULAR_TOLERANCE = 1e-9
#: |u| = |s̈| bound added to keep every polygon bounded (1/s²).
SDDOT_CAP = 1e9
#: Coefficients below this (after normalisation) count as zero.
COEFFICIENT_TOLERANCE = 1e-12
#: Slack on right-hand sides (relative to the rows' scale) when testing feasibility.
FEASIBILITY_SLACK = 1e-9
#: Default upper bound on ṡ (1/s): the UVC is capped at this.
DEFAULT_SDOT_UPPER_BOUND = 1e3


@dataclasses.dataclass(frozen=True)
class Rows:
    """Half-planes α u + β w ≤ q at one s (P = [α β], shape (m, 2))."""

    P: np.ndarray
    q: np.ndarray
    singular: bool
    sigma_ratio: float


def _normalise(P: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    norms = np.linalg.norm(P, axis=-1)
    keep = norms > COEFFICIENT_TOLERANCE
    scale = np.where(keep, norms, 1.0)
    return P / scale[..., None], q / scale


def _fourier_motzkin(A: np.ndarray, b: np.ndarray, column: int) -> tuple[np.ndarray, np.ndarray]:
    """Eliminate variable ``column`` from A z ≤ b."""
    coef = A[:, column]
    scale = np.abs(A).max(axis=1) + 1e-300
    pos = coef > COEFFICIENT_TOLERANCE * scale
    neg = coef < -COEFFICIENT_TOLERANCE * scale
    zero = ~(pos | neg)
    rows, rhs = [A[zero]], [b[zero]]
    if pos.any() and neg.any():
        Ap, bp = A[pos] / coef[pos, None], b[pos] / coef[pos]
        An, bn = A[neg] / -coef[neg, None], b[neg] / -coef[neg]
        rows.append((Ap[:, None, :] + An[None, :, :]).reshape(-1, A.shape[1]))
        rhs.append((bp[:, None] + bn[None, :]).reshape(-1))
    A_out, b_out = np.concatenate(rows), np.concatenate(rhs)
    A_out[:, column] = 0.0
    return np.delete(A_out, column, axis=1), b_out


def rows_at(a: np.ndarray, c: np.ndarray, g: np.ndarray, J: np.ndarray, tau_min: np.ndarray,
            tau_max: np.ndarray, sdot_upper_bound: float = DEFAULT_SDOT_UPPER_BOUND,
            singular_tolerance: float = SINGULAR_TOLERANCE) -> Rows:
    """Exact half-planes of the feasible set in (u, w) = (s̈, ṡ²) at one s (see module doc)."""
    J = np.atleast_2d(J)
    n, na = J.shape
    if a.shape != (n,) or c.shape != (n,) or g.shape != (n,) or tau_min.shape != (na,):
        raise FeasibilityError("coefficient shapes do not match J")
    if n == na:
        fast = _regular_rows(a, c, g, J, tau_min, tau_max, sdot_upper_bound, singular_tolerance)
        if fast is not None:
            return fast
    U, S, Vt = np.linalg.svd(J)
    sigma_max = S[0] if S.size else 0.0
    rank = int(np.sum(S > singular_tolerance * max(sigma_max, 1e-300)))
    V = Vt.T
    coefficients = np.column_stack([a, c, g])  # y = a u + c w + g
    rows_P, rows_q = [], []
    # Left null space: U_⊥ᵀ y = 0, as two opposite rows.
    for k in range(rank, n):
        e = U[:, k] @ coefficients
        rows_P += [e[:2], -e[:2]]
        rows_q += [-e[2], e[2]]
    # τ = V_r Σ_r⁻¹ U_rᵀ y + V_⊥ t, t free; box rows in (u, w, t).
    particular = (V[:, :rank] / S[:rank]) @ (U[:, :rank].T @ coefficients)  # (na, 3)
    free = V[:, rank:]  # (na, na - rank)
    A = np.vstack([np.column_stack([particular[:, :2], free]), np.column_stack([-particular[:, :2], -free])])
    b = np.concatenate([tau_max - particular[:, 2], particular[:, 2] - tau_min])
    for _ in range(free.shape[1]):
        A, b = _fourier_motzkin(A, b, 2)
    rows_P.append(A) if A.size else None
    rows_q.append(b) if b.size else None
    w_cap = sdot_upper_bound**2
    bounds_P = np.array([[0.0, -1.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]])
    bounds_q = np.array([0.0, w_cap, SDDOT_CAP, SDDOT_CAP])
    P = np.vstack([np.atleast_2d(np.asarray(p)).reshape(-1, 2) for p in rows_P] + [bounds_P])
    q = np.concatenate([np.atleast_1d(np.asarray(v, dtype=float)).reshape(-1) for v in rows_q] + [bounds_q])
    P, q = _normalise(P, q)
    ratio = float(S[-1] / sigma_max) if sigma_max > 0 and S.size == min(n, na) else 0.0
    return Rows(P=P, q=q, singular=rank < n, sigma_ratio=ratio if rank == min(n, na) else 0.0)


#: The fast path (τ = J⁻¹ y) is used while the 1-norm condition estimate of J stays below this; the
#: SVD path takes over near singularities, so the two meet far from σ_tol.
FAST_PATH_CONDITION = 1e6


def _inverse_and_condition(J: np.ndarray) -> tuple[Optional[np.ndarray], float]:
    """(J⁻¹, ‖J‖₁‖J⁻¹‖₁) for square J, or (None, inf) when it is not square or exactly singular."""
    if J.shape[0] != J.shape[1]:
        return None, np.inf
    try:
        inverse = np.linalg.inv(J)
    except np.linalg.LinAlgError:
        return None, np.inf
    condition = np.abs(J).sum(axis=0).max() * np.abs(inverse).sum(axis=0).max()
    return inverse, (condition if np.isfinite(condition) else np.inf)


def regular_inverse(J: np.ndarray, max_condition: float = FAST_PATH_CONDITION) -> Optional[np.ndarray]:
    """J⁻¹ when J is square and its 1-norm condition estimate ‖J‖₁‖J⁻¹‖₁ is below max_condition."""
    inverse, condition = _inverse_and_condition(J)
    return inverse if condition <= max_condition else None


def _regular_rows(a, c, g, J, tau_min, tau_max, sdot_upper_bound, singular_tolerance) -> Optional[Rows]:
    """Rows for a well-conditioned square J: τ = J⁻¹(a u + c w + g) (Algorithm II's slabs)."""
    inverse, condition = _inverse_and_condition(J)
    if condition > FAST_PATH_CONDITION:
        return None
    coefficients = inverse @ np.column_stack([a, c, g])
    P = np.vstack([coefficients[:, :2], -coefficients[:, :2], _BOUNDS_P])
    q = np.concatenate([tau_max - coefficients[:, 2], coefficients[:, 2] - tau_min,
                        [0.0, sdot_upper_bound**2, SDDOT_CAP, SDDOT_CAP]])
    P, q = _normalise(P, q)
    return Rows(P=P, q=q, singular=False, sigma_ratio=1.0 / condition)


_BOUNDS_P = np.array([[0.0, -1.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]])


def sddot_interval(P: np.ndarray, q: np.ndarray, w: float) -> tuple[float, float]:
    """[s̈_min, s̈_max] at ṡ² = w; returns (nan, nan) when no s̈ is feasible."""
    alpha, rhs = P[:, 0], q - P[:, 1] * w
    slack = FEASIBILITY_SLACK * (1.0 + abs(w))
    pos, neg = alpha > COEFFICIENT_TOLERANCE, alpha < -COEFFICIENT_TOLERANCE
    zero = ~(pos | neg)
    if np.any(rhs[zero] < -slack):
        return np.nan, np.nan
    upper = np.min(rhs[pos] / alpha[pos]) if pos.any() else np.inf
    lower = np.max(rhs[neg] / alpha[neg]) if neg.any() else -np.inf
    if lower > upper:
        # Equality rows (singular s) meet at one s̈ up to rounding: accept a gap within the slack.
        if lower - upper <= slack * (1.0 + abs(upper)):
            middle = 0.5 * (lower + upper)
            return middle, middle
        return np.nan, np.nan
    return float(lower), float(upper)


def w_interval_at_u(P: np.ndarray, q: np.ndarray, u: float) -> tuple[float, float]:
    """[w_min, w_max] of ṡ² for which the acceleration s̈ = u is feasible; (nan, nan) if none."""
    beta, rhs = P[:, 1], q - P[:, 0] * u
    up, down = beta > COEFFICIENT_TOLERANCE, beta < -COEFFICIENT_TOLERANCE
    flat = ~(up | down)
    if np.any(rhs[flat] < -FEASIBILITY_SLACK * (1.0 + abs(u))):
        return np.nan, np.nan
    w_max = np.min(rhs[up] / beta[up]) if up.any() else np.inf
    w_min = np.max(rhs[down] / beta[down]) if down.any() else -np.inf
    if w_min > w_max:
        return np.nan, np.nan
    return float(max(w_min, 0.0)), float(w_max)


def w_interval(P: np.ndarray, q: np.ndarray, clamp: bool = True) -> tuple[float, float]:
    """[w_min, w_max] of the polygon (Fourier–Motzkin on u); (nan, nan) when it is empty.

    With ``clamp`` (the default) the interval is clipped to w ≥ 0; without, the second coordinate
    may be any linear quantity the caller substituted for w.
    """
    alpha = P[:, 0]
    pos, neg = alpha > COEFFICIENT_TOLERANCE, alpha < -COEFFICIENT_TOLERANCE
    zero = ~(pos | neg)
    gam = [P[zero, 1]]
    dlt = [q[zero]]
    if pos.any() and neg.any():
        ai, bi, qi = alpha[pos][:, None], P[pos, 1][:, None], q[pos][:, None]
        aj, bj, qj = alpha[neg][None, :], P[neg, 1][None, :], q[neg][None, :]
        gam.append(((ai * bj - aj * bi)).reshape(-1))
        dlt.append(((ai * qj - aj * qi)).reshape(-1))
    gamma, delta = np.concatenate(gam), np.concatenate(dlt)
    scale = 1.0 + np.abs(delta).max()
    up, down = gamma > COEFFICIENT_TOLERANCE, gamma < -COEFFICIENT_TOLERANCE
    flat = ~(up | down)
    if np.any(delta[flat] < -FEASIBILITY_SLACK * scale):
        return np.nan, np.nan
    w_max = np.min(delta[up] / gamma[up]) if up.any() else np.inf
    w_min = np.max(delta[down] / gamma[down]) if down.any() else -np.inf
    if w_min > w_max + FEASIBILITY_SLACK * (1.0 + abs(w_max)):
        return np.nan, np.nan
    if not clamp:
        return float(w_min), float(max(w_max, w_min))
    return float(max(w_min, 0.0)), float(max(w_max, max(w_min, 0.0)))
