"""What kind of node a behaviour is, looked up from its class, for drawing, export and the runner.

Every renderer (text, dot, live, BehaviorTree.CPP XML), the journal header and the runner's
"why did the run fail" ask :func:`kind_of`. tracer-bt's own behaviours say what they are with a
class attribute, ``node_kind`` (a :class:`~tracer_bt.skill.Skill` is ``skill``, a TA-CoT gate is
``gate``...), so a subclass inherits its kind and a renamed class keeps it; py_trees' own
composites and decorators are known by their base class. Nothing matches class names.
"""

from __future__ import annotations

from enum import StrEnum

import py_trees

__all__ = ["NodeKind", "kind_of"]


class NodeKind(StrEnum):
    """The kinds of node a tree has; the value is what the journal header stores."""

    SEQUENCE = "sequence"
    SELECTOR = "selector"
    PARALLEL = "parallel"
    DECORATOR = "decorator"
    #: A TA-CoT layer (a labelled sequence or selector).
    LAYER = "layer"
    #: A TA-CoT gate: a condition, then a branch.
    GATE = "gate"
    #: A TA-CoT feedback loop: verify, act, verify.
    FEEDBACK = "feedback"
    #: A registered skill (``tracer_bt.skill.Skill``).
    SKILL = "skill"
    #: A question to the VLM (``ask``).
    ASK = "ask"
    #: An expression over blackboard keys (``check``).
    CHECK = "check"
    #: Any other leaf.
    LEAF = "leaf"


#: py_trees' classes, which cannot carry tracer-bt's attribute, in the order they are tried.
_PY_TREES_BASES: tuple[tuple[type, NodeKind], ...] = (
    (py_trees.composites.Sequence, NodeKind.SEQUENCE),
    (py_trees.composites.Selector, NodeKind.SELECTOR),
    (py_trees.composites.Parallel, NodeKind.PARALLEL),
    (py_trees.decorators.Decorator, NodeKind.DECORATOR),
)


def kind_of(node: py_trees.behaviour.Behaviour) -> NodeKind:
    """The node's kind: its class's ``node_kind``, else its py_trees base, else ``leaf``."""
    kind = getattr(type(node), "node_kind", None)
    if isinstance(kind, NodeKind):
        return kind
    for base, base_kind in _PY_TREES_BASES:
        if isinstance(node, base):
            return base_kind
    return NodeKind.LEAF
