"""How big a tree load may get: a tree file is untrusted input and must load in bounded time.

Without bounds a 1 KB YAML alias bomb expands to gigabytes, 25 files that each include the next
twice build 2**25 subtrees, and a deep tree exhausts Python's recursion limit. Every limit below
ends the load with one located diagnostic naming the limit; the shipped trees use a small part
of each (``tacot.yaml``: 20 KB, about 2 000 YAML values, 115 nodes, 12 levels, 1 include).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the collector's module imports the YAML types, which import these limits
    from tracer_bt.loader.diagnostics import Collector
    from tracer_bt.loader.yamlpos import Mark

__all__ = [
    "BuildBudget",
    "MAX_ALIAS_VALUES",
    "MAX_FILE_BYTES",
    "MAX_INCLUDES",
    "MAX_INCLUDE_DEPTH",
    "MAX_INT_DIGITS",
    "MAX_TREE_DEPTH",
    "MAX_TREE_NODES",
    "MAX_YAML_DEPTH",
    "MAX_YAML_VALUES",
]

#: Largest tree file [bytes], checked before it is read.
MAX_FILE_BYTES = 1_000_000
#: Most YAML values (scalars and collections) of one file, aliases counted as expanded.
MAX_YAML_VALUES = 100_000
#: Most values that aliases (``*name``) of one file may copy in all.
MAX_ALIAS_VALUES = 10_000
#: Deepest nesting of YAML collections in one file (aliases counted as expanded).
MAX_YAML_DEPTH = 256
#: Most digits of an integer scalar (Python refuses to convert more than 4300).
MAX_INT_DIGITS = 64
#: Most subtree uses (``subtree:`` nodes built) in one load, over all files.
MAX_INCLUDES = 1_000
#: Deepest chain of subtrees including subtrees.
MAX_INCLUDE_DEPTH = 32
#: Most nodes (behaviours) one load builds.
MAX_TREE_NODES = 10_000
#: Deepest nesting of nodes, subtrees inlined (each level costs Python frames when built,
#: ticked and drawn).
MAX_TREE_DEPTH = 64


class BuildBudget:
    """The node and subtree bounds of one load; the first bound passed stops the build.

    Args:
        out: where the one diagnostic goes.
    """

    def __init__(self, out: Collector):
        self.out = out
        self.depth = 0  # nodes open right now (subtrees inlined)
        self.nodes = 0
        self.includes = 0
        self.stopped = False

    def enter(self, mark: Mark | None, path: str) -> bool:
        """Whether one more node (nested in the open ones) may be built; then :meth:`leave`."""
        if self.stopped:
            return False
        self.nodes += 1
        if self.depth >= MAX_TREE_DEPTH:
            return self._stop(mark, path, f"nodes nested more than {MAX_TREE_DEPTH} levels deep")
        if self.nodes > MAX_TREE_NODES:
            return self._stop(mark, path, f"more than {MAX_TREE_NODES} nodes in one tree")
        self.depth += 1
        return True

    def leave(self) -> None:
        """The node opened by the last successful :meth:`enter` is built."""
        self.depth -= 1

    def include(self, chain: int, mark: Mark | None, path: str) -> bool:
        """Whether one more subtree may be included below ``chain`` files including it."""
        if self.stopped:
            return False
        self.includes += 1
        if chain >= MAX_INCLUDE_DEPTH:
            return self._stop(mark, path, f"subtrees nested more than {MAX_INCLUDE_DEPTH} deep")
        if self.includes > MAX_INCLUDES:
            return self._stop(mark, path, f"more than {MAX_INCLUDES} subtree uses in one load")
        return True

    def _stop(self, mark: Mark | None, path: str, message: str) -> bool:
        self.out.error(mark, path, message, "split the tree into smaller ones")
        self.stopped = True
        return False
