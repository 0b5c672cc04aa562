"""Small dense linear algebra with low call overhead (the model and the feasible sets call these per
state, on matrices of a few rows, where numpy.linalg's wrappers cost more than the arithmetic)."""

from __future__ import annotations

import numpy as np
from scipy.linalg import lapack

_IDENTITIES: dict[int, np.ndarray] = {}


def identity(n: int) -> np.ndarray:
    """The n × n identity, built once per size (read only: do not modify it)."""
    matrix = _IDENTITIES.get(n)
    if matrix is None:
        matrix = _IDENTITIES[n] = np.eye(n)
    return matrix


def square_solve(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    """X with matrix X = rhs by LAPACK's dgesv (LU with partial pivoting); None when the matrix is
    exactly singular. With rhs = identity(n) this is the inverse numpy.linalg.inv computes."""
    _, _, solution, info = lapack.dgesv(matrix, rhs)
    return solution if info == 0 else None
