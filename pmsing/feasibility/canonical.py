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
import math
from typing import Any, Optional, Sequence

import numpy as np

from ..linalg import inverse_in_errstate, is_identity, same_throughout
from ..stacked_list import BatchItem, StackedList, stacked_field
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
    """Half-planes α u + β w ≤ q at one s (P = [α β], shape (m, 2)).

    ``exact``: optional (P_e, q_e, γ), rows α u + β w + γ √w ≤ q_e that the linear rows bound from
    inside (viscous damping: a force linear in ṡ = √w; :mod:`pmsing.uncertainty.robust_sets`).
    Queries at a given w (:class:`SddotTable`) then use the exact rows; queries over w use P, q.
    """

    P: np.ndarray
    q: np.ndarray
    singular: bool
    sigma_ratio: float
    exact: Optional[tuple] = None


def fast_rows(P: np.ndarray, q: np.ndarray, singular: bool, sigma_ratio: float, exact: Optional[tuple] = None) -> Rows:
    """``Rows(P, q, singular, sigma_ratio, exact)`` without the frozen dataclass's __init__ (it sets
    each field by object.__setattr__; the batched row builders make thousands)."""
    rows = object.__new__(Rows)
    rows.__dict__.update(P=P, q=q, singular=singular, sigma_ratio=sigma_ratio, exact=exact)
    return rows


class _BatchRows(BatchItem, Rows):
    """Rows of a batch (:func:`rows_at_arrays` on the fast path): P, q and σ ratio rows of the
    batch's arrays, taken together when first read (:class:`~pmsing.stacked_list.BatchItem`)."""

    _GROUPS = {name: ("P", "q", "sigma_ratio") for name in ("P", "q", "sigma_ratio")}
    _PLAIN = Rows


def batch_rows(P: np.ndarray, q: np.ndarray, ratios: Sequence[float]) -> StackedList:
    """The regular rows (not singular, no exact rows) of N nodes, P (N, m, 2), q (N, m), ratios (N),
    as a :class:`StackedList` carrying P, q and the ratios: each node's rows the same as
    ``fast_rows(P[k], q[k], False, ratios[k])``, its arrays taken when first read."""
    batch = {"P": P, "q": q, "sigma_ratio": ratios}
    new, item = object.__new__, _BatchRows
    out = StackedList()
    append = list.append  # (the StackedList's own append drops `stacked`, set below)
    for k in range(P.shape[0]):
        rows = new(item)
        rows.__dict__.update(singular=False, exact=None, _batch=batch, _k=k)
        append(out, rows)
    out.stacked = {"P": P, "q": q, "sigma_ratio": np.array(ratios, dtype=float)}
    return out


def _normalise(P: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # ‖(α, β)‖ as numpy.linalg.norm computes it (√(α·α + β·β)), without its slow reduction over a
    # last axis of two.
    norms = np.sqrt(P[..., 0] * P[..., 0] + P[..., 1] * P[..., 1])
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


def _one_norm_condition(J: np.ndarray, inverse: np.ndarray) -> np.ndarray:
    """‖J‖₁ ‖J⁻¹‖₁ (largest column sums) of one matrix or of a stack of them."""
    return _one_norms(J) * _one_norms(inverse)


def _one_norms(X: np.ndarray) -> np.ndarray:
    """‖X‖₁ (largest column sum) of one matrix or of a stack. A stack's column sums are added row
    by row on contiguous slices — the order numpy's reduction over axis −2 adds them, so the same
    values, without its slow strided pass (30× on 10⁴ 2 × 2 matrices)."""
    if X.ndim < 3 or X.shape[-2] > 8:
        return np.abs(X).sum(axis=-2).max(axis=-1)
    columns = np.abs(X[..., 0, :])
    for i in range(1, X.shape[-2]):
        columns = columns + np.abs(X[..., i, :])
    return columns.max(axis=-1)


def _small_one_norm_condition(J: np.ndarray, inverse: np.ndarray) -> float:
    """:func:`_one_norm_condition` of one small matrix on Python floats: the same column sums, in the
    same order (numpy adds the rows one after the other along axis −2), without numpy's per-call
    overhead; nan if any entry is nan."""
    out = 1.0
    for rows in (J.tolist(), inverse.tolist()):
        largest = 0.0
        for column in zip(*rows):
            total = 0.0
            for v in column:
                total += abs(v)
            if total != total:
                return math.nan
            largest = max(largest, total)
        out *= largest
    return out


def _inverse_and_condition(J: np.ndarray) -> tuple[Optional[np.ndarray], float]:
    """(J⁻¹, ‖J‖₁‖J⁻¹‖₁) for square J, or (None, inf) when it is not square or exactly singular; a
    condition that is not finite is inf (callers then leave J⁻¹ alone).

    LAPACK's dgesv on the identity (numpy.linalg.inv's own gufunc without its Python wrapper: the
    same bits), the condition on Python floats up to 3 × 3 — controllers call this per step.
    """
    n = J.shape[0]
    if n != J.shape[1]:
        return None, np.inf
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # a singular J gives nan entries
        inverse = inverse_in_errstate(J)
        condition = (_small_one_norm_condition(J, inverse) if n <= 3
                     else float(_one_norm_condition(J, inverse)))
    if condition != condition:  # nan: exactly singular (or non-finite entries)
        return (None, np.inf) if np.isnan(inverse).all() else (inverse, np.inf)
    return inverse, condition


def regular_inverse(J: np.ndarray, max_condition: float = FAST_PATH_CONDITION) -> Optional[np.ndarray]:
    """J⁻¹ when J is square and its 1-norm condition estimate ‖J‖₁‖J⁻¹‖₁ is below max_condition."""
    inverse, condition = _inverse_and_condition(J)
    return inverse if condition <= max_condition else None


def regular_inverses(J: np.ndarray, max_condition: float = FAST_PATH_CONDITION) -> tuple[np.ndarray, np.ndarray]:
    """:func:`regular_inverse` of a stack of matrices: (J⁻¹ per matrix, whether each is regular —
    square with ‖J‖₁‖J⁻¹‖₁ ≤ max_condition; the other inverses are not to be used). The same LAPACK
    inverse per matrix and the same column sums as one matrix alone."""
    count = J.shape[0]
    if J.shape[1] != J.shape[2]:
        return np.full(J.shape, np.nan), np.zeros(count, dtype=bool)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # a singular J gives nan entries
        inverse = inverse_in_errstate(J)
        condition = _one_norm_condition(J, inverse)
    return inverse, condition <= max_condition  # (nan: not regular)


#: (J's shape, dtype and bytes, J⁻¹, condition) of the last J :func:`kept_inverse_and_condition` saw.
_last_inverse: Optional[tuple] = None


def kept_inverse_and_condition(J: np.ndarray) -> tuple[Optional[np.ndarray], float]:
    """:func:`_inverse_and_condition` of J, the last J's kept: the exact searches between nodes of an
    open chain in joint coordinates, and the self-check's force solves there, have J = Φᵀ at every s
    and invert it once. Compared by shape, dtype and bytes, so the same values as inverting again
    (LAPACK's inverse of the same matrix); the inverse returned is shared, not to be written."""
    global _last_inverse
    key = (J.shape, J.dtype.str, J.tobytes())
    last = _last_inverse
    if last is not None and last[0] == key:
        return last[1], last[2]
    inverse, condition = _inverse_and_condition(J)
    _last_inverse = (key, inverse, condition)
    return inverse, condition


def _regular_rows(a, c, g, J, tau_min, tau_max, sdot_upper_bound, singular_tolerance) -> Optional[Rows]:
    """Rows for a well-conditioned square J: τ = J⁻¹(a u + c w + g) (Algorithm II's slabs)."""
    inverse, condition = kept_inverse_and_condition(J)
    if condition > FAST_PATH_CONDITION:
        return None
    P, q = _slab_rows(inverse @ np.column_stack([a, c, g]), tau_min, tau_max, sdot_upper_bound)
    return fast_rows(P, q, False, 1.0 / condition)


_BOUNDS_P = np.array([[0.0, -1.0], [0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]])


def _slab_rows(co: np.ndarray, tau_min: np.ndarray, tau_max: np.ndarray, sdot_upper_bound: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """Normalised rows of τ = co · (u, w, 1) ∈ [τ_min, τ_max] plus the bound rows, for co = J⁻¹[a c g]
    of shape (n_a, 3) or a stack (k, n_a, 3) of them."""
    stack = co.shape[:-2]
    if not stack:  # one node (switching-point searches): the same arrays without the broadcasts
        na = co.shape[0]
        P, q = np.empty((2 * na + 4, 2)), np.empty(2 * na + 4)
        P[:na], P[na:2 * na], P[2 * na:] = co[:, :2], -co[:, :2], _BOUNDS_P
        q[:na], q[na:2 * na] = tau_max - co[:, 2], co[:, 2] - tau_min
        q[2 * na:] = (0.0, sdot_upper_bound**2, SDDOT_CAP, SDDOT_CAP)
        return _normalise(P, q)
    P = np.concatenate([co[..., :2], -co[..., :2], np.broadcast_to(_BOUNDS_P, stack + (4, 2))], axis=-2)
    bounds_q = np.broadcast_to([0.0, sdot_upper_bound**2, SDDOT_CAP, SDDOT_CAP], stack + (4,))
    q = np.concatenate([tau_max - co[..., 2], co[..., 2] - tau_min, bounds_q], axis=-1)
    return _normalise(P, q)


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
    return _interval(float(lower), float(upper), slack)


def _interval(lower: float, upper: float, slack: float) -> tuple[float, float]:
    """[lower, upper], or (nan, nan) when empty beyond the slack."""
    if lower > upper:
        # Equality rows (singular s) meet at one s̈ up to rounding: accept a gap within the slack.
        if lower - upper <= slack * (1.0 + abs(upper)):
            middle = 0.5 * (lower + upper)
            return middle, middle
        return np.nan, np.nan
    return lower, upper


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

    With ``clamp`` (the default) the interval is intersected with w ≥ 0 — an interval entirely below
    0 is empty, not {0}; without, the second coordinate may be any linear quantity the caller
    substituted for w.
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
    if w_max < -FEASIBILITY_SLACK * (1.0 + abs(w_max)):
        return np.nan, np.nan  # all of it below w = 0: nothing with w ≥ 0 (not the point {0})
    return float(max(w_min, 0.0)), float(max(w_max, max(w_min, 0.0)))


def w_range(alpha: Sequence[float], beta: Sequence[float], q: Sequence[float], clamp: bool = True
            ) -> tuple[float, float]:
    """:func:`w_interval` of rows α u + β w ≤ q given as Python floats.

    The same Fourier–Motzkin combinations, slack tests and IEEE operations in the same order, so the
    result is identical to :func:`w_interval` on the same rows, at a fraction of numpy's per-call cost
    on a handful of rows (the controllable-set recursion calls it twice per node). Rows whose
    combination gives NaN (an infinite right-hand side) are handed to :func:`w_interval`, whose NaN
    propagation Python's ``min``/``max`` would not reproduce.
    """
    tol = COEFFICIENT_TOLERANCE
    gammas: list[float] = []
    deltas: list[float] = []
    pos, neg = [], []
    for a, b, r in zip(alpha, beta, q):
        if a > tol:
            pos.append((a, b, r))
        elif a < -tol:
            neg.append((a, b, r))
        else:
            gammas.append(b)
            deltas.append(r)
    if pos and neg:
        for ai, bi, qi in pos:
            for aj, bj, qj in neg:
                gammas.append(ai * bj - aj * bi)
                deltas.append(ai * qj - aj * qi)
    largest = 0.0
    for d in deltas:
        if d != d:
            return w_interval(np.column_stack([alpha, beta]), np.asarray(q, dtype=float), clamp)
        magnitude = abs(d)
        if magnitude > largest:
            largest = magnitude
    scale = 1.0 + largest
    w_max, w_min = math.inf, -math.inf
    limit = -FEASIBILITY_SLACK * scale
    for g, d in zip(gammas, deltas):
        if g > tol:
            ratio = d / g
            if ratio < w_max:
                w_max = ratio
        elif g < -tol:
            ratio = d / g
            if ratio > w_min:
                w_min = ratio
        elif d < limit:
            return math.nan, math.nan
    if w_min > w_max + FEASIBILITY_SLACK * (1.0 + abs(w_max)):
        return math.nan, math.nan
    if not clamp:
        return w_min, max(w_max, w_min)
    if w_max < -FEASIBILITY_SLACK * (1.0 + abs(w_max)):
        return math.nan, math.nan
    lower = max(w_min, 0.0)
    return lower, max(w_max, lower)


def normalised_rows(alpha: Sequence[float], beta: Sequence[float], q: Sequence[float]
                    ) -> tuple[list[float], list[float], list[float]]:
    """:func:`_normalise` on Python floats (‖(α, β)‖ = 1 where the norm exceeds the tolerance)."""
    out_a, out_b, out_q = [], [], []
    for a, b, r in zip(alpha, beta, q):
        norm = math.sqrt(a * a + b * b)
        if not norm > COEFFICIENT_TOLERANCE:
            norm = 1.0
        out_a.append(a / norm)
        out_b.append(b / norm)
        out_q.append(r / norm)
    return out_a, out_b, out_q


def _by_class(code: np.ndarray, fields: Sequence[Optional[np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """(entries (m·size, 4), counts (m, 3)) of m nodes' rows of one row count: each node's rows in the
    order of their class codes (0 α > 0, 1 α < 0, 2 α = 0; stable within a class), its fields
    (q, β, α, γ; None: zeros) gathered side by side, and its rows per class
    (:meth:`SddotTable.native_layout`'s layout)."""
    m, size = code.shape
    flat = (np.argsort(code, axis=1, kind="stable") + size * np.arange(m)[:, None]).reshape(-1)
    block = np.zeros((m * size, 4))
    for column, field in enumerate(fields):
        if field is not None:
            block[:, column] = field.reshape(-1)[flat]
    return block, np.stack([(code == column).sum(axis=1) for column in range(3)], axis=1)


class SddotTable:
    """:func:`sddot_interval` for many nodes' rows, prepared once for repeated queries.

    Each node's rows are split (on first use) into α > 0, α < 0 and α = 0 groups as plain floats; a
    query then does the same arithmetic as :func:`sddot_interval` ((q − β w)/α, the same slack), so
    results are identical, without numpy's per-call overhead on these short arrays. The same rows as
    flat arrays (:meth:`native_layout`) serve the compiled boundary-curve steps
    (:mod:`pmsing.analysis.compiled`), which repeat this arithmetic.
    """

    def __init__(self, rows: list[Rows]) -> None:
        self._nodes: list = [None] * len(rows)
        self._exact: list = [None] * len(rows)
        self._layout: Optional[tuple] = None  # (native_layout, built on first use)
        # Plain rows, grouped by row count and classified by one vectorised test per group (each node's
        # three lists are split from native_layout when a query first reads the node).
        by_size: dict[int, list[int]] = {}
        carried = rows.field("P") if isinstance(rows, StackedList) else None  # (every node's count)
        for k, r in enumerate(rows):
            if r.exact is None:
                by_size.setdefault(r.P.shape[0] if carried is None else carried.shape[1], []).append(k)
        #: Per row count: (node indices, q, β, α, class code, γ or None) stacked, for :meth:`many`.
        self._groups: list[tuple] = []
        self._group_of = np.full(len(rows), -1, dtype=int)
        self._position = np.zeros(len(rows), dtype=int)
        for size, members in by_size.items():
            if len(members) == len(rows):  # every node: the arrays the rows may carry
                P = stacked_field(rows, "P", lambda: np.array([r.P for r in rows])).reshape(len(members), size, 2)
                q = stacked_field(rows, "q", lambda: np.array([r.q for r in rows])).reshape(len(members), size)
            else:
                P = np.array([rows[k].P for k in members]).reshape(len(members), size, 2)
                q = np.array([rows[k].q for k in members]).reshape(len(members), size)
            self._add_group(members, P, q, None)
        # Rows with a √w term, stacked the same way (γ in a sixth field), their per-node lists of
        # (q, β, α, γ).
        by_size_exact: dict[int, list[int]] = {}
        for k, r in enumerate(rows):
            if r.exact is not None:
                by_size_exact.setdefault(r.exact[0].shape[0], []).append(k)
        for size, members in by_size_exact.items():
            P = np.array([rows[k].exact[0] for k in members]).reshape(len(members), size, 2)
            q = np.array([rows[k].exact[1] for k in members]).reshape(len(members), size)
            gamma = np.array([rows[k].exact[2] for k in members]).reshape(len(members), size)
            self._add_group(members, P, q, gamma)
            for k in members:
                self._exact[k] = True

    def _add_group(self, members: list[int], P: np.ndarray, q: np.ndarray, gamma: Optional[np.ndarray]) -> None:
        """One row count's nodes, stacked (for :meth:`many` and :meth:`native_layout`), with each row's
        class: 0 for α > 0, 1 for α < 0, 2 for α = 0."""
        alpha = P[:, :, 0]
        code = np.where(alpha > COEFFICIENT_TOLERANCE, 0, np.where(alpha < -COEFFICIENT_TOLERANCE, 1, 2))
        self._group_of[members] = len(self._groups)
        self._position[members] = np.arange(len(members))
        self._groups.append((np.array(members), q, P[:, :, 1], alpha, code, gamma))

    def _node(self, k: int) -> tuple[list, list, list]:
        """Node k's α > 0, α < 0 and α = 0 rows as lists of plain floats (q, β, α[, γ]), in row order
        within each class; split from :meth:`native_layout` on first use (a scalar query reads few
        nodes now that the boundary curves' ordinary steps are compiled)."""
        node = self._nodes[k]
        if node is None:
            entries, offset, counts, exact = self.native_layout()
            n_pos, n_neg, n_zero = counts[k].tolist()
            start = int(offset[k])
            rows = entries[start:start + n_pos + n_neg + n_zero, :4 if exact[k] else 3].tolist()
            node = self._nodes[k] = (rows[:n_pos], rows[n_pos:n_pos + n_neg], rows[n_pos + n_neg:])
        return node

    def updated(self, rows: list[Rows], changed: Sequence[int]) -> "SddotTable":
        """The table of ``rows``, which equal this table's rows except at the nodes ``changed``: those
        are prepared again, the others copied (the same table as ``SddotTable(rows)``)."""
        changed = [int(k) for k in changed]
        sub = SddotTable([rows[k] for k in changed])
        out = SddotTable.__new__(SddotTable)
        out._nodes, out._exact = list(self._nodes), list(self._exact)
        out._layout = None
        layout = None if self._layout is None else [x.copy() for x in self._layout]
        out._group_of, out._position = self._group_of.copy(), self._position.copy()
        groups = [list(g) for g in self._groups]
        copied: set[int] = set()
        for j, k in enumerate(changed):
            g, g_sub = int(self._group_of[k]), int(sub._group_of[j])
            mine, theirs = groups[g], sub._groups[g_sub]
            if mine[1].shape[1] != theirs[1].shape[1] or (mine[5] is None) != (theirs[5] is None):
                return SddotTable(rows)  # another row structure: prepared afresh
            out._nodes[k], out._exact[k] = None, sub._exact[j]  # (split again from the new layout)
            if g not in copied:
                mine[1:] = [None if array is None else array.copy() for array in mine[1:]]
                copied.add(g)
            p, p_sub = int(self._position[k]), int(sub._position[j])
            for field in range(1, 6 if mine[5] is not None else 5):
                mine[field][p] = theirs[field][p_sub]
        out._groups = [tuple(g) for g in groups]
        if layout is not None:  # the changed nodes' entries rewritten in the order of their new classes
            entries, offset, counts, _ = layout
            nodes = np.array(changed, dtype=int)
            for g in np.unique(self._group_of[nodes]).tolist():
                _, q, beta, alpha, code, gamma = out._groups[g]
                mine = nodes[self._group_of[nodes] == g]
                p = self._position[mine]
                rows = (offset[mine][:, None] + np.arange(code.shape[1])[None, :]).reshape(-1)
                fields = [None if field is None else field[p] for field in (q, beta, alpha, gamma)]
                entries[rows], counts[mine] = _by_class(code[p], fields)
            out._layout = tuple(layout)
        return out

    def __len__(self) -> int:
        return len(self._nodes)

    def __repr__(self) -> str:
        return f"SddotTable(nodes={len(self._nodes)})"

    def native_layout(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The rows as flat arrays for compiled loops: (entries (R, 4) of (q, β, α, γ), first row of
        each node, its counts of α > 0, α < 0 and α = 0 rows (N, 3), whether the node has √w rows).

        Each node's entries are in the order of the scalar query's lists (α > 0, α < 0, α = 0, row
        order kept within each), γ = 0 where a node has no √w rows; built once per table."""
        if self._layout is None:
            n = len(self._nodes)
            offset = np.zeros(n, dtype=np.intc)
            counts = np.zeros((n, 3), dtype=np.intc)
            exact = np.zeros(n, dtype=np.int8)
            blocks, start = [], 0
            for members, q, beta, alpha, code, gamma in self._groups:
                m, size = q.shape
                block, counts[members] = _by_class(code, (q, beta, alpha, gamma))
                blocks.append(block)
                offset[members] = start + size * np.arange(m)
                exact[members] = gamma is not None
                start += m * size
            entries = np.ascontiguousarray(np.concatenate(blocks) if blocks else np.zeros((0, 4)), dtype=float)
            self._layout = (entries, offset, np.ascontiguousarray(counts), exact)
        return self._layout

    def __call__(self, k: int, w: float) -> tuple[float, float]:
        """[s̈_min, s̈_max] at node k and ṡ² = w; (nan, nan) when no s̈ is feasible."""
        if self._exact[k] is not None:  # rows with a √w term: the √w part moves to the right-hand side
            return self._exact_query(k, w)
        pos, neg, zero = self._node(k)
        slack = FEASIBILITY_SLACK * (1.0 + abs(w))
        for q, b, _ in zero:
            if q - b * w < -slack:
                return math.nan, math.nan
        upper = min([(q - b * w) / a for q, b, a in pos]) if pos else math.inf
        lower = max([(q - b * w) / a for q, b, a in neg]) if neg else -math.inf
        if lower <= upper:  # (the usual case, without _interval's call)
            return lower, upper
        return _interval(lower, upper, slack)

    def many(self, nodes: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`__call__` at many (node, w) pairs at once: arrays (s̈_min, s̈_max), nan where no s̈ is
        feasible. The same elementwise arithmetic as the scalar query (with √w rows, (q − γ√w) − βw),
        so the same values; nodes whose bounds are not all finite go through the scalar query."""
        nodes = np.asarray(nodes, dtype=int)
        w = np.asarray(w, dtype=float)
        from ..analysis import compiled  # (at call time: pmsing.analysis imports this package)

        if compiled.intervals is not None and nodes.size and len(self._nodes):
            # The scalar query compiled (_curve_walk.c), at every pair: the same values.
            lower, upper = np.empty(nodes.size), np.empty(nodes.size)
            entries, offset, counts, exact = self.native_layout()
            compiled.intervals(entries, offset, counts, exact, np.ascontiguousarray(nodes, dtype=np.dtype("l")),
                               np.ascontiguousarray(w), FEASIBILITY_SLACK, lower, upper)
            return lower, upper
        lower, upper = np.full(nodes.size, np.nan), np.full(nodes.size, np.nan)
        scalar = np.zeros(nodes.size, dtype=bool)
        group = self._group_of[nodes] if nodes.size else np.zeros(0, dtype=int)
        scalar[group < 0] = True
        for g, (_, q, beta, alpha, code, gamma) in enumerate(self._groups):
            at = np.flatnonzero(group == g)
            if at.size == 0:
                continue
            i = self._position[nodes[at]]
            q_g, b_g, a_g, c_g, w_g = q[i], beta[i], alpha[i], code[i], w[at][:, None]
            slack = FEASIBILITY_SLACK * (1.0 + np.abs(w[at]))
            pos, neg, zero = c_g == 0, c_g == 1, c_g == 2
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # (±inf: no such rows)
                if gamma is None:
                    rhs = q_g - b_g * w_g
                else:
                    rhs = (q_g - gamma[i] * np.sqrt(np.maximum(w_g, 0.0))) - b_g * w_g
                bound = rhs / a_g
                lo = np.max(np.where(neg, bound, -np.inf), axis=1)
                hi = np.min(np.where(pos, bound, np.inf), axis=1)
                crossed = lo > hi
                gap_ok = crossed & (lo - hi <= slack * (1.0 + np.abs(hi)))
                middle = 0.5 * (lo + hi)
            blocked = np.any(zero & (rhs < -slack[:, None]), axis=1)
            finite = np.all(np.where(pos | neg, np.isfinite(bound), np.isfinite(rhs)), axis=1)
            lo_out = np.where(gap_ok, middle, np.where(crossed, np.nan, lo))
            hi_out = np.where(gap_ok, middle, np.where(crossed, np.nan, hi))
            lo_out[blocked], hi_out[blocked] = np.nan, np.nan
            lower[at], upper[at] = lo_out, hi_out
            scalar[at[~finite]] = True
        for j in np.flatnonzero(scalar).tolist():
            lower[j], upper[j] = self(int(nodes[j]), float(w[j]))
        return lower, upper

    def _exact_query(self, k: int, w: float) -> tuple[float, float]:
        """:meth:`__call__` for rows α u + β w + γ √w ≤ q (the same arithmetic as sddot_interval on
        q − γ √w)."""
        pos, neg, zero = self._node(k)
        root = math.sqrt(max(w, 0.0))
        slack = FEASIBILITY_SLACK * (1.0 + abs(w))
        for q, b, _, g in zero:
            if q - g * root - b * w < -slack:
                return np.nan, np.nan
        upper = min([(q - g * root - b * w) / a for q, b, a, g in pos]) if pos else np.inf
        lower = max([(q - g * root - b * w) / a for q, b, a, g in neg]) if neg else -np.inf
        return _interval(lower, upper, slack)


def w_intervals(rows: list[Rows]) -> np.ndarray:
    """:func:`w_interval` (clamped) of many nodes' rows at once: array (nodes, 2) of [w_min, w_max].

    The same pairwise Fourier–Motzkin combinations and slack tests as the scalar function, on rows
    padded to a common count (padding is masked out of every test and of the scale).
    """
    count = len(rows)
    P_all = rows.field("P") if isinstance(rows, StackedList) else None  # (carried: one row count)
    sizes = None if P_all is not None else np.array([r.P.shape[0] for r in rows])
    if sizes is not None and int(sizes.min()) == int(sizes.max()):  # one row count: stacked at once
        P_all, sizes = np.array([r.P for r in rows]), None
    if sizes is None:
        m = P_all.shape[1]
        q = stacked_field(rows, "q", lambda: np.array([r.q for r in rows]))
        alpha, beta = P_all[:, :, 0], P_all[:, :, 1]
    else:  # padded by one scatter: node i's rows go to columns 0 … size_i − 1 of row i
        m = int(sizes.max())
        P_cat = np.concatenate([r.P for r in rows])
        q_cat = np.concatenate([r.q for r in rows])
        node = np.repeat(np.arange(count), sizes)
        column = np.arange(node.size) - np.repeat(np.cumsum(sizes) - sizes, sizes)
        alpha, beta, q = np.zeros((count, m)), np.zeros((count, m)), np.zeros((count, m))
        alpha[node, column], beta[node, column], q[node, column] = P_cat[:, 0], P_cat[:, 1], q_cat
    counts = np.full(count, m, dtype=np.dtype("l")) if sizes is None else sizes.astype(np.dtype("l"))
    from ..analysis import compiled  # (at call time: pmsing.analysis imports this package)

    if compiled.w_limits is not None and count:  # the same loop compiled (_velocity_limits.c)
        out = np.empty((count, 2))
        compiled.w_limits(np.ascontiguousarray(alpha, dtype=float), np.ascontiguousarray(beta, dtype=float),
                          np.ascontiguousarray(q, dtype=float), counts, out, COEFFICIENT_TOLERANCE, FEASIBILITY_SLACK)
        return _canonical(out)
    valid = np.arange(m)[None, :] < counts[:, None]  # node i's first counts[i] rows
    pos = valid & (alpha > COEFFICIENT_TOLERANCE)
    neg = valid & (alpha < -COEFFICIENT_TOLERANCE)
    zero = valid & ~(pos | neg)
    # The scalar function's pairs: every positive row i with every negative row j, as
    # γ = α_i β_j − α_j β_i, δ = α_i q_j − α_j q_i. Rows are gathered per node into a positive and a
    # negative block (stable order, padded), so only opposite-sign pairs are formed.
    n_pos, n_neg = pos.sum(axis=1), neg.sum(axis=1)
    width_pos, width_neg = int(n_pos.max(initial=0)), int(n_neg.max(initial=0))
    if width_pos and width_neg:
        order_pos = np.argsort(~pos, axis=1, kind="stable")[:, :width_pos]
        order_neg = np.argsort(~neg, axis=1, kind="stable")[:, :width_neg]
        has_pos = np.arange(width_pos)[None, :] < n_pos[:, None]
        has_neg = np.arange(width_neg)[None, :] < n_neg[:, None]
        a_i, b_i, q_i = (np.take_along_axis(x, order_pos, axis=1)[:, :, None] for x in (alpha, beta, q))
        a_j, b_j, q_j = (np.take_along_axis(x, order_neg, axis=1)[:, None, :] for x in (alpha, beta, q))
        pair = (has_pos[:, :, None] & has_neg[:, None, :]).reshape(count, -1)
        gamma_pair = (a_i * b_j - a_j * b_i).reshape(count, -1)
        delta_pair = (a_i * q_j - a_j * q_i).reshape(count, -1)
    else:
        pair = np.zeros((count, 0), dtype=bool)
        gamma_pair = delta_pair = np.zeros((count, 0))
    # The α = 0 rows (γ = β, δ = q) and the pairs, each reduced alone and then combined: min and max
    # are exact, so this is the same as reducing them side by side (without padding them into one).
    parts = ((zero, beta, q), (pair, gamma_pair, delta_pair))
    scale = 1.0 + np.maximum(*(np.max(np.abs(d), axis=1, where=used, initial=0.0) for used, _, d in parts))
    limit = -FEASIBILITY_SLACK * scale[:, None]
    w_max, w_min = np.full(count, np.inf), np.full(count, -np.inf)
    bad = np.zeros(count, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for used, gamma, delta in parts:
            up = used & (gamma > COEFFICIENT_TOLERANCE)
            down = used & (gamma < -COEFFICIENT_TOLERANCE)
            flat = used & ~(up | down)
            ratio = delta / gamma
            w_max = np.minimum(w_max, np.min(ratio, axis=1, where=up, initial=np.inf))
            w_min = np.maximum(w_min, np.max(ratio, axis=1, where=down, initial=-np.inf))
            bad |= (flat & (delta < limit)).any(axis=1)
    with np.errstate(invalid="ignore"):
        bad |= w_min > w_max + FEASIBILITY_SLACK * (1.0 + np.abs(w_max))
        bad |= w_max < -FEASIBILITY_SLACK * (1.0 + np.abs(w_max))  # entirely below w = 0: empty
    lower = np.maximum(w_min, 0.0)
    out = np.column_stack([lower, np.maximum(w_max, lower)])
    out[bad] = np.nan
    return _canonical(out)


def _canonical(values: np.ndarray) -> np.ndarray:
    """``values`` with every zero +0.0 and every nan numpy's own nan (in place): which zero or which nan
    a minimum or maximum returns among equal zeros (or nan operands) is the implementation's choice
    (numpy's SIMD loops, a compiled loop); nothing else depends on it."""
    values += 0.0  # (−0.0 + 0.0 = +0.0; every other value unchanged)
    values[values != values] = np.nan
    return values


def rows_at_nodes(coefficients: Sequence[Any], tau_min: np.ndarray, tau_max: np.ndarray,
                  sdot_upper_bound: float = DEFAULT_SDOT_UPPER_BOUND) -> list[Rows]:
    """:func:`rows_at` for many nodes (objects with a, c, g, J): the regular square ones at once.

    Nodes whose J is square and well conditioned get Algorithm II's slabs from one batched inverse
    (the fast path of :func:`rows_at`, same condition test); the others go through :func:`rows_at`.
    """
    if len(coefficients) == 0:
        return []
    a, c, g, J = (stacked_field(coefficients, name, lambda name=name: np.array([getattr(x, name) for x in coefficients]))
                  for name in ("a", "c", "g", "J"))  # (carried by pmsing.path_dynamics.SampledCoefficients)
    return rows_at_arrays(a, c, g, J, tau_min, tau_max, sdot_upper_bound)


def rows_at_arrays(a: np.ndarray, c: np.ndarray, g: np.ndarray, J: np.ndarray, tau_min: np.ndarray,
                   tau_max: np.ndarray, sdot_upper_bound: float = DEFAULT_SDOT_UPPER_BOUND) -> list[Rows]:
    """:func:`rows_at_nodes` on stacked arrays: a, c, g (N, n), J (N, n, n_a); limits (n_a,) or (N, n_a)."""
    count = J.shape[0]
    idx, P, q, ratios = slab_rows_arrays(a, c, g, J, tau_min, tau_max, sdot_upper_bound)
    if idx.size == count:  # every node on the fast path (iterating the arrays yields the same rows as indexing)
        return batch_rows(P, q, ratios)  # type: ignore[return-value]
    out: list[Optional[Rows]] = [None] * count
    for j, i in enumerate(idx.tolist()):
        out[i] = fast_rows(P[j], q[j], False, ratios[j])
    per_node = np.ndim(tau_min) == 2
    for i in range(count):
        if out[i] is None:
            lo, hi = (tau_min[i], tau_max[i]) if per_node else (tau_min, tau_max)
            out[i] = rows_at(a[i], c[i], g[i], J[i], lo, hi, sdot_upper_bound)
    if idx.size == count:  # every node on the fast path: the rows' P, q are rows of these arrays
        out = StackedList(out)
        out.stacked = {"P": P, "q": q}
    return out  # type: ignore[return-value]


def slab_rows_arrays(a: np.ndarray, c: np.ndarray, g: np.ndarray, J: np.ndarray, tau_min: np.ndarray,
                     tau_max: np.ndarray, sdot_upper_bound: float = DEFAULT_SDOT_UPPER_BOUND,
                     repeats: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[float]]:
    """The fast path of :func:`rows_at` for stacked nodes, as arrays: (indices of the nodes whose J is
    square and well conditioned, their rows P (k, 2 n_a + 4, 2) and q (k, 2 n_a + 4), their σ ratios
    1/cond₁(J)). Which nodes qualify depends on J only. The other nodes need :func:`rows_at`.

    ``repeats``: a, c, g and the limits hold ``repeats`` blocks of nodes that share J (one block's
    worth): J is inverted once and its inverse repeated, the same values as inverting J repeated."""
    count = J.shape[0]
    n, na = J.shape[1], J.shape[2]
    empty = (np.zeros(0, dtype=int), np.zeros((0, 2 * na + 4, 2)), np.zeros((0, 2 * na + 4)), [])
    if count == 0 or n != na:
        return empty
    if same_throughout(J):  # one J at every node (an open chain in joint coordinates): inverted once
        inverse_one, condition_one = kept_inverse_and_condition(J[0])
        if inverse_one is None:
            return empty
        total = repeats * count
        return _fast_slabs(np.broadcast_to(inverse_one, (total,) + J.shape[1:]), np.broadcast_to(condition_one, (total,)),
                           a, c, g, tau_min, tau_max, sdot_upper_bound, empty, identity=is_identity(inverse_one))
    # One batched LU-based inverse; if any matrix is exactly singular, one inverse per node.
    try:
        inverse = np.linalg.inv(J)
    except np.linalg.LinAlgError:
        inverse = np.full_like(J, np.nan)
        for i in range(count):
            inv, _ = _inverse_and_condition(J[i])
            if inv is not None:
                inverse[i] = inv
    with np.errstate(invalid="ignore", over="ignore"):
        conditions = _one_norm_condition(J, inverse)
    if repeats > 1:  # (LAPACK inverts each matrix alone: repeating the inverse is inverting the repeats)
        inverse, conditions = np.tile(inverse, (repeats, 1, 1)), np.tile(conditions, repeats)
    return _fast_slabs(inverse, conditions, a, c, g, tau_min, tau_max, sdot_upper_bound, empty)


def _fast_slabs(inverse: np.ndarray, conditions: np.ndarray, a: np.ndarray, c: np.ndarray, g: np.ndarray,
                tau_min: np.ndarray, tau_max: np.ndarray, sdot_upper_bound: float, empty: tuple,
                identity: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[float]]:
    """:func:`slab_rows_arrays` from the nodes' inverses and conditions. ``identity``: every J⁻¹ is
    the identity (a fully actuated open chain in joint coordinates), so J⁻¹[a c g] is [a c g] itself —
    the values of the product (each entry one exact product by 1 plus exact zeros)."""
    fast = np.isfinite(conditions) & (conditions <= FAST_PATH_CONDITION)  # the fast path's test
    if not fast.any():
        return empty
    every = bool(fast.all())
    idx = np.flatnonzero(fast)
    abc = np.stack([a, c, g] if every else [a[idx], c[idx], g[idx]], axis=2)  # (k, n, 3)
    co = abc if identity else (inverse if every else inverse[idx]) @ abc
    if np.ndim(tau_min) == 2:  # limits per node (a local reserve along s)
        P, q = _slab_rows(co, tau_min[idx], tau_max[idx], sdot_upper_bound)
    else:
        P, q = _slab_rows(co, tau_min, tau_max, sdot_upper_bound)
    return idx, P, q, (1.0 / conditions[idx]).tolist()


def binding_constraint(P: np.ndarray, q: np.ndarray, upper: bool) -> Optional[tuple[int, int]]:
    """The constraint of the polygon that sets w_max (``upper``) or w_min, as row indices.

    (i, −1): a row with α = 0 (w ≤ or ≥ q_i/β_i); (i, j): the Fourier–Motzkin pair of rows i and j.
    None when no constraint bounds w on that side. :func:`constraint_w` evaluates the same
    constraint on other rows of the same structure (the next node's), so that where the binding
    constraint changes — a kink of the VLC — can be located on smooth functions of s.

    Every constraint's (γ, δ) at once, in the order of :func:`binding_constraint_scan` (the α = 0
    rows, then the pairs i of α > 0 by j of α < 0): the first of the smallest (largest) w, the same
    key and the same per-entry arithmetic as that scan — on a node's few rows the scan itself, in
    plain floats (a tenth of the numpy calls' cost).
    """
    if P.shape[0] <= FLOAT_SCAN_ROWS:
        return _binding_constraint_floats(P.tolist(), q.tolist(), upper)
    alpha = P[:, 0]
    pos, neg = alpha > COEFFICIENT_TOLERANCE, alpha < -COEFFICIENT_TOLERANCE
    zero, i_pos, j_neg = np.flatnonzero(~(pos | neg)), np.flatnonzero(pos), np.flatnonzero(neg)
    ii, jj = np.repeat(i_pos, j_neg.size), np.tile(j_neg, i_pos.size)  # (the pairs, row-major)
    gamma = np.concatenate([P[zero, 1], P[ii, 0] * P[jj, 1] - P[jj, 0] * P[ii, 1]])
    delta = np.concatenate([q[zero], P[ii, 0] * q[jj] - P[jj, 0] * q[ii]])
    bounding = (gamma > COEFFICIENT_TOLERANCE) if upper else (gamma < -COEFFICIENT_TOLERANCE)
    candidates = np.flatnonzero(bounding)
    if candidates.size == 0:
        return None
    with np.errstate(invalid="ignore", over="ignore"):
        values = delta[candidates] / gamma[candidates]
    # The scan keeps a value only when it beats the best so far, starting from ±inf: nan never, and
    # an infinite value on the bound's own side never.
    beats = (values < np.inf) if upper else (values > -np.inf)
    if not beats.any():
        return None
    kept = np.flatnonzero(beats)
    best = kept[int(np.argmin(values[kept]) if upper else np.argmax(values[kept]))]  # (the first of equals)
    index = int(candidates[best])
    if index < zero.size:
        return int(zero[index]), -1
    index -= zero.size
    return int(ii[index]), int(jj[index])


def binding_constraint_scan(P: np.ndarray, q: np.ndarray, upper: bool) -> Optional[tuple[int, int]]:
    """:func:`binding_constraint` one constraint after the other (the reference its tests compare
    the stacked computation with)."""
    alpha = P[:, 0]
    pos, neg = alpha > COEFFICIENT_TOLERANCE, alpha < -COEFFICIENT_TOLERANCE
    keys = [(i, -1) for i in np.flatnonzero(~(pos | neg)).tolist()]
    keys += [(i, j) for i in np.flatnonzero(pos).tolist() for j in np.flatnonzero(neg).tolist()]
    best, found = (np.inf if upper else -np.inf), None
    for key in keys:
        gamma, delta = _constraint_terms(P, q, key)
        if (gamma > COEFFICIENT_TOLERANCE) if upper else (gamma < -COEFFICIENT_TOLERANCE):
            value = delta / gamma
            if (value < best) if upper else (value > best):
                best, found = value, key
    return found


#: Up to this many rows :func:`binding_constraint` scans the constraints in plain floats.
FLOAT_SCAN_ROWS = 40


def _binding_constraint_floats(P: list, q: list, upper: bool) -> Optional[tuple[int, int]]:
    """:func:`binding_constraint_scan` on rows as Python floats: the same constraints in the same
    order, the same (γ, δ) arithmetic and the same strict comparisons (a nan value never wins, as
    there)."""
    tol = COEFFICIENT_TOLERANCE
    zero, pos, neg = [], [], []
    for i, (a, _) in enumerate(P):
        if a > tol:
            pos.append(i)
        elif a < -tol:
            neg.append(i)
        else:
            zero.append(i)
    best, found = (math.inf if upper else -math.inf), None
    for i in zero:
        gamma = P[i][1]
        if (gamma > tol) if upper else (gamma < -tol):
            value = q[i] / gamma
            if (value < best) if upper else (value > best):
                best, found = value, (i, -1)
    for i in pos:
        a_i, b_i = P[i]
        q_i = q[i]
        for j in neg:
            a_j, b_j = P[j]
            gamma = a_i * b_j - a_j * b_i
            if (gamma > tol) if upper else (gamma < -tol):
                value = (a_i * q[j] - a_j * q_i) / gamma
                if (value < best) if upper else (value > best):
                    best, found = value, (i, j)
    return found


def _constraint_terms(P: np.ndarray, q: np.ndarray, key: tuple[int, int]) -> tuple[float, float]:
    """(γ, δ) of constraint ``key``: it reads γ w ≤ δ (as :func:`w_interval` combines rows)."""
    i, j = key
    if j < 0:
        return float(P[i, 1]), float(q[i])
    return (float(P[i, 0] * P[j, 1] - P[j, 0] * P[i, 1]), float(P[i, 0] * q[j] - P[j, 0] * q[i]))


def constraint_w(P: np.ndarray, q: np.ndarray, key: tuple[int, int]) -> float:
    """w of constraint ``key`` (from :func:`binding_constraint`) on rows P, q (inf if degenerate)."""
    gamma, delta = _constraint_terms(P, q, key)
    return delta / gamma if gamma != 0.0 else np.inf
