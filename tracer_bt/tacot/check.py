"""The ``check`` leaf: a compiled expression over blackboard keys, SUCCESS when it holds.

Checks sit on every path of a TA-CoT tree (gate conditions, feedback targets), so the leaf does
nothing per tick but call one closure built at load time (tracer_bt.expr).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, ClassVar

import py_trees

from tracer_bt.node_kinds import NodeKind

__all__ = ["Check"]

_SUCCESS = py_trees.common.Status.SUCCESS
_FAILURE = py_trees.common.Status.FAILURE


class Check(py_trees.behaviour.Behaviour):
    """SUCCESS when ``predicate()`` is true, else FAILURE; never RUNNING.

    Args:
        name: the node's name.
        source: the expression text (display, journal).
        predicate: the compiled expression.
        keys: getters of the blackboard keys the expression reads, so that a failure can say
            what the values were (``sleeve == "long" is false: sleeve = 'short'``); read only
            when someone asks for :attr:`reason`, never on the tick.
    """

    node_kind: ClassVar[NodeKind] = NodeKind.CHECK

    def __init__(
        self,
        name: str,
        source: str,
        predicate: Callable[[], bool],
        keys: Mapping[str, Callable[[], Any]] | None = None,
    ):
        super().__init__(name=name)
        self.source = source  # the expression text, for display and the journal
        self.predicate = predicate
        self.keys = dict(keys or {})

    def update(self) -> py_trees.common.Status:
        return _SUCCESS if self.predicate() else _FAILURE

    @property
    def reason(self) -> str:
        """Why the check failed, with the values it read ("" unless it failed)."""
        if self.status != _FAILURE:
            return ""
        values = ", ".join(f"{key} = {getter()!r}" for key, getter in self.keys.items())
        return f"{self.source} is false" + (f": {values}" if values else "")
