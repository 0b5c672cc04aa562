"""Small dense linear algebra with low call overhead (the model and the feasible sets call these per
state, on matrices of a few rows).

numpy only: scipy.linalg's import (0.15–0.2 s) would double the start-up of ``pmsing verify --json``
(docs/design.md, *A quick CLI*); its LAPACK wrappers save about 2–3 µs per call here.
"""

from __future__ import annotations

import numpy as np

_IDENTITIES: dict[int, np.ndarray] = {}
_solve = np.linalg.solve
_LinAlgError = np.linalg.LinAlgError
try:  # numpy's LAPACK gufuncs behind numpy.linalg.inv and .solve (private, present since numpy 1.8)
    from numpy.linalg import _umath_linalg as _gufuncs

    _raw_inverse, _raw_solve_vector = _gufuncs.inv, _gufuncs.solve1
except (ImportError, AttributeError):  # pragma: no cover - a numpy without them takes numpy.linalg's
    _raw_inverse = _raw_solve_vector = None


def identity(n: int) -> np.ndarray:
    """The n × n identity, built once per size (read only: do not modify it)."""
    matrix = _IDENTITIES.get(n)
    if matrix is None:
        matrix = _IDENTITIES[n] = np.eye(n)
    return matrix


def same_throughout(stack: np.ndarray) -> bool:
    """Whether a non-empty stack of matrices (leading axis) holds one matrix throughout — a broadcast
    (stride 0) or equal entries; a NaN entry makes it not so (an open chain in joint coordinates has
    one J at every node)."""
    return stack.shape[0] > 0 and (stack.strides[0] == 0 or bool((stack == stack[0]).all()))


def is_identity(matrix: np.ndarray) -> bool:
    """Whether a square matrix is exactly the identity."""
    return bool(np.array_equal(matrix, identity(matrix.shape[0])))


def max_abs(values: np.ndarray) -> float:
    """max |v| over a small array of any shape; nan if any entry is nan (Python's ``max`` alone would
    keep or drop a nan depending on where it sits). Cheaper than numpy's reduction at this size."""
    flat = values.ravel().tolist()
    if not flat:
        return 0.0
    total = sum(flat)  # a nan (or inf − inf) propagates through the sum
    return max(map(abs, flat)) if total == total else float("nan")


def square_solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    """X with matrix X = rhs by LAPACK's gesv (LU with partial pivoting, through numpy); None when the
    matrix is exactly singular (a zero pivot). With rhs = identity(n) this is the inverse."""
    try:
        return _solve(matrix, rhs)
    except _LinAlgError:
        return None


def inverse_in_errstate(matrix: np.ndarray) -> np.ndarray:
    """A⁻¹ by LAPACK's gesv without numpy.linalg's Python wrapper (≈ 1 µs instead of 4 µs on a 6 × 6).

    A singular matrix gives NaN entries instead of an exception, and sets the floating-point
    'invalid' flag: call this inside ``np.errstate(invalid="ignore", divide="ignore", over="ignore")``
    (the samplers enter it once per path, not per node) and test the entries (:func:`max_abs` is NaN).
    """
    if _raw_inverse is None:  # pragma: no cover
        try:
            return np.linalg.inv(matrix)
        except _LinAlgError:
            return np.full(matrix.shape, np.nan)
    return _raw_inverse(matrix, signature="d->d")


def solve_vector(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x with matrix x = rhs (rhs a vector; or stacks of both, one solve per matrix): numpy.linalg.solve's
    own LAPACK gufunc without its Python wrapper, so the same bits; for matrices that cannot be
    singular (a mass matrix). Were one singular, the result is NaN with a floating-point 'invalid'
    warning instead of an exception."""
    if _raw_solve_vector is None:  # pragma: no cover
        return np.linalg.solve(matrix, rhs)
    return _raw_solve_vector(matrix, rhs, signature="dd->d")


def independent_rows(K: np.ndarray, tolerance: float) -> tuple[int, np.ndarray]:
    """(rank, indices of independent rows) of K by Businger–Golub column-pivoted QR of Kᵀ: at each
    step the row with the largest norm orthogonal to the rows already chosen is taken; the rank is the
    number of steps whose norm exceeds ``tolerance`` × max(first norm, 1). Indices are sorted."""
    rows = np.array(K, dtype=float, copy=True)  # Gram–Schmidt residuals, one per row of K
    m = rows.shape[0]
    chosen: list[int] = []
    if m == 0:
        return 0, np.zeros(0, dtype=int)
    threshold = None
    for _ in range(min(m, rows.shape[1])):
        norms = np.einsum("ij,ij->i", rows, rows)
        norms[chosen] = -1.0
        k = int(np.argmax(norms))
        norm = float(np.sqrt(max(norms[k], 0.0)))
        if threshold is None:
            threshold = tolerance * max(norm, 1.0)
        if not norm > threshold:
            break
        chosen.append(k)
        direction = rows[k] / norm
        rows -= np.outer(rows @ direction, direction)  # twice is enough (Kahan): re-orthogonalise
        rows -= np.outer(rows @ direction, direction)
    return len(chosen), np.array(sorted(chosen), dtype=int)
