"""Tree files (YAML) to py_trees trees, with every error located and explained.

``load_tree("fold_hoodie")`` finds the installed tree, checks it against the node kinds of
docs/trees.md, type-checks skill params and expressions, inlines subtrees and returns a
:class:`LoadedTree`; a file with problems raises one :class:`~tracer_bt.errors.TreeLoadError`
holding all of them (file:line:column, key path, expected, hint).
"""

from tracer_bt.loader.load import LoadedTree, TaskInfo, load_tree, validate_files
from tracer_bt.loader.resolve import find_tree, list_trees
from tracer_bt.loader.schema import NODE_KINDS
from tracer_bt.loader.skills import default_skills
from tracer_bt.loader.tree_file import OBJECTS

__all__ = [
    "NODE_KINDS",
    "OBJECTS",
    "LoadedTree",
    "TaskInfo",
    "default_skills",
    "find_tree",
    "list_trees",
    "load_tree",
    "validate_files",
]
