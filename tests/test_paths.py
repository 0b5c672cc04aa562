"""Paths: exact derivatives, joins, files, and untrusted input."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pinocchio as pin
import pytest

from pmsing.path import (
    PathContinuityError, PathExpressionError, PathSpecError, PiecewiseExpressionPath, SE3SplinePath, SplinePath,
    load_path, path_from_document,
)
from pmsing.path.expression import compile_scalar, parse_expression

from conftest import ROBOTS, path2

H = 1e-6


def fd(f, s, h=H):
    return (np.asarray(f(s + h)) - np.asarray(f(s - h))) / (2 * h)


@pytest.mark.parametrize("number", range(1, 7))
def test_thesis_paths_have_exact_derivatives(number):
    path = load_path(f"thesis:{number}")
    assert (path.s_start, path.s_end) == (-2.0, 5.0)
    for s in np.linspace(-1.9, 4.9, 13):
        if any(abs(s - b) < 1e-3 for b in path.breakpoints):
            continue
        assert np.allclose(path.first(s), fd(path.position, s), atol=1e-8)
        assert np.allclose(path.second(s), fd(path.first, s), atol=1e-7)


def test_path2_matches_table():
    path = load_path("thesis:2")
    for s in (-1.0, 0.3, 2.7):
        r, rp, rpp = path2(s)
        assert np.allclose(path.position(s), r) and np.allclose(path.first(s), rp) and np.allclose(path.second(s), rpp)


def test_path5_is_c1_with_jumps_in_second_derivative():
    path = load_path("thesis:5")
    assert path.breakpoints == (0.0, math.pi)
    for b in path.breakpoints:
        left, right = path.one_sided(b, -1), path.one_sided(b, +1)
        assert np.allclose(left[0], right[0]) and np.allclose(left[1], right[1])
        assert not np.allclose(path.second(b, -1), path.second(b, +1))
    assert np.allclose(path.second(0.0, -1), [0.0, -0.08])
    assert np.allclose(path.second(0.0, +1), [0.0, 0.075])


def test_path_file_equals_builtin():
    from_file = load_path(str(ROBOTS / "paths" / "thesis_path5.yaml"))
    builtin = load_path("thesis:5")
    for s in np.linspace(-2, 5, 29):
        assert np.allclose(from_file.position(s), builtin.position(s))
        assert np.allclose(from_file.second(s), builtin.second(s))


def test_spline_path_derivatives():
    path = SplinePath([[0.4, 0.1], [0.5, 0.0], [0.55, 0.1], [0.5, 0.2]], knots=[0, 1, 2.5, 3])
    for s in (0.3, 1.7, 2.9):
        assert np.allclose(path.first(s), fd(path.position, s), atol=1e-8)
        assert np.allclose(path.second(s), fd(path.first, s), atol=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_spline_derivatives_at_one_s_equal_scipy(seed):
    """SplinePath.derivatives (one interval lookup, stacked coefficients) against SciPy's own
    evaluation of the spline and its derivative polynomials, bit for bit (signed zeros included):
    random knots, values over decades, each boundary condition, at the knots, next to them and
    beyond the ends."""
    rng = np.random.default_rng(seed)
    count, dim = int(rng.integers(2, 30)), int(rng.integers(1, 8))
    knots = np.cumsum(rng.uniform(0.01, 2.0, count)) + rng.normal()
    boundary = ("not-a-knot", "natural", "clamped")[seed % 3]
    path = SplinePath(rng.standard_normal((count, dim)) * 10.0 ** rng.uniform(-3, 3), knots, boundary)
    points = np.concatenate([rng.uniform(knots[0], knots[-1], 500), knots, np.nextafter(knots, np.inf),
                             np.nextafter(knots, -np.inf), [knots[0] - 0.5, knots[-1] + 0.5]])
    for s in points.tolist():
        for ours, scipy_value in zip(path.derivatives(s), (path._r(s), path._dr(s), path._ddr(s))):
            assert ours.shape == scipy_value.shape and ours.tobytes() == scipy_value.tobytes(), s


def test_se3_path_angular_velocity_and_its_derivative():
    def quat(r, p, y):
        return pin.Quaternion(pin.rpy.rpyToMatrix(r, p, y)).coeffs()

    path = SE3SplinePath([[0, 0, 0.7], [0.01, 0, 0.72], [0, 0.02, 0.7], [0, 0, 0.69]],
                         [quat(0, 0, 0), quat(0.1, 0, 0.6), quat(0.05, -0.1, 1.2), quat(0, 0, 1.6)])
    for s in (0.001, 1.3, 2.8):
        omega = pin.log3(path.rotation(s + H) @ path.rotation(s - H).T) / (2 * H)
        assert np.allclose(path.first(s)[3:], omega, atol=1e-8)
        assert np.allclose(path.first(s)[:3], fd(lambda v: path.position(v)[:3], s), atol=1e-8)
        assert np.allclose(path.second(s), fd(path.first, s), atol=1e-6)


def test_expression_grammar_derivatives():
    e = parse_expression("0.5 + 0.1*cos(s - pi/2) + s^3/2 + exp(-s)*sqrt(s + 3) + atan(s)^2")
    for s in (-0.7, 0.2, 1.9):
        assert float(e.diff()(s)) == pytest.approx(float(fd(e, s)), rel=1e-7)
        assert float(e.diff().diff()(s)) == pytest.approx(float(fd(e.diff(), s)), rel=1e-6)


def test_compiled_expressions_equal_the_tree_walk():
    texts = ["0.5 + 0.1*cos(s - pi/2) + s^3/2 + exp(-s)*sqrt(s + 3) + atan(s)^2", "log(s) + 1/(s - 1)",
             "(s - 2)^0.5 * tanh(s)", "1e300 * 1e300 * s", "asin(s / 3) + acos(s / 4) - cosh(s) / sinh(s + 5)"]
    exprs = [parse_expression(t) for t in texts]
    exprs += [e.diff() for e in exprs] + [e.diff().diff() for e in exprs]
    fast = compile_scalar(exprs)
    # Domain errors (log of a negative, 1/0, a fractional power of a negative) give nan like the tree walk.
    for s in (-0.7, 0.0, 0.2, 1.0, 1.9, 2.5):
        expected = [e.scalar(s) for e in exprs]
        got = fast(s)
        assert len(got) == len(expected)
        for a, b in zip(got, expected):
            assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, rel=1e-14, abs=1e-300)


@pytest.mark.parametrize("text", [
    "__import__('os').system('touch /tmp/pmsing-pwned')", "open('/etc/passwd').read()", "s.real", "x + 1",
    "(lambda: 1)()", "[1, 2][0]", "True", "1e999", "s if s else 1", "sin(s, 2)", "getattr(s, 'x')",
])
def test_expressions_outside_grammar_are_rejected(text):
    with pytest.raises(PathExpressionError):
        parse_expression(text)
    assert not pathlib.Path("/tmp/pmsing-pwned").exists()


def test_yaml_that_tries_to_run_code(tmp_path):
    marker = tmp_path / "pwned"
    evil = tmp_path / "evil.yaml"
    evil.write_text(f"!!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(PathSpecError, match="not valid YAML"):
        load_path(str(evil))
    assert not marker.exists()
    evil.write_text(f'type: expressions\npieces:\n  - s: [0, 1]\n    x: ["__import__(\'os\').system(\'touch {marker}\')", "s"]\n')
    with pytest.raises(PathExpressionError, match="piece 1, coordinate 1"):
        load_path(str(evil))
    assert not marker.exists()


def test_unknown_path_name():
    with pytest.raises(PathSpecError, match="thesis path 7 does not exist"):
        load_path("thesis:7")
    with pytest.raises(PathSpecError, match="not thesis:N and no such file"):
        load_path("circle-of-doom")


def test_vanishing_first_derivative():
    with pytest.raises(PathContinuityError, match="vanishes at s = 0"):
        path_from_document({"type": "expressions", "pieces": [{"s": [-1, 1], "x": ["0.5 + s^2", "0.1 + s^2"]}]}, "p")


def test_non_c1_join():
    doc = {"type": "expressions", "pieces": [{"s": [0, 1], "x": ["0.5 + 0.1*s", "0.1"]},
                                              {"s": [1, 2], "x": ["0.6", "0.1 + 0.1*(s - 1)"]}]}
    with pytest.raises(PathContinuityError, match="r' jumps at s = 1"):
        path_from_document(doc, "corner")
    doc["pieces"][1]["x"] = ["0.7 + 0.1*(s - 1)", "0.1"]
    with pytest.raises(PathContinuityError, match="r jumps at s = 1"):
        path_from_document(doc, "gap")


def test_nan_in_files():
    with pytest.raises(PathSpecError, match="row 2"):
        path_from_document({"type": "spline", "waypoints": [[0.5, 0.1], [float("nan"), 0.1], [0.6, 0.2]]}, "nan")
    with pytest.raises(PathSpecError, match="not finite at s"):
        path_from_document({"type": "expressions", "pieces": [{"s": [0, 2], "x": ["0.5 + sqrt(1 - s)", "s"]}]}, "root")


def test_piece_bounds_must_chain():
    doc = {"type": "expressions", "pieces": [{"s": [0, 1], "x": ["s", "s"]}, {"s": [1.5, 2], "x": ["s", "s"]}]}
    with pytest.raises(PathSpecError, match="previous piece ends"):
        path_from_document(doc, "p")


def test_expression_path_rejects_wrong_shapes():
    with pytest.raises(PathSpecError):
        PiecewiseExpressionPath([0, 1, 2], [["s", "s"]])
