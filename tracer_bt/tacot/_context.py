"""Receiving the run context through py_trees' ``setup(context=...)`` (as skills do)."""

from __future__ import annotations

from typing import Any

from tracer_bt.context import RunContext

__all__ = ["ContextMixin"]


_NO_CONTEXT = RunContext()  # shared until setup; never written to (a fresh one per node costs)


class ContextMixin:
    """Gives a behaviour ``self.context`` (an empty :class:`RunContext` until setup)."""

    context: RunContext = _NO_CONTEXT

    def setup(self, **kwargs: Any) -> None:
        context = kwargs.get("context")
        if context is not None:
            self.context = context
