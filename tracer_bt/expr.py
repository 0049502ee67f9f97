"""A small, safe expression language for gate conditions, checks and feedback targets.

Tree files hold conditions such as ``sleeve == "long"`` or ``category in multi_step``. They are
parsed here once, when the tree loads (never ``eval``): only literals, names, comparisons,
``in`` / ``not in``, ``and`` / ``or`` / ``not`` and parentheses exist, so a tree file cannot call
code. The parsed :class:`Expression` knows the names it reads (the loader checks them against
the declared blackboard keys) and compiles to a closure that costs well under a microsecond.

Null rule: a comparison whose operand is ``null`` (an unset key) is false, so an unanswered
question never accepts a gate; only an explicit ``x == null`` / ``x != null`` tests for it.
"""

from __future__ import annotations

import functools
import operator
import types
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from tracer_bt.expr_syntax import AstNode, ExprError, parse_syntax
from tracer_bt.vocabulary import MULTI_STEP, SINGLE_STEP, Steps

__all__ = ["CONSTANTS", "MULTI_STEP", "SINGLE_STEP", "ExprError", "Expression", "evaluate", "parse"]

#: Names every expression may read besides blackboard keys and tree params: the objects of
#: each kind of :class:`~tracer_bt.vocabulary.Steps` (``category in multi_step``).
CONSTANTS: Mapping[str, tuple[str, ...]] = {
    Steps.MULTI.value: MULTI_STEP,
    Steps.SINGLE.value: SINGLE_STEP,
}

Getter = Callable[[], Any]


def _compare(op: str, left: Getter, right: Getter, null_literal: bool) -> Getter:
    """One comparison closure following the null rule (module docstring)."""
    if op == "==":
        if null_literal:
            return lambda: left() is right()
        return lambda: (a := left()) is not None and a == right()
    if op == "!=":
        if null_literal:
            return lambda: left() is not right()
        return lambda: (a := left()) is not None and (b := right()) is not None and a != b
    if op in ("in", "not in"):
        negate = op == "not in"

        def contains() -> bool:
            a, b = left(), right()
            if a is None or b is None or not isinstance(b, (tuple, list, str, frozenset, set)):
                return False
            try:
                return (a in b) != negate
            except TypeError:  # e.g. a number in a string
                return False

        return contains
    fn = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge}[op]

    def ordered() -> bool:
        a, b = left(), right()
        if a is None or b is None:
            return False
        try:
            return bool(fn(a, b))
        except TypeError:  # "long" < 3: false, not a crash mid-tick
            return False

    return ordered


def _compare_to_literal(op: str, left: Getter, value: Any) -> Getter | None:
    """The common ``key OP literal`` with the literal folded in (one call less per tick)."""
    if value is None:
        return None  # explicit null tests: the general path
    if op == "==":
        return lambda: (a := left()) is not None and a == value
    if op == "!=":
        return lambda: (a := left()) is not None and a != value
    if op in ("in", "not in") and isinstance(value, tuple):
        if op == "in":
            return lambda: (a := left()) is not None and a in value
        return lambda: (a := left()) is not None and a not in value
    return None


@dataclass(frozen=True)
class Expression:
    """A parsed expression: its source, the names it reads (with offsets) and its AST."""

    source: str
    names: Mapping[str, int]
    ast: AstNode

    def compile(self, lookup: Callable[[str], Getter]) -> Callable[[], bool]:
        """Closure returning the expression's truth value.

        Args:
            lookup: gives, for each name in :attr:`names`, a zero-argument getter of its value.
        """
        getter = self._compile(self.ast, lookup)
        if self.ast[0] in ("cmp", "not", "and", "or"):
            return getter  # already a bool
        return lambda: bool(getter())

    def _compile(self, node: AstNode, lookup: Callable[[str], Getter]) -> Getter:
        kind = node[0]
        if kind == "lit":
            value = node[1]
            return lambda: value
        if kind == "name":
            return lookup(node[1])
        if kind == "not":
            inner = self._compile(node[1], lookup)
            return lambda: not inner()
        if kind in ("and", "or"):
            parts = [self._compile(child, lookup) for child in node[1:]]
            if len(parts) == 2:  # the common case, one call less per tick
                a, b = parts
                if kind == "and":
                    return lambda: bool(a()) and bool(b())
                return lambda: bool(a()) or bool(b())
            if kind == "and":
                return lambda: all(part() for part in parts)
            return lambda: any(part() for part in parts)
        _, op, left, right = node
        if right[0] == "lit" and left[0] != "lit":
            fast = _compare_to_literal(op, self._compile(left, lookup), right[1])
            if fast is not None:
                return fast
        null_literal = ("lit", None) in (left, right)
        return _compare(op, self._compile(left, lookup), self._compile(right, lookup), null_literal)


def parse(source: str) -> Expression:
    """Parse ``source``; raise :class:`ExprError` (with the column) when it is not valid."""
    if not isinstance(source, str):
        raise ExprError(f"an expression must be a string, got {type(source).__name__}", 0)
    return _parse(source)


@functools.lru_cache(maxsize=4096)
def _parse(source: str) -> Expression:
    """Parsing memoised: trees repeat their conditions; an Expression is immutable."""
    ast, names = parse_syntax(source)
    return Expression(source, types.MappingProxyType(dict(names)), ast)


def evaluate(source: str, values: Mapping[str, Any]) -> bool:
    """Parse and evaluate once against ``values`` (tests and tools; trees compile once)."""
    expression = parse(source)
    missing = [name for name in expression.names if name not in values]
    if missing:
        raise ExprError(f"unknown name {missing[0]!r}", expression.names[missing[0]])
    return expression.compile(lambda name: lambda: values[name])()
