"""Expressions in tree files: parsed once at load, names resolved, compiled into a Check leaf.

A name is a blackboard key the file declares (read live at tick time), one of the file's
params (a constant) or a built-in constant (``multi_step``, ``single_step``); anything else is
a diagnostic pointing at the name's own column.
"""

from __future__ import annotations

from collections.abc import Iterator

from tracer_bt.blackboard import KeySpec, TypedBlackboard
from tracer_bt.errors import did_you_mean
from tracer_bt.expr import CONSTANTS, ExprError, Getter, parse
from tracer_bt.expr_syntax import AstNode
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.scope import Scope
from tracer_bt.loader.yamlpos import Mark
from tracer_bt.tacot import Check

__all__ = ["compile_check", "mark_at"]


def mark_at(mark: Mark, offset: int) -> Mark:
    """The mark of character ``offset`` inside a one-line scalar (past its opening quote)."""
    quote = 1 if mark.style in ("'", '"') else 0
    return Mark(mark.line, mark.column + quote + offset, mark.style, mark.raw)


def _quoted(source: str) -> str:
    """The expression as messages quote it: whole up to 120 characters (the column points in)."""
    return repr(source) if len(source) <= 120 else f"{source[:100]!r}... ({len(source)} characters)"


def _constant(value: object) -> Getter:
    return lambda: value


def _comparisons(node: AstNode) -> Iterator[AstNode]:
    """The comparison nodes of an AST, in source order."""
    if node[0] in ("and", "or", "not"):
        for child in node[1:]:
            yield from _comparisons(child)
    elif node[0] == "cmp":
        yield node


def _literal_problems(ast: AstNode, keys: dict[str, KeySpec]) -> list[tuple[str, str, str]]:
    """``(key, message, hint)`` for comparisons of a declared key with a literal it can never equal.

    ``sleeve == "lnog"`` against ``enum: [long, short]`` is silently false on every tick; it is
    caught here instead. Only ``==``, ``!=``, ``in`` and ``not in`` against literals are checked.
    """
    found: list[tuple[str, str, str]] = []
    for node in _comparisons(ast):
        _, op, left, right = node
        if left[0] == "lit" and right[0] == "name" and op in ("==", "!="):
            left, right = right, left
        if left[0] != "name" or right[0] != "lit" or left[1] not in keys:
            continue
        spec, value = keys[left[1]], right[1]
        if op in ("in", "not in"):
            options = value if isinstance(value, tuple) else ()
        elif op in ("==", "!="):
            options = (value,)
        else:
            continue
        for option in options:
            problem = spec.problem(option)
            if problem:
                hint = (
                    did_you_mean(option, map(str, spec.enum or ()))
                    if isinstance(option, str)
                    else ""
                )
                found.append(
                    (
                        left[1],
                        f"key {left[1]!r} can never equal {option!r}: {problem.split(' (')[0]}",
                        hint,
                    )
                )
    return found


def compile_check(
    source: str,
    mark: Mark,
    path: str,
    scope: Scope,
    board: TypedBlackboard,
    out: Collector,
    name: str | None = None,
) -> Check | None:
    """A :class:`~tracer_bt.tacot.Check` for ``source``, or ``None`` after reporting why."""
    try:
        expression = parse(source)
    except ExprError as exc:
        message = f"bad expression {_quoted(source)}: {exc.message}"
        out.error(mark_at(mark, exc.offset), path, message, exc.hint)
        return None
    getters = {}
    for ident, offset in expression.names.items():
        if ident in scope.keys:
            getters[ident] = board.getter(ident)
        elif ident in scope.params:
            getters[ident] = _constant(scope.params[ident])
        elif ident in CONSTANTS:
            getters[ident] = _constant(CONSTANTS[ident])
        else:
            known = [*scope.keys, *scope.params, *CONSTANTS]
            hint = did_you_mean(ident, known) or (
                f"declare it under 'blackboard:'; known names: {', '.join(known)}"
            )
            message = f"unknown name {ident!r} in expression {_quoted(source)}"
            out.error(mark_at(mark, offset), path, message, hint)
    if len(getters) != len(expression.names):
        return None
    problems = _literal_problems(expression.ast, dict(scope.keys))
    for key, message, hint in problems:
        where = mark_at(mark, expression.names[key])
        out.error(where, path, f"in {_quoted(source)}: {message}", hint)
    if problems:
        return None
    keys = {ident: getters[ident] for ident in expression.names if ident in scope.keys}
    return Check(name or source, source, expression.compile(getters.__getitem__), keys)
