"""Property tests (hypothesis) of the untrusted-text front ends: the expression grammar and the path
loader. Whatever they are given — expressions built from the grammar, random text, random YAML
documents — they return a valid object or raise pmsing's own errors, never anything else, and
answer within 2 s."""

from __future__ import annotations

import time

import numpy as np
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from pmsing.exceptions import PmsingError
from pmsing.path import load_path_file
from pmsing.path.expression import parse_expression
from pmsing.path.expression_path import PiecewiseExpressionPath

TIME_LIMIT = 2.0
SETTINGS = settings(max_examples=200, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

FUNCTIONS = ["sin", "cos", "tan", "exp", "log", "sqrt", "sinh", "cosh", "tanh", "asin", "acos", "atan"]
leaves = st.one_of(st.just("s"), st.just("pi"), st.just("e"),
                   st.floats(-1e3, 1e3, allow_nan=False).map(lambda v: f"{v:.6g}"),
                   st.integers(0, 10**6).map(str))
expressions = st.recursive(
    leaves,
    lambda inner: st.one_of(
        st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "^", "**"]), inner).map(lambda t: f"({t[0]}{t[1]}{t[2]})"),
        st.tuples(st.sampled_from(FUNCTIONS), inner).map(lambda t: f"{t[0]}({t[1]})"),
        inner.map(lambda t: f"-{t}"),
    ),
    max_leaves=40,
)


def _timed(function, *args):
    start = time.perf_counter()
    try:
        function(*args)
    except PmsingError:
        pass
    elapsed = time.perf_counter() - start
    assert elapsed < TIME_LIMIT, elapsed


def _path_from(text: str) -> None:
    path = PiecewiseExpressionPath([0.5, 1.5], [[text, "0.1 + 0.2*s"]], name="random")
    r, r1, r2 = path.sample(np.linspace(0.5, 1.5, 7))
    assert r.shape == r1.shape == r2.shape == (7, 2)
    path.check()


@SETTINGS
@given(expressions)
@example("(pi/0)")  # a quotient of constants: Python floats, ZeroDivisionError (found by hypothesis 6.x in CI)
@example("s + 1/0")
@example("0/0*s")
def test_grammar_expressions_give_paths_or_pmsing_errors(text):
    _timed(_path_from, text)


@SETTINGS
@given(st.text(max_size=300))
def test_random_text_gives_expressions_or_pmsing_errors(text):
    _timed(parse_expression, text)


@SETTINGS
@given(expressions)
def test_derivatives_agree_with_finite_differences(text):
    """Where an expression is smooth and moderate at s = 0.9, its exact r′ matches a central difference."""
    try:
        path = PiecewiseExpressionPath([0.5, 1.5], [[text, "s"]], name="random")
    except PmsingError:
        return
    s, h = 0.9, 1e-5
    values = [float(path.position(v)[0]) for v in (s - h, s, s + h)]
    exact = float(path.first(s)[0])
    if not (np.all(np.isfinite(values)) and np.isfinite(exact)) or max(map(abs, values + [exact])) > 1e3:
        return
    second = float(path.second(s)[0])
    if not np.isfinite(second) or abs(second) > 1e3:
        return
    assert abs((values[2] - values[0]) / (2 * h) - exact) <= 1e-4 * (1.0 + abs(exact))


yaml_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True), st.text(max_size=20),
              expressions),
    lambda inner: st.one_of(st.lists(inner, max_size=6), st.dictionaries(st.text(max_size=10), inner, max_size=6)),
    max_leaves=30,
)
documents = st.one_of(
    yaml_values,
    st.fixed_dictionaries({"type": st.sampled_from(["expressions", "spline", "se3", "other"])}, optional={
        "pieces": st.lists(st.fixed_dictionaries({}, optional={"s": st.lists(yaml_values, max_size=3),
                                                               "x": st.lists(expressions, max_size=3)}), max_size=4),
        "waypoints": yaml_values, "knots": yaml_values, "positions": yaml_values, "orientations": yaml_values,
        "boundary": yaml_values}),
)


@SETTINGS
@given(documents)
def test_random_yaml_documents_give_paths_or_pmsing_errors(tmp_path_factory, document):
    target = tmp_path_factory.mktemp("yaml") / "path.yaml"
    target.write_text(yaml.safe_dump(document))
    _timed(load_path_file, target)


@SETTINGS
@given(st.text(max_size=2000))
def test_random_yaml_text_gives_paths_or_pmsing_errors(tmp_path_factory, text):
    target = tmp_path_factory.mktemp("text") / "path.yaml"
    target.write_text(text)
    _timed(load_path_file, target)
