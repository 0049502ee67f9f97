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
import re
import types
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from tracer_bt.errors import TracerError

__all__ = ["CONSTANTS", "MULTI_STEP", "SINGLE_STEP", "ExprError", "Expression", "evaluate", "parse"]

#: AGDDO15 objects folded through all four TA-CoT layers (design.md, facts.md).
MULTI_STEP: tuple[str, ...] = (
    "cloth_hat", "long_T-shirt", "short_T-shirt", "cloth_sleeveless",
    "dress", "pants", "shorts", "towel",
)  # fmt: skip
#: AGDDO15 objects handled by one affordance primitive at the type layer.
SINGLE_STEP: tuple[str, ...] = ("bag", "curtains", "hat", "mask", "socks", "tie", "tissue")
#: Names every expression may read besides blackboard keys and tree params.
CONSTANTS: Mapping[str, tuple[str, ...]] = {"multi_step": MULTI_STEP, "single_step": SINGLE_STEP}

Getter = Callable[[], Any]


class ExprError(TracerError):
    """An expression that does not parse; ``offset`` is the 0-based column in its source."""

    def __init__(self, message: str, offset: int, hint: str = ""):
        super().__init__(message)
        self.message = message
        self.offset = offset
        self.hint = hint


_TOKEN = re.compile(
    r"""\s*(?:
    (?P<num>\d+\.\d*|\.\d+|\d+)
  | (?P<str>"(?:[^"\\]|\\.)*"|'(?:[^'\\]|\\.)*')
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>==|!=|<=|>=|<|>|\(|\)|\[|\]|,|-)
  | (?P<bad>\S)
)""",
    re.VERBOSE,
)
_KEYWORDS = {"and", "or", "not", "in", "true", "false", "null"}
_LITERALS = {"true": True, "false": False, "null": None}
_WRONG_WORDS = {"True": "true", "False": "false", "None": "null", "is": "==", "nil": "null"}
_WRONG_OPS = {"=": "==", "&": "and", "|": "or", "!": "not", ".": "", "{": "[", "}": "]"}
_COMPARE = ("==", "!=", "<", "<=", ">", ">=", "in", "not in")


@dataclass(frozen=True)
class _Tok:
    kind: str  # num | str | name | op | end
    text: str
    offset: int


def _tokenize(source: str) -> list[_Tok]:
    tokens: list[_Tok] = []
    pos = 0
    while pos < len(source):
        match = _TOKEN.match(source, pos)
        if match is None or match.lastgroup is None:  # only trailing whitespace left
            break
        kind, text, start = (
            match.lastgroup,
            match.group(match.lastgroup),
            match.start(match.lastgroup),
        )
        if kind == "bad":
            if text == ".":
                raise ExprError("attribute access ('.') is not allowed", start)
            if text in "\"'":
                raise ExprError("unterminated string", start, "close it with " + text)
            wanted = _WRONG_OPS.get(text, "")
            raise ExprError(
                f"unexpected character {text!r}",
                start,
                f"did you mean '{wanted}'?" if wanted else "",
            )
        if kind == "name" and text.startswith("__"):
            raise ExprError(f"names starting with '__' are not allowed: {text!r}", start)
        tokens.append(_Tok(kind, text, start))
        pos = match.end()
    tokens.append(_Tok("end", "", len(source)))
    return tokens


class _Parser:
    """Recursive descent: or > and > not > comparison > primary. The AST is nested tuples."""

    def __init__(self, source: str):
        self.tokens = _tokenize(source)
        self.i = 0
        self.names: dict[str, int] = {}  # name -> offset of first use

    def peek(self, text: str | None = None, kind: str | None = None) -> bool:
        tok = self.tokens[self.i]
        return (text is None or tok.text == text) and (kind is None or tok.kind == kind)

    def take(self) -> _Tok:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def expect(self, text: str) -> None:
        tok = self.take()
        if tok.text != text:
            raise ExprError(
                f"expected {text!r}, found {tok.text or 'end of expression'!r}", tok.offset
            )

    def parse(self) -> tuple:
        if self.peek(kind="end"):
            raise ExprError("empty expression", 0)
        node = self.or_()
        tok = self.tokens[self.i]
        if tok.kind != "end":
            raise ExprError(
                f"unexpected {tok.text!r} after a complete expression",
                tok.offset,
                "join conditions with 'and' / 'or'",
            )
        return node

    def or_(self) -> tuple:
        node = self.and_()
        while self.peek("or", "name"):
            self.take()
            node = ("or", node, self.and_())
        return node

    def and_(self) -> tuple:
        node = self.not_()
        while self.peek("and", "name"):
            self.take()
            node = ("and", node, self.not_())
        return node

    def not_(self) -> tuple:
        if self.peek("not", "name"):
            self.take()
            return ("not", self.not_())
        return self.comparison()

    def comparison(self) -> tuple:
        left = self.primary()
        op = self.compare_op()
        if op is None:
            return left
        node = ("cmp", op, left, self.primary())
        tok = self.tokens[self.i]
        if self.compare_op() is not None:
            raise ExprError(
                "chained comparisons are not supported", tok.offset, "write 'a < b and b < c'"
            )
        return node

    def compare_op(self) -> str | None:
        tok = self.tokens[self.i]
        if tok.kind == "op" and tok.text in _COMPARE:
            self.i += 1
            return tok.text
        if tok.kind == "name" and tok.text == "in":
            self.i += 1
            return "in"
        if tok.kind == "name" and tok.text == "not" and self.tokens[self.i + 1].text == "in":
            self.i += 2
            return "not in"
        return None

    def primary(self) -> tuple:
        tok = self.take()
        if tok.kind == "num":
            return ("lit", float(tok.text) if "." in tok.text else int(tok.text))
        if tok.kind == "str":
            return ("lit", _unquote(tok.text))
        if tok.text == "-" and self.peek(kind="num"):
            value = self.primary()[1]
            return ("lit", -value)
        if tok.text == "(":
            node = self.or_()
            self.expect(")")
            return node
        if tok.text == "[":
            items: list[tuple] = []
            while not self.peek("]"):
                items.append(self.primary())
                if items[-1][0] != "lit":
                    raise ExprError("list items must be literals", self.tokens[self.i - 1].offset)
                if not self.peek("]"):
                    self.expect(",")
            self.take()
            return ("lit", tuple(item[1] for item in items))
        if tok.kind == "name" and tok.text in _LITERALS:
            return ("lit", _LITERALS[tok.text])
        if tok.kind == "name" and tok.text not in _KEYWORDS:
            if self.peek("("):
                raise ExprError(f"function calls are not allowed: {tok.text}(...)", tok.offset)
            if tok.text in _WRONG_WORDS:
                raise ExprError(
                    f"unknown word {tok.text!r}",
                    tok.offset,
                    f"did you mean '{_WRONG_WORDS[tok.text]}'?",
                )
            self.names.setdefault(tok.text, tok.offset)
            return ("name", tok.text)
        found = tok.text or "end of expression"
        raise ExprError(f"expected a value (literal, name or '('), found {found!r}", tok.offset)


def _unquote(text: str) -> str:
    return re.sub(r"\\(.)", r"\1", text[1:-1])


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
    ast: tuple

    def compile(self, lookup: Callable[[str], Getter]) -> Callable[[], bool]:
        """Closure returning the expression's truth value.

        Args:
            lookup: gives, for each name in :attr:`names`, a zero-argument getter of its value.
        """
        getter = self._compile(self.ast, lookup)
        if self.ast[0] in ("cmp", "not", "and", "or"):
            return getter  # already a bool
        return lambda: bool(getter())

    def _compile(self, node: tuple, lookup: Callable[[str], Getter]) -> Getter:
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
            a, b = self._compile(node[1], lookup), self._compile(node[2], lookup)
            if kind == "and":
                return lambda: bool(a()) and bool(b())
            return lambda: bool(a()) or bool(b())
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
    parser = _Parser(source)
    ast = parser.parse()
    return Expression(source, types.MappingProxyType(dict(parser.names)), ast)


def evaluate(source: str, values: Mapping[str, Any]) -> bool:
    """Parse and evaluate once against ``values`` (tests and tools; trees compile once)."""
    expression = parse(source)
    missing = [name for name in expression.names if name not in values]
    if missing:
        raise ExprError(f"unknown name {missing[0]!r}", expression.names[missing[0]])
    return expression.compile(lambda name: lambda: values[name])()
