"""Expressions of the path parameter s in a restricted grammar, with exact symbolic derivatives.

Grammar (nothing else is accepted; the user's text is never evaluated as Python)::

    expr   := number | s | pi | e | expr (+ | - | * | / | ^) expr | -expr | +expr | (expr)
            | f(expr)     with f in sin cos tan exp log sqrt sinh cosh tanh asin acos atan

``^`` is the power (``**`` is accepted too). The text is parsed with Python's ``ast`` module in
``eval`` mode — which only builds a syntax tree — and the tree is walked against the whitelist
above; any other node (names, attributes, calls of anything else, subscripts, lambdas, …) is
rejected with :class:`PathExpressionError`. Derivatives are built symbolically, so r′ and r″ are
exact (no finite differences). For speed, :func:`compile_scalar` turns validated trees (not the
text) into one plain Python function of s whose only names are s and the whitelisted functions.
"""

from __future__ import annotations

import ast
import math
from typing import Callable

import numpy as np

from .exceptions import PathExpressionError

#: Longest accepted expression (characters) and deepest nesting: bounds on untrusted input.
MAX_EXPRESSION_LENGTH = 2000
MAX_EXPRESSION_DEPTH = 60


class Expr:
    """A node of an expression tree in s.

    ``expr(s)`` evaluates with numpy (arrays welcome); ``expr.scalar(s)`` evaluates one float with the
    math module, which is far cheaper per call (controllers and samplers call it per step).
    """

    def __call__(self, s):  # pragma: no cover - abstract
        raise NotImplementedError

    def scalar(self, s: float) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def diff(self) -> "Expr":  # pragma: no cover - abstract
        raise NotImplementedError


class Const(Expr):
    def __init__(self, value: float) -> None:
        self.value = float(value)

    def __call__(self, s):
        return self.value + 0.0 * np.asarray(s, dtype=float)

    def scalar(self, s: float) -> float:
        return self.value

    def diff(self) -> Expr:
        return ZERO

    def __repr__(self) -> str:
        return repr(self.value)


ZERO, ONE = Const(0.0), Const(1.0)


class Var(Expr):
    def __call__(self, s):
        return np.asarray(s, dtype=float) + 0.0

    def scalar(self, s: float) -> float:
        return s

    def diff(self) -> Expr:
        return ONE

    def __repr__(self) -> str:
        return "s"


def _is_const(e: Expr, value: float | None = None) -> bool:
    return isinstance(e, Const) and (value is None or e.value == value)


def add(a: Expr, b: Expr) -> Expr:
    if _is_const(a, 0.0):
        return b
    if _is_const(b, 0.0):
        return a
    if _is_const(a) and _is_const(b):
        return Const(a.value + b.value)  # type: ignore[attr-defined]
    return Binary("+", a, b)


def sub(a: Expr, b: Expr) -> Expr:
    if _is_const(b, 0.0):
        return a
    if _is_const(a) and _is_const(b):
        return Const(a.value - b.value)  # type: ignore[attr-defined]
    return Binary("-", a, b)


def mul(a: Expr, b: Expr) -> Expr:
    if _is_const(a, 0.0) or _is_const(b, 0.0):
        return ZERO
    if _is_const(a, 1.0):
        return b
    if _is_const(b, 1.0):
        return a
    if _is_const(a) and _is_const(b):
        return Const(a.value * b.value)  # type: ignore[attr-defined]
    return Binary("*", a, b)


def div(a: Expr, b: Expr) -> Expr:
    if _is_const(a, 0.0):
        return ZERO
    if _is_const(b, 1.0):
        return a
    return Binary("/", a, b)


def neg(a: Expr) -> Expr:
    return Const(-a.value) if isinstance(a, Const) else mul(Const(-1.0), a)


class Binary(Expr):
    def __init__(self, op: str, a: Expr, b: Expr) -> None:
        self.op, self.a, self.b = op, a, b

    def __call__(self, s):
        x, y = self.a(s), self.b(s)
        if self.op == "+":
            return x + y
        if self.op == "-":
            return x - y
        if self.op == "*":
            return x * y
        if self.op == "/":
            return x / y
        return np.power(x, y)

    def scalar(self, s: float) -> float:
        x, y = self.a.scalar(s), self.b.scalar(s)
        op = self.op
        if op == "+":
            return x + y
        if op == "-":
            return x - y
        if op == "*":
            return x * y
        try:
            if op == "/":
                return x / y
            value = x**y
            return value if isinstance(value, float) else math.nan  # complex: outside the domain
        except (ZeroDivisionError, OverflowError, ValueError):
            return math.nan

    def diff(self) -> Expr:
        a, b, da, db = self.a, self.b, self.a.diff(), self.b.diff()
        if self.op == "+":
            return add(da, db)
        if self.op == "-":
            return sub(da, db)
        if self.op == "*":
            return add(mul(da, b), mul(a, db))
        if self.op == "/":
            return div(sub(mul(da, b), mul(a, db)), mul(b, b))
        if isinstance(b, Const):  # a^c: c a^(c-1) a'
            return mul(mul(b, Binary("^", a, Const(b.value - 1.0))), da)
        # a^b = exp(b log a): (a^b)(b' log a + b a'/a)
        return mul(self, add(mul(db, Func("log", a)), div(mul(b, da), a)))

    def __repr__(self) -> str:
        return f"({self.a!r} {self.op} {self.b!r})"


def _derivative_rules() -> dict[str, Callable[[Expr], Expr]]:
    return {
        "sin": lambda u: Func("cos", u),
        "cos": lambda u: neg(Func("sin", u)),
        "tan": lambda u: add(ONE, mul(Func("tan", u), Func("tan", u))),
        "exp": lambda u: Func("exp", u),
        "log": lambda u: div(ONE, u),
        "sqrt": lambda u: div(Const(0.5), Func("sqrt", u)),
        "sinh": lambda u: Func("cosh", u),
        "cosh": lambda u: Func("sinh", u),
        "tanh": lambda u: sub(ONE, mul(Func("tanh", u), Func("tanh", u))),
        "asin": lambda u: div(ONE, Func("sqrt", sub(ONE, mul(u, u)))),
        "acos": lambda u: neg(div(ONE, Func("sqrt", sub(ONE, mul(u, u))))),
        "atan": lambda u: div(ONE, add(ONE, mul(u, u))),
    }


_FUNCTIONS = {
    "sin": np.sin, "cos": np.cos, "tan": np.tan, "exp": np.exp, "log": np.log, "sqrt": np.sqrt,
    "sinh": np.sinh, "cosh": np.cosh, "tanh": np.tanh, "asin": np.arcsin, "acos": np.arccos, "atan": np.arctan,
}
_RULES = _derivative_rules()
_SCALAR_FUNCTIONS = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "exp": math.exp, "log": math.log, "sqrt": math.sqrt,
    "sinh": math.sinh, "cosh": math.cosh, "tanh": math.tanh, "asin": math.asin, "acos": math.acos, "atan": math.atan,
}


class Func(Expr):
    def __init__(self, name: str, arg: Expr) -> None:
        self.name, self.arg = name, arg

    def __call__(self, s):
        return _FUNCTIONS[self.name](self.arg(s))

    def scalar(self, s: float) -> float:
        try:
            return _SCALAR_FUNCTIONS[self.name](self.arg.scalar(s))
        except (ValueError, OverflowError):  # outside the function's domain, like numpy's nan
            return math.nan

    def diff(self) -> Expr:
        return mul(_RULES[self.name](self.arg), self.arg.diff())

    def __repr__(self) -> str:
        return f"{self.name}({self.arg!r})"


_CONSTANTS = {"pi": math.pi, "e": math.e}
_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "^"}


def _build(node: ast.AST, text: str, depth: int) -> Expr:
    if depth > MAX_EXPRESSION_DEPTH:
        raise PathExpressionError(f"expression {text!r} is nested too deeply")
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        value = float(node.value)
        if not math.isfinite(value):
            raise PathExpressionError(f"expression {text!r}: number {node.value!r} is not finite")
        return Const(value)
    if isinstance(node, ast.Name):
        if node.id == "s":
            return Var()
        if node.id in _CONSTANTS:
            return Const(_CONSTANTS[node.id])
        raise PathExpressionError(f"expression {text!r}: unknown name {node.id!r} (allowed: s, pi, e)")
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        a, b = _build(node.left, text, depth + 1), _build(node.right, text, depth + 1)
        op = _BINARY[type(node.op)]
        return {"+": add, "-": sub, "*": mul, "/": div}.get(op, lambda x, y: Binary("^", x, y))(a, b)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        inner = _build(node.operand, text, depth + 1)
        return neg(inner) if isinstance(node.op, ast.USub) else inner
    if (
        isinstance(node, ast.Call)
        and isinstance(node.func, ast.Name)
        and node.func.id in _FUNCTIONS
        and len(node.args) == 1
        and not node.keywords
    ):
        return Func(node.func.id, _build(node.args[0], text, depth + 1))
    raise PathExpressionError(
        f"expression {text!r}: {type(node).__name__} is not allowed (numbers, s, pi, e, + - * / ^ and "
        f"{', '.join(sorted(_FUNCTIONS))} only)"
    )


def parse_expression(text: str) -> Expr:
    """Parse an expression of s; raises :class:`PathExpressionError` outside the grammar."""
    if not isinstance(text, (str, int, float)) or isinstance(text, bool):
        raise PathExpressionError(f"expression {text!r} is not a string or number")
    text = str(text)
    if len(text) > MAX_EXPRESSION_LENGTH:
        raise PathExpressionError(f"expression of {len(text)} characters exceeds {MAX_EXPRESSION_LENGTH}")
    try:
        tree = ast.parse(text.replace("^", "**"), mode="eval")
    except (SyntaxError, ValueError, RecursionError):
        raise PathExpressionError(f"expression {text!r} is not well-formed") from None
    return _build(tree.body, text, 0)


def _scalar_pow(x: float, y: float) -> float:
    try:
        value = x**y
    except (ZeroDivisionError, OverflowError):
        return math.nan
    return value if isinstance(value, float) else math.nan  # complex: outside the domain


def compile_scalar(exprs: list[Expr]) -> Callable[[float], tuple[float, ...]]:
    """One Python function s ↦ (e_1(s), …, e_k(s)) for a list of expression trees.

    The source is generated from the *validated* trees (never from the user's text): numbers as
    ``repr`` of floats, the variable ``s``, arithmetic operators and the whitelisted math functions,
    evaluated in a namespace that holds only those functions. Repeated subtrees (sin s, cos s in r,
    r′, r″) are computed once. Where the fast function meets a domain error (log of a negative
    number, division by zero) it falls back to the tree walk, which returns nan as ``Expr.scalar`` does.
    """
    lines: list[str] = []
    names: dict[str, str] = {}

    def emit(e: Expr) -> str:
        if isinstance(e, Const):
            return repr(e.value) if math.isfinite(e.value) else ("_nan" if e.value != e.value else
                                                                 ("_inf" if e.value > 0 else "(-_inf)"))
        if isinstance(e, Var):
            return "s"
        key = repr(e)
        if key in names:
            return names[key]
        if isinstance(e, Binary):
            a, b = emit(e.a), emit(e.b)
            code = f"_pow({a}, {b})" if e.op == "^" else f"({a} {e.op} {b})"
        elif isinstance(e, Func):
            code = f"_{e.name}({emit(e.arg)})"
        else:  # pragma: no cover - every node type is handled above
            raise PathExpressionError(f"cannot compile {e!r}")
        name = f"t{len(names)}"
        names[key] = name
        lines.append(f"    {name} = {code}")
        return name

    results = [emit(e) for e in exprs]
    source = "def _f(s):\n" + "\n".join(lines) + f"\n    return ({', '.join(results)},)\n"
    namespace: dict = {f"_{k}": v for k, v in _SCALAR_FUNCTIONS.items()}
    namespace.update(_pow=_scalar_pow, _inf=math.inf, _nan=math.nan)
    namespace["__builtins__"] = {}
    exec(compile(source, "<pmsing expression>", "exec"), namespace)  # noqa: S102 - generated from validated trees
    fast = namespace["_f"]

    def evaluate(s: float) -> tuple[float, ...]:
        try:
            return fast(s)
        except (ValueError, ZeroDivisionError, OverflowError):
            return tuple(e.scalar(s) for e in exprs)

    return evaluate
