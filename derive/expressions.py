"""Expressions in model files, parsed as data.

A model description writes points and positions as short expressions
(``"x + b*theta - d*beta"``).  SymPy's own parser evaluates Python, so a model
file could run code through it; these never reach it.  :func:`parse` reads the
text with Python's :mod:`ast` and builds the SymPy expression itself from a
whitelist: numbers, declared names, ``+ - * / **``, unary minus, parentheses
and the functions of :data:`FUNCTIONS`.  Anything else (attributes, calls of
other names, subscripts, lambdas, comprehensions, strings, comparisons) is
refused with a message naming what was found.
"""

from __future__ import annotations

import ast
from collections.abc import Mapping

import sympy as sp

#: The only functions an expression may call.
FUNCTIONS = {"sqrt": sp.sqrt, "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "exp": sp.exp, "Abs": sp.Abs}
MAX_LENGTH = 2000  # characters: a description's expressions are short

_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a ** b,
}


class ExpressionError(ValueError):
    """An expression uses something outside the whitelist; the message says what."""


def parse(text: str, names: Mapping[str, sp.Symbol]) -> sp.Expr:
    """The SymPy expression of ``text``, whose names must all be in ``names``.

    Raises
    ------
    ExpressionError
        For anything but numbers, ``names``, ``+ - * / **``, unary ``+ -``,
        parentheses and calls of :data:`FUNCTIONS` with one argument.
    """
    if not isinstance(text, str):
        raise ExpressionError(f"expected an expression in quotes, got {text!r}")
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression longer than {MAX_LENGTH} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as err:
        raise ExpressionError(f"cannot parse {text!r}: {err.msg}") from None
    return _build(tree.body, names)


def _build(node: ast.AST, names: Mapping[str, sp.Symbol]) -> sp.Expr:
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return sp.Rational(node.value) if isinstance(node.value, int) else sp.Float(node.value)
    if isinstance(node, ast.Name):
        if node.id not in names:
            raise ExpressionError(f"unknown name '{node.id}' (declared: {', '.join(sorted(names))})")
        return names[node.id]
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _BINARY[type(node.op)](_build(node.left, names), _build(node.right, names))
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _build(node.operand, names)
        return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
        if len(node.args) != 1 or node.keywords:
            raise ExpressionError(f"{node.func.id}() takes exactly one argument")
        return FUNCTIONS[node.func.id](_build(node.args[0], names))
    raise ExpressionError(f"'{ast.unparse(node)}' is not allowed ({_what(node)}); allowed: numbers, declared names, "
                          f"+ - * / **, parentheses, {', '.join(sorted(FUNCTIONS))}")


def _what(node: ast.AST) -> str:
    kinds = {ast.Attribute: "attribute access", ast.Call: "a call", ast.Subscript: "subscript",
             ast.Lambda: "lambda", ast.ListComp: "comprehension", ast.GeneratorExp: "comprehension",
             ast.SetComp: "comprehension", ast.DictComp: "comprehension", ast.Compare: "comparison",
             ast.BoolOp: "boolean operator", ast.Constant: "a constant that is not a number",
             ast.NamedExpr: "assignment", ast.IfExp: "conditional"}
    for kind, label in kinds.items():
        if isinstance(node, kind):
            return label
    return type(node).__name__


def linear_terms(expr: sp.Expr, coordinates: list[sp.Symbol]) -> tuple[list[sp.Expr], sp.Expr]:
    """Split ``expr`` into its linear part in ``coordinates`` and the rest.

    Returns (non-linear terms, constant part): an expression is linear without
    offset when both are empty/zero.
    """
    coords = set(coordinates)
    nonlinear, constant = [], sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(expr)):
        present = term.free_symbols & coords
        if not present:
            constant += term
        # linear: one coordinate q, and d(term)/dq free of every coordinate (so not q^2, x theta, sin(theta))
        elif len(present) != 1 or sp.diff(term, *present).free_symbols & coords:
            nonlinear.append(term)
    return nonlinear, constant
