"""Expressions in tree files: parsed once at load, names resolved, compiled into a Check leaf.

A name is a blackboard key the file declares (read live at tick time), one of the file's
params (a constant) or a built-in constant (``multi_step``, ``single_step``); anything else is
a diagnostic pointing at the name's own column.
"""

from __future__ import annotations

from tracer_bt.blackboard import TypedBlackboard
from tracer_bt.errors import did_you_mean
from tracer_bt.expr import CONSTANTS, ExprError, parse
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.scope import Scope
from tracer_bt.loader.yamlpos import Mark
from tracer_bt.tacot import Check

__all__ = ["compile_check", "mark_at"]


def mark_at(mark: Mark, offset: int) -> Mark:
    """The mark of character ``offset`` inside a one-line scalar (past its opening quote)."""
    quote = 1 if mark.style in ("'", '"') else 0
    return Mark(mark.line, mark.column + quote + offset, mark.style, mark.raw)


def _constant(value: object):
    return lambda: value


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
        message = f"bad expression {source!r}: {exc.message}"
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
            message = f"unknown name {ident!r} in expression {source!r}"
            out.error(mark_at(mark, offset), path, message, hint)
    if len(getters) != len(expression.names):
        return None
    return Check(name or source, source, expression.compile(getters.__getitem__))
