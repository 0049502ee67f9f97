"""TA-CoT behaviours: layers, gates, feedback, VLM questions and expression checks.

Every node here exposes ``tacot_state()`` for the renderer and the journal; :func:`annotate`
adds "dormant" for nodes under a rejected gate or never ticked.
"""

from tracer_bt.tacot.ask import Ask
from tracer_bt.tacot.check import Check
from tracer_bt.tacot.feedback import Feedback
from tracer_bt.tacot.gate import Gate
from tracer_bt.tacot.layer import LAYER_KINDS, LayerSelector, LayerSequence, make_layer
from tracer_bt.tacot.states import FeedbackOutcome, GateState, TickTracker, annotate

__all__ = [
    "LAYER_KINDS",
    "Ask",
    "Check",
    "Feedback",
    "FeedbackOutcome",
    "Gate",
    "GateState",
    "LayerSelector",
    "LayerSequence",
    "TickTracker",
    "annotate",
    "make_layer",
]
