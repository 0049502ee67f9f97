"""The ``check`` leaf: a compiled expression over blackboard keys, SUCCESS when it holds.

Checks sit on every path of a TA-CoT tree (gate conditions, feedback targets), so the leaf does
nothing per tick but call one closure built at load time (tracer_bt.expr).
"""

from __future__ import annotations

from collections.abc import Callable

import py_trees

__all__ = ["Check"]

_SUCCESS = py_trees.common.Status.SUCCESS
_FAILURE = py_trees.common.Status.FAILURE


class Check(py_trees.behaviour.Behaviour):
    """SUCCESS when ``predicate()`` is true, else FAILURE; never RUNNING."""

    def __init__(self, name: str, source: str, predicate: Callable[[], bool]):
        super().__init__(name=name)
        self.source = source  # the expression text, for display and the journal
        self.predicate = predicate

    def update(self) -> py_trees.common.Status:
        return _SUCCESS if self.predicate() else _FAILURE
