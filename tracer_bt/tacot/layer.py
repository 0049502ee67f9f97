"""TA-CoT layers: a labelled sequence or selector (type, structure, attribute, finalization).

A layer adds no control flow of its own; it names a stage of the chain of thought so that the
rendered tree and the journal read like the paper (Type layer -> Structure -> Attribute ->
Finalization).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import py_trees

from tracer_bt.node_kinds import NodeKind

__all__ = ["LAYER_KINDS", "Layer", "LayerSelector", "LayerSequence", "make_layer"]

#: The four layers of the paper, in their order.
LAYER_KINDS: tuple[str, ...] = ("type", "structure", "attribute", "finalization")


class Layer:
    """Mixin: the layer's kind, shown as its TA-CoT state.

    ``composite`` says which py_trees composite the layer is (``sequence`` | ``selector``).
    """

    node_kind: ClassVar[NodeKind] = NodeKind.LAYER
    composite: ClassVar[str] = ""
    layer_kind: str = ""

    def tacot_state(self) -> str | None:
        return self.layer_kind


class LayerSequence(Layer, py_trees.composites.Sequence):
    """A layer whose children all must succeed, in order."""

    composite = "sequence"


class LayerSelector(Layer, py_trees.composites.Selector):
    """A layer that tries its children (typically gates) until one succeeds."""

    composite = "selector"


def make_layer(
    name: str,
    kind: str,
    children: Sequence[py_trees.behaviour.Behaviour],
    *,
    composite: str = "sequence",
    memory: bool = True,
) -> LayerSequence | LayerSelector:
    """Build a layer.

    Raises:
        ValueError: ``kind`` is not one of :data:`LAYER_KINDS` or ``composite`` is neither
            ``"sequence"`` nor ``"selector"`` (the loader reports these with positions first).
    """
    if kind not in LAYER_KINDS:
        raise ValueError(f"layer kind {kind!r} is not one of {list(LAYER_KINDS)}")
    classes: dict[str, type[LayerSequence | LayerSelector]] = {
        cls.composite: cls for cls in (LayerSequence, LayerSelector)
    }
    if composite not in classes:
        raise ValueError(f"layer composite {composite!r} is not one of {sorted(classes)}")
    layer = classes[composite](name=name, memory=memory, children=list(children))
    layer.layer_kind = kind
    return layer
