"""The syntax of tree expressions: tokens, a recursive-descent parser, errors with columns.

Split from :mod:`tracer_bt.expr` (which compiles and evaluates) so that each file holds one
job. The grammar, loosest first::

    or_       := and_ ("or" and_)*         one n-ary ("or", a, b, c, ...) node
    and_      := not_ ("and" not_)*        one n-ary ("and", a, b, c, ...) node
    not_      := "not" not_ | comparison
    comparison:= primary (OP primary)?        OP: == != < <= > >= in, not in (never chained)
    primary   := number | string | true | false | null | [literal, ...] | name | "(" or_ ")"

The AST is nested tuples (``("cmp", "==", ("name", "sleeve"), ("lit", "long"))``). Every
error is an :class:`ExprError` with the 0-based column of the offending token and, where a
Python habit is the likely cause, a hint (``True`` -> ``true``, ``=`` -> ``==``).

Bounds (a tree file is untrusted input): parentheses, list brackets and ``not`` nest at most
:data:`MAX_DEPTH` deep, an integer literal has at most :data:`MAX_DIGITS` digits and a source at
most :data:`MAX_LENGTH` characters; past them an :class:`ExprError` names the column. ``and`` /
``or`` chains are flat (no recursion per term), so a 1000-term ``or`` parses and compiles.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from tracer_bt.errors import TracerError

__all__ = ["MAX_DEPTH", "MAX_DIGITS", "MAX_LENGTH", "AstNode", "ExprError", "parse_syntax"]

#: A node of the parsed expression: ``(kind, *operands)``, e.g. ``("cmp", "<", left, right)``.
AstNode = tuple[Any, ...]

#: Deepest nesting of ``(``, ``[`` and ``not`` (each level costs a few Python frames).
MAX_DEPTH = 32
#: Most digits of an integer literal (Python refuses int() of more than 4300).
MAX_DIGITS = 64
#: Longest expression source [characters].
MAX_LENGTH = 20_000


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
        if len(source) > MAX_LENGTH:
            raise ExprError(
                f"expression of {len(source)} characters; at most {MAX_LENGTH}",
                MAX_LENGTH,
                "split it into several checks",
            )
        self.tokens = _tokenize(source)
        self.i = 0
        self.depth = 0
        self.names: dict[str, int] = {}  # name -> offset of first use

    def enter(self, tok: _Tok) -> None:
        """One nesting level deeper (``(``, ``[``, ``not``), refused past :data:`MAX_DEPTH`."""
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ExprError(
                f"nested more than {MAX_DEPTH} levels deep", tok.offset, "flatten the expression"
            )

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

    def parse(self) -> AstNode:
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

    def or_(self) -> AstNode:
        return self._chain("or", self.and_)

    def and_(self) -> AstNode:
        return self._chain("and", self.not_)

    def _chain(self, word: str, operand: Callable[[], AstNode]) -> AstNode:
        """``operand (word operand)*`` as one flat ``(word, a, b, ...)`` node (or the operand)."""
        operands = [operand()]
        while self.peek(word, "name"):
            self.take()
            operands.append(operand())
        return operands[0] if len(operands) == 1 else (word, *operands)

    def not_(self) -> AstNode:
        if self.peek("not", "name"):
            self.enter(self.take())
            node = ("not", self.not_())
            self.depth -= 1
            return node
        return self.comparison()

    def comparison(self) -> AstNode:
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

    def primary(self) -> AstNode:
        tok = self.take()
        if tok.kind == "num":
            if "." in tok.text:
                return ("lit", float(tok.text))
            if len(tok.text) > MAX_DIGITS:
                raise ExprError(
                    f"an integer literal of {len(tok.text)} digits; at most {MAX_DIGITS}",
                    tok.offset,
                )
            return ("lit", int(tok.text))
        if tok.kind == "str":
            return ("lit", _unquote(tok.text))
        if tok.text == "-" and self.peek(kind="num"):
            value = self.primary()[1]
            return ("lit", -value)
        if tok.text == "(":
            self.enter(tok)
            node = self.or_()
            self.expect(")")
            self.depth -= 1
            return node
        if tok.text == "[":
            self.enter(tok)
            items: list[AstNode] = []
            while not self.peek("]"):
                items.append(self.primary())
                if items[-1][0] != "lit":
                    raise ExprError("list items must be literals", self.tokens[self.i - 1].offset)
                if not self.peek("]"):
                    self.expect(",")
            self.take()
            self.depth -= 1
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


def parse_syntax(source: str) -> tuple[AstNode, dict[str, int]]:
    """Parse ``source`` into its AST and the names it reads (name -> column of first use).

    Raises:
        ExprError: the source is not a valid expression (with the column and a hint).
    """
    parser = _Parser(source)
    ast = parser.parse()
    return ast, parser.names
