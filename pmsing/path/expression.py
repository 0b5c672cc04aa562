"""Expressions of the path parameter s in a restricted grammar, with exact symbolic derivatives.

Grammar (nothing else is accepted; the user's text is never evaluated as Python)::

    expr   := number | s | pi | e | expr (+ | - | * | / | ^) expr | -expr | +expr | (expr)
            | f(expr)     with f in sin cos tan exp log sqrt sinh cosh tanh asin acos atan

``^`` is the power (``**`` is accepted too). The text is parsed with Python's ``ast`` module in
``eval`` mode — which only builds a syntax tree — and the tree is walked against the whitelist
above; any other node (names, attributes, calls of anything else, subscripts, lambdas, …) is
rejected with :class:`PathExpressionError`. Derivatives are built symbolically, so r′ and r″ are
exact (no finite differences).

Expressions are DAGs, not trees: nodes are hash-consed (structurally equal subexpressions are one
object) and each node's derivative is built once, so r′ and r″ of a nested expression such as
``((s^s)^s)^s`` stay linear in its size instead of growing exponentially; every evaluation walks the
DAG once (:func:`compile_scalar`, :func:`compile_vector`). Bounds on untrusted input: the text's
length and nesting, and the DAG's node count after differentiation (``MAX_EXPRESSION_NODES``).
For speed, :func:`compile_scalar` turns validated DAGs (not the text) into one plain Python function
of s whose only names are s and the whitelisted functions.
"""

from __future__ import annotations

import ast
import math
import weakref
from typing import Callable, Optional

import numpy as np

from .exceptions import PathExpressionError

#: Longest accepted expression (characters) and deepest nesting: bounds on untrusted input.
MAX_EXPRESSION_LENGTH = 2000
MAX_EXPRESSION_DEPTH = 60
#: Most DAG nodes in one piece's r, r′ and r″ together (each costs one operation per evaluation).
MAX_EXPRESSION_NODES = 20000

#: Hash-consing table: (kind, operator or name, child ids) → the one node with that structure.
_INTERNED: "weakref.WeakValueDictionary[tuple, Expr]" = weakref.WeakValueDictionary()


def _interned(cls: type, key: tuple, *fields) -> "Expr":
    node = _INTERNED.get(key)
    if node is None:
        node = object.__new__(cls)
        node._set(*fields)
        _INTERNED[key] = node
    return node




class Expr:
    """A node of an expression tree in s.

    ``expr(s)`` evaluates with numpy (arrays welcome); ``expr.scalar(s)`` evaluates one float with the
    math module, which is far cheaper per call (controllers and samplers call it per step).
    """

    def diff(self) -> "Expr":
        """d/ds, built once per node (the DAG's shared subexpressions share their derivatives)."""
        cached = self.__dict__.get("_derivative")
        if cached is None:
            cached = self._diff()
            self.__dict__["_derivative"] = cached
        return cached

    def _diff(self) -> "Expr":  # pragma: no cover - abstract
        raise NotImplementedError

    def __call__(self, s):
        """Value at s (numpy, arrays welcome): one walk of the DAG."""
        return compile_vector([self])(s)[0]

    def scalar(self, s: float) -> float:
        """Value at one float s (math module), nan outside the domain."""
        return compile_scalar([self])(s)[0]


class Const(Expr):
    """A number; interned by value like the other nodes."""

    def __new__(cls, value: float) -> "Const":
        value = float(value)
        return _interned(cls, ("const", repr(value)), value)  # type: ignore[return-value]

    def __init__(self, value: float) -> None:  # the field is set once, by __new__
        pass

    def _set(self, value: float) -> None:
        self.value = value

    def __getnewargs__(self):
        return (self.value,)

    def _diff(self) -> Expr:
        return ZERO

    def __repr__(self) -> str:
        return repr(self.value)


ZERO, ONE = Const(0.0), Const(1.0)


class Var(Expr):
    def _diff(self) -> Expr:
        return ONE

    def __repr__(self) -> str:
        return "s"


#: The variable s (one node, shared by every expression).
VAR = Var()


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
    """a op b; structurally equal nodes are one object (hash-consed)."""

    def __new__(cls, op: str, a: Expr, b: Expr) -> "Binary":
        return _interned(cls, ("binary", op, id(a), id(b)), op, a, b)  # type: ignore[return-value]

    def __init__(self, op: str, a: Expr, b: Expr) -> None:  # fields are set once, by __new__
        pass

    def _set(self, op: str, a: Expr, b: Expr) -> None:
        self.op, self.a, self.b = op, a, b

    def __getnewargs__(self):
        return self.op, self.a, self.b

    def _diff(self) -> Expr:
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
        return f"<{self.op} of {_count([self])} nodes>"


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
    """f(arg) for a whitelisted function; hash-consed like :class:`Binary`."""

    def __new__(cls, name: str, arg: Expr) -> "Func":
        return _interned(cls, ("func", name, id(arg)), name, arg)  # type: ignore[return-value]

    def __init__(self, name: str, arg: Expr) -> None:  # fields are set once, by __new__
        pass

    def _set(self, name: str, arg: Expr) -> None:
        self.name, self.arg = name, arg

    def __getnewargs__(self):
        return self.name, self.arg

    def _diff(self) -> Expr:
        return mul(_RULES[self.name](self.arg), self.arg.diff())

    def __repr__(self) -> str:
        return f"<{self.name} of {_count([self])} nodes>"


def _children(e: Expr) -> tuple[Expr, ...]:
    if isinstance(e, Binary):
        return (e.a, e.b)
    if isinstance(e, Func):
        return (e.arg,)
    return ()


def _count(exprs: list[Expr]) -> int:
    """Distinct nodes of the DAG below ``exprs``."""
    seen: set[int] = set()
    stack = list(exprs)
    while stack:
        e = stack.pop()
        if id(e) not in seen:
            seen.add(id(e))
            stack.extend(_children(e))
    return len(seen)


def check_size(exprs: list[Expr], what: str) -> None:
    """Refuse a DAG (e.g. one piece's r, r′, r″) of more than ``MAX_EXPRESSION_NODES`` nodes."""
    count = _count(exprs)
    if count > MAX_EXPRESSION_NODES:
        raise PathExpressionError(f"{what}: {count} operations after differentiation exceed the limit of "
                                  f"{MAX_EXPRESSION_NODES}")


_CONSTANTS = {"pi": math.pi, "e": math.e}
_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "^"}


def _build(node: ast.AST, text: str, depth: int) -> Expr:
    if depth > MAX_EXPRESSION_DEPTH:
        raise PathExpressionError(f"expression {text} is nested too deeply")
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        try:
            value = float(node.value)
        except OverflowError:
            value = math.inf
        if not math.isfinite(value):
            raise PathExpressionError(f"expression {text}: a number is too large (not finite as a float)")
        return Const(value)
    if isinstance(node, ast.Name):
        if node.id == "s":
            return VAR
        if node.id in _CONSTANTS:
            return Const(_CONSTANTS[node.id])
        raise PathExpressionError(f"expression {text}: unknown name '{node.id[:40]}' (allowed: s, pi, e)")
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
        f"expression {text}: {type(node).__name__} is not allowed (numbers, s, pi, e, + - * / ^ and "
        f"{', '.join(sorted(_FUNCTIONS))} only)"
    )


def parse_expression(text: str) -> Expr:
    """Parse an expression of s; raises :class:`PathExpressionError` outside the grammar."""
    if not isinstance(text, (str, int, float)) or isinstance(text, bool):
        raise PathExpressionError(f"an expression must be a string or number, not a {type(text).__name__}")
    text = str(text)
    if len(text) > MAX_EXPRESSION_LENGTH:
        raise PathExpressionError(f"expression of {len(text)} characters exceeds {MAX_EXPRESSION_LENGTH}")
    try:
        tree = ast.parse(text.replace("^", "**"), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError, OverflowError):
        raise PathExpressionError(f"expression {_quote(text)} is not well-formed") from None
    try:
        return _build(tree.body, _quote(text), 0)
    except RecursionError:
        raise PathExpressionError(f"expression {_quote(text)} is nested too deeply") from None


def _quote(text: str) -> str:
    """The user's expression for a message: quoted, shortened past 60 characters."""
    return '"' + (text if len(text) <= 60 else text[:57] + "...") + '"'



def _emit_source(exprs: list[Expr], division: Optional[str] = None) -> str:
    """Source of ``def _f(s)`` returning every expression, one line per DAG node (post-order).

    Powers go through ``_pow``; with ``division`` (a function name), quotients go through it too."""
    lines: list[str] = []
    names: dict[int, str] = {}

    def leaf(e: Expr) -> str | None:
        if isinstance(e, Const):
            return repr(e.value) if math.isfinite(e.value) else ("_nan" if e.value != e.value else
                                                                 ("_inf" if e.value > 0 else "(-_inf)"))
        if isinstance(e, Var):
            return "s"
        return names.get(id(e))

    for root in exprs:  # iterative post-order: deep DAGs must not hit Python's recursion limit
        stack: list[tuple[Expr, bool]] = [(root, False)]
        while stack:
            e, expanded = stack.pop()
            if leaf(e) is not None:
                continue
            if not expanded:
                stack.append((e, True))
                stack.extend((c, False) for c in _children(e) if leaf(c) is None)
                continue
            if isinstance(e, Binary):
                a, b = leaf(e.a), leaf(e.b)
                if e.op == "^":
                    code = f"_pow({a}, {b})"
                elif e.op == "/" and division is not None:
                    code = f"{division}({a}, {b})"
                else:
                    code = f"({a} {e.op} {b})"
            elif isinstance(e, Func):
                code = f"_{e.name}({leaf(e.arg)})"
            else:  # pragma: no cover - every node type is handled above
                raise PathExpressionError(f"cannot compile {e!r}")
            name = f"t{len(names)}"
            names[id(e)] = name
            lines.append(f"    {name} = {code}")
    results = [leaf(e) for e in exprs]
    return "def _f(s):\n" + "\n".join(lines) + f"\n    return ({', '.join(results)},)\n"


def _compile(source: str, namespace: dict) -> Callable:
    namespace["__builtins__"] = {}
    exec(compile(source, "<pmsing expression>", "exec"), namespace)  # noqa: S102 - generated from validated DAGs
    return namespace["_f"]


def _scalar_pow(x: float, y: float) -> float:
    try:
        value = x**y
    except (ZeroDivisionError, OverflowError):
        return math.nan
    return value if isinstance(value, float) else math.nan  # complex: outside the domain


def _safe(function: Callable[[float], float]) -> Callable[[float], float]:
    def call(x: float) -> float:
        try:
            return function(x)
        except (ValueError, OverflowError):  # outside the function's domain, like numpy's nan
            return math.nan

    return call


def _safe_div(x: float, y: float) -> float:
    try:
        return x / y
    except ZeroDivisionError:
        return math.nan if x == 0 or x != x else math.copysign(math.inf, x) * math.copysign(1.0, y)


def compile_scalar(exprs: list[Expr]) -> Callable[[float], tuple[float, ...]]:
    """One Python function s ↦ (e_1(s), …, e_k(s)) for a list of expression DAGs.

    The source is generated from the *validated* DAGs (never from the user's text): numbers as
    ``repr`` of floats, the variable ``s``, arithmetic operators and the whitelisted math functions,
    evaluated in a namespace that holds only those functions. Every node is computed once (shared
    subexpressions such as sin s, cos s in r, r′, r″ too). Where the fast function meets a domain
    error (log of a negative number, division by zero) it falls back to a guarded version that
    returns nan there, as numpy does.
    """
    namespace: dict = {f"_{k}": v for k, v in _SCALAR_FUNCTIONS.items()}
    namespace.update(_pow=_scalar_pow, _inf=math.inf, _nan=math.nan)
    fast = _compile(_emit_source(exprs), namespace)
    guarded = None

    def evaluate(s: float) -> tuple[float, ...]:
        nonlocal guarded
        try:
            return fast(s)
        except (ValueError, ZeroDivisionError, OverflowError):
            if guarded is None:  # built on the first domain error only
                guarded_ns: dict = {f"_{k}": _safe(v) for k, v in _SCALAR_FUNCTIONS.items()}
                guarded_ns.update(_pow=_scalar_pow, _div=_safe_div, _inf=math.inf, _nan=math.nan)
                guarded = _compile(_emit_source(exprs, division="_div"), guarded_ns)
            return guarded(s)

    return evaluate


def compile_vector(exprs: list[Expr]) -> Callable[[np.ndarray], tuple[np.ndarray, ...]]:
    """As :func:`compile_scalar`, with numpy: s an array, results arrays of its shape (nan outside
    the domain, no warnings)."""
    source = _emit_source(exprs)
    namespace: dict = {f"_{k}": v for k, v in _FUNCTIONS.items()}
    namespace.update(_pow=np.power, _inf=math.inf, _nan=math.nan)
    fast = _compile(source, namespace)
    guarded = None

    def evaluate(s) -> tuple[np.ndarray, ...]:
        nonlocal guarded
        x = np.asarray(s, dtype=float)
        with np.errstate(all="ignore"):
            try:
                values = fast(x)
            except ZeroDivisionError:  # a quotient of constants (pi/0): Python floats, not numpy's
                if guarded is None:  # quotients through numpy's divide, which gives ±inf or nan
                    guarded_ns = dict(namespace, _div=np.divide)
                    guarded = _compile(_emit_source(exprs, division="_div"), guarded_ns)
                values = guarded(x)
        return tuple(np.broadcast_to(np.asarray(v, dtype=float), x.shape).copy() for v in values)

    return evaluate
