"""Path files (YAML) and path specifications (``thesis:N`` or a file name).

Three kinds of file, told apart by ``type``::

    type: expressions            # piecewise analytic, coordinates as expressions of s
    pieces:
      - s: [-2, 0]               # bounds may be expressions without s, e.g. pi/2
        x: ["0.56 + 0.075*s", "-0.075 - 0.04*s^2"]
      - s: [0, pi]
        x: ["0.56 + 0.075*cos(s - pi/2)", "0.075*sin(s - pi/2)"]

    type: spline                 # cubic spline through waypoints (vector tasks)
    knots: [0, 1, 2]             # optional, default 0, 1, 2, …
    boundary: not-a-knot         # or natural, clamped
    waypoints: [[0.45, 0.10], [0.50, 0.05], [0.55, 0.10]]

    type: se3                    # pose path for SE(3) tasks
    knots: [0, 1, 2]
    positions: [[0, 0, 0.7], [0.02, 0, 0.7], [0, 0, 0.7]]
    orientations: [[0, 0, 0, 1], [0, 0, 0.38268343, 0.92387953], [0, 0, 0.70710678, 0.70710678]]

Path files are untrusted data: YAML goes through a safe loader (no object construction) that also
refuses anchors and aliases (a few hundred bytes of nested aliases expand to gigabytes) and caps the
node count and nesting; expressions go through the restricted grammar of :mod:`.expression`.
"""

from __future__ import annotations

import os
from typing import Any

from ..files import read_text_bounded
from ..yaml_input import load_yaml
from .base import Path
from .exceptions import PathSpecError
from .expression import parse_expression
from .expression_path import PiecewiseExpressionPath
from .spline_path import SE3SplinePath, SplinePath
from .thesis import thesis_path

#: Largest accepted path file (bytes), YAML nodes, nesting depth and pieces.
MAX_PATH_FILE_SIZE = 1 << 20
MAX_PIECES = 1000


def safe_yaml(stream, name: str) -> Any:
    """One YAML document through pmsing's strict loader (:mod:`pmsing.yaml_input`); errors name the file."""
    return load_yaml(stream, name, PathSpecError)


def _bound(value: Any, where: str) -> float:
    try:
        expr = parse_expression(value)
        result = float(expr(0.0))
        if float(expr(1.0)) != result:
            raise PathSpecError(f"{where}: a bound must not depend on s")
        return result
    except PathSpecError as exc:
        raise PathSpecError(f"{where}: {exc}") from None


def _expressions(doc: dict, name: str) -> PiecewiseExpressionPath:
    pieces = doc.get("pieces")
    if not isinstance(pieces, list) or not pieces:
        raise PathSpecError(f"{name}: 'pieces' must be a non-empty list")
    if len(pieces) > MAX_PIECES:
        raise PathSpecError(f"{name}: {len(pieces)} pieces exceed the limit of {MAX_PIECES}")
    bounds: list[float] = []
    coordinates = []
    for k, piece in enumerate(pieces):
        where = f"{name}: piece {k + 1}"
        if not isinstance(piece, dict) or not isinstance(piece.get("s"), list) or len(piece["s"]) != 2:
            raise PathSpecError(f"{where}: needs 's: [start, end]' and 'x: [expressions]'")
        lo, hi = _bound(piece["s"][0], f"{where} s start"), _bound(piece["s"][1], f"{where} s end")
        if bounds and abs(bounds[-1] - lo) > 1e-12 * max(1.0, abs(lo)):
            raise PathSpecError(f"{where}: starts at s = {lo:g} but the previous piece ends at {bounds[-1]:g}")
        if not bounds:
            bounds.append(lo)
        bounds.append(hi)
        x = piece.get("x")
        if not isinstance(x, list) or not x or len(x) > 64:
            raise PathSpecError(f"{where}: 'x' must be a list of at most 64 expressions")
        if not all(isinstance(e, (str, int, float)) and not isinstance(e, bool) for e in x):
            raise PathSpecError(f"{where}: every coordinate of 'x' must be an expression (text or number)")
        coordinates.append([str(e) if not isinstance(e, str) else e for e in x])
    return PiecewiseExpressionPath(bounds, coordinates, name=name)


def path_from_document(doc: Any, name: str) -> Path:
    """Build a path from a parsed YAML document (a mapping with ``type``)."""
    if not isinstance(doc, dict):
        raise PathSpecError(f"{name}: a path file must be a YAML mapping with a 'type'")
    kind = doc.get("type")
    boundary = doc.get("boundary", "not-a-knot")
    if not isinstance(boundary, str):
        raise PathSpecError(f"{name}: boundary must be one of not-a-knot, natural, clamped")
    if kind == "expressions":
        path: Path = _expressions(doc, name)
    elif kind == "spline":
        if "waypoints" not in doc:
            raise PathSpecError(f"{name}: a spline needs 'waypoints'")
        path = SplinePath(doc["waypoints"], doc.get("knots"), boundary, name=name)
    elif kind == "se3":
        if "positions" not in doc or "orientations" not in doc:
            raise PathSpecError(f"{name}: an se3 path needs 'positions' and 'orientations'")
        path = SE3SplinePath(doc["positions"], doc["orientations"], doc.get("knots"), boundary, name=name)
    else:
        raise PathSpecError(f"{name}: type '{str(kind)[:40]}' is not one of expressions, spline, se3")
    path.check()
    return path


def load_path_file(filename: str | os.PathLike[str]) -> Path:
    name = os.fspath(filename)
    text = read_text_bounded(name, MAX_PATH_FILE_SIZE, "path file", PathSpecError, PathSpecError)
    return path_from_document(safe_yaml(text, name), name)


def load_path(spec: str) -> Path:
    """``thesis:N`` (N = 1…6) or the name of a YAML path file."""
    if spec.startswith("thesis:"):
        number = spec.split(":", 1)[1]
        if not (number.isascii() and number.isdigit() and len(number) <= 3):
            raise PathSpecError(f"unknown path '{spec[:40]}': use thesis:1 … thesis:6 or a path file")
        path = thesis_path(int(number))
        path.check()
        return path
    if not os.path.exists(spec):
        raise PathSpecError(f"unknown path '{spec[:200]}': not thesis:N and no such file")
    return load_path_file(spec)
