"""Rendering: text with TA-CoT labels, dot/svg, BehaviorTree.CPP v4 XML (parsed back), live."""

import io
import shutil
import xml.etree.ElementTree as ET

import py_trees
import pydot
import pytest
from py_trees.parsers.behaviour_tree_xml import parse_behaviour_tree_xml
from py_trees.ports import PortInformation, PortsMixin

from tracer_bt.context import RunContext
from tracer_bt.providers import RunOptions
from tracer_bt.render import LiveDisplay, RenderError, render, render_text, to_btcpp_xml, view_of
from tracer_bt.render.model import TreeView, structure
from tracer_bt.runner import Runner
from tracer_bt.tacot import Check, Feedback, Gate, make_layer
from tracer_bt.testing import ScriptedSkill
from tracer_bt.watch import TickChanges

Status = py_trees.common.Status


def skill(name, ticks=1):
    return ScriptedSkill(name, ScriptedSkill.Params(ticks=ticks))


def small_tree():
    """type layer: a rejected gate and an accepted one; attribute layer: a feedback loop."""
    answers = iter([False, True])
    hood = Gate("hood?", Check("has hood", "hood == 'yes'", lambda: False), skill("grasp_hat"))
    towel = Gate(
        "towel?", Check("towel", "category == 'towel'", lambda: True), skill("flatten", ticks=2)
    )
    structure_layer = make_layer("Structure", "structure", [hood, towel], composite="selector")
    fold = Feedback(
        "fold",
        Check("folded?", "folded", lambda: next(answers)),
        skill("fold once"),
        max_attempts=3,
    )
    attribute = make_layer("Attribute", "attribute", [fold])
    return py_trees.composites.Sequence(
        "TA-CoT", memory=True, children=[structure_layer, attribute]
    )


def run_to_end(root):
    runner = Runner(root, RunContext(), RunOptions())
    result = runner.run()
    return result, runner.watch.view()


def test_ascii_tree_after_a_run_shows_gate_states_layers_and_attempts():
    result, view = run_to_end(small_tree())
    assert result.outcome == "success"
    assert render_text(view) == "\n".join(
        [
            "[o] TA-CoT (sequence)",
            " |- [o] Structure <structure layer>",
            " |   |- [ ] hood? [reject]",
            " |   |   |- [ ] has hood (hood == 'yes')",
            " |   |   `- [ ] grasp_hat (skill scripted) [dormant]",
            " |   `- [o] towel? [accept]",
            " |       |- [o] towel (category == 'towel')",
            " |       `- [o] flatten (skill scripted)",
            " `- [o] Attribute <attribute layer>",
            "     `- [o] fold [feedback 1/3]",
            "         |- [o] folded? (folded)",
            "         `- [o] fold once (skill scripted)",
        ]
    )


def test_running_leaf_is_marked_with_its_progress_in_unicode():
    root = small_tree()
    py_trees.trees.setup(root, context=RunContext())
    root.tick_once()
    text = render_text(view_of(root), style="unicode")
    assert "│   └── ● towel? [accept]" in text
    assert "    └── ● flatten (skill scripted)  ◀ running: 1 tick(s) left" in text
    assert "○ Attribute [dormant]" in text  # not reached yet
    with pytest.raises(ValueError, match="unknown text style"):
        render_text(view_of(root), style="html")


def test_static_show_labels_layers_and_feedback_bounds_not_dormant():
    text = render(small_tree(), "ascii")
    assert "dormant" not in text
    assert " `- [ ] Attribute <attribute layer>" in text
    assert "fold [max 3]" in text


def test_paths_are_unique_even_with_duplicate_sibling_names():
    root = py_trees.composites.Sequence(
        "r", memory=True, children=[skill("a"), skill("a"), skill("b")]
    )
    nodes, paths = structure(root)
    assert [n.path for n in nodes] == ["r", "r/a", "r/a#2", "r/b"]
    assert len(set(paths.values())) == 4


def test_dot_graph_parses_and_carries_status_and_labels():
    _, view = run_to_end(small_tree())
    text = render(small_tree(), "dot")
    assert pydot.graph_from_dot_data(text)  # the static graph is valid dot
    from tracer_bt.render import dot_graph

    graph = pydot.graph_from_dot_data(dot_graph(view, "t").to_string())[0]
    labels = {n.get_name(): n.get("label") for n in graph.get_nodes() if n.get("label")}
    fills = {n.get("label"): n.get("fillcolor") for n in graph.get_nodes() if n.get("label")}
    assert any("[reject]" in v for v in labels.values())
    assert any("[feedback 1/3]" in v for v in labels.values())
    assert '"#7bc67b"' in fills.values()  # SUCCESS green
    edges = {(e.get_source(), e.get_destination()) for e in graph.get_edges()}
    assert len(edges) == len(view.nodes) - 1


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz's dot is not installed")
def test_svg_is_drawn_by_graphviz():
    svg_text = render(small_tree(), "svg")
    root = ET.fromstring(svg_text[svg_text.index("<svg") :])
    assert root.tag.endswith("svg")
    assert "fold once" in svg_text


def test_svg_without_graphviz_says_what_to_install(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(RenderError, match="apt-get install graphviz"):
        render(small_tree(), "svg")


def test_btcpp_xml_has_the_v4_structure_and_a_nodes_model():
    doc = ET.fromstring(to_btcpp_xml(small_tree(), "fold"))
    assert doc.tag == "root" and doc.get("BTCPP_format") == "4"
    assert doc.get("main_tree_to_execute") == "fold"
    (tree,) = doc.findall("BehaviorTree")
    assert tree.get("ID") == "fold"
    top = tree[0]
    assert top.tag == "Sequence" and top.get("name") == "TA-CoT"
    layer = top[0]
    assert layer.tag == "LayerSelector" and layer.get("kind") == "structure"
    gate = layer[0]
    assert gate.tag == "Gate" and [c.tag for c in gate] == ["Check", "scripted"]
    assert gate[0].get("expr") == "hood == 'yes'"
    assert gate[1].get("ticks") == "1"
    assert top[1][0].tag == "Feedback" and top[1][0].get("max_attempts") == "3"
    model = doc.find("TreeNodesModel")
    declared = {el.get("ID"): el.tag for el in model}
    assert declared == {
        "Check": "Condition",
        "Feedback": "Control",
        "Gate": "Control",
        "LayerSelector": "Control",
        "LayerSequence": "Control",
        "scripted": "Action",
    }
    ports = {p.get("name"): p.get("default") for p in model.find("Action[@ID='scripted']")}
    assert ports == {"ticks": "1", "outcome": "success", "reason": "scripted failure"}
    # each port carries its Params docstring entry as text: what Groot2 shows as its description
    described = {p.get("name"): p.text for p in model.find("Action[@ID='scripted']")}
    assert described["ticks"] == "ticks from start to the outcome (1: done on the first tick)."
    assert model.find("Condition[@ID='Check']/input_port[@name='expr']").text == (
        "expression over blackboard keys (docs/trees.md)"
    )


def test_memoryless_composites_map_to_reactive_btcpp_nodes():
    root = py_trees.composites.Selector(
        "s",
        memory=False,
        children=[
            py_trees.composites.Sequence("q", memory=False, children=[skill("a")]),
            py_trees.decorators.Retry("r", skill("b"), num_failures=4),
            py_trees.decorators.Timeout("t", skill("c"), duration=2.5),
        ],
    )
    doc = ET.fromstring(to_btcpp_xml(root))
    top = doc.find("BehaviorTree")[0]
    assert top.tag == "ReactiveFallback"
    assert [c.tag for c in top] == ["ReactiveSequence", "RetryUntilSuccessful", "Timeout"]
    assert top[1].get("num_attempts") == "4" and top[2].get("msec") == "2500"


def _placeholder_registry(xml_text):
    """PortsMixin classes for every node the document declares (what a Groot2 user would bind)."""
    doc = ET.fromstring(xml_text)
    registry = {}
    for el in doc.find("TreeNodesModel"):
        inputs = {
            p.get("name"): PortInformation(data_type=str) for p in el if p.tag == "input_port"
        }
        outputs = {
            p.get("name"): PortInformation(data_type=str) for p in el if p.tag == "output_port"
        }
        base = py_trees.composites.Sequence if el.tag == "Control" else py_trees.behaviour.Behaviour
        attrs = {"INPUT_PORTS": inputs, "OUTPUT_PORTS": outputs}
        if base is py_trees.composites.Sequence:

            def init(self, name, children=None, behaviour_class_name=None, **kw):
                PortsMixin.__init__(
                    self,
                    name=name,
                    memory=True,
                    children=children,
                    behaviour_class_name=behaviour_class_name,
                )

            attrs["__init__"] = init
        else:
            attrs["update"] = lambda self: Status.SUCCESS
        registry[el.get("ID")] = type(el.get("ID"), (PortsMixin, base), attrs, register=False)
    return registry


def test_xml_parses_back_with_py_trees_btcpp_parser(tmp_path):
    root = small_tree()
    text = to_btcpp_xml(root, "fold")
    path = tmp_path / "fold.xml"
    path.write_text(text)
    parsed = parse_behaviour_tree_xml(str(path), node_registry=_placeholder_registry(text))
    original = [(type(n).__name__, len(n.children)) for n in root.iterate()]
    again = [(type(n).__name__, len(n.children)) for n in parsed.iterate()]
    names = {"ScriptedSkill": "scripted"}  # a skill's XML ID is its registered name
    assert again == [(names.get(c, c), k) for c, k in original]
    assert [n.name.split(".")[-1] for n in parsed.iterate()] == [n.name for n in root.iterate()]


def test_live_display_redraws_only_on_change_on_a_tty_and_logs_lines_otherwise():
    _, view = run_to_end(small_tree())
    tty = io.StringIO()
    live = LiveDisplay(tty, tty=True, min_interval_s=3600)
    status_change = TickChanges(
        status=[{"type": "status", "node": "TA-CoT", "old": "RUNNING", "new": "SUCCESS"}]
    )
    live.update(view, status_change, 0, 0.0)
    live.update(view, TickChanges(), 1, 0.02)  # nothing changed: no redraw
    live.update(view, TickChanges(messages_changed=True), 2, 0.04)  # progress only, too soon
    assert live.draws == 1 and tty.getvalue().count("\x1b[H") == 1
    titled = io.StringIO()
    LiveDisplay(titled, tty=True, title="fold_towel").update(view, status_change, 3, 0.06)
    assert titled.getvalue().startswith("\x1b[H\x1b[2Jfold_towel  tick 3  t=0.06s\x1b[K\n")
    lines = io.StringIO()
    log = LiveDisplay(lines, tty=False)
    log.update(view, status_change, 5, 0.1)
    log.update(view, TickChanges(messages_changed=True), 6, 0.12)
    assert lines.getvalue() == "t=   0.10s  TA-CoT: RUNNING -> SUCCESS\n"
    # a CI log gets the decisions, not a dormant line for every node of a 100-node tree
    gate = "TA-CoT/Structure/hood?"
    log.update(
        TreeView(view.nodes, view.status, view.labels, {gate: "reject"}),
        TickChanges(
            status=[{"node": gate, "type": "status", "old": "INVALID", "new": "FAILURE",
                     "label": "reject"}],
            labels=[{"node": gate, "type": "label", "old": "dormant", "new": "reject"},
                    {"node": "TA-CoT/Attribute", "type": "label", "old": "", "new": "dormant"},
                    {"node": "TA-CoT/Attribute", "type": "label", "old": "", "new": "halted"}],
        ),
        7,
        0.14,
    )  # fmt: skip
    assert lines.getvalue().splitlines()[1:] == [
        "t=   0.14s  TA-CoT/Structure/hood?: INVALID -> FAILURE [reject]",  # not "-- reject" too
        "t=   0.14s  TA-CoT/Attribute: label - -> halted",
    ]


def test_a_tree_taller_than_the_terminal_is_cut_around_the_running_leaf():
    """fold_hoodie has over 100 nodes: a frame taller than the terminal would scroll."""
    leaves = [skill(f"step {i:02d}", ticks=2) for i in range(40)]
    root = py_trees.composites.Sequence("long", memory=True, children=leaves)
    screen = io.StringIO()
    frames = []

    def draw(watch, changes, tick, time_s):
        live.update(watch.view(), changes, tick, time_s)
        frames.append(screen.getvalue().rpartition("\x1b[H")[2])

    live = LiveDisplay(screen, tty=True, size=(50, 12))
    Runner(root, RunContext(), RunOptions(), display=draw).run()
    assert len(frames) == 41  # step k runs on ticks k and k + 1; the next starts as it ends
    for tick, frame in enumerate(frames[:40]):
        lines = frame.removeprefix("\x1b[2J").removesuffix("\x1b[J").split("\x1b[K\n")
        assert lines.pop() == ""
        assert len(lines) == 11  # 12 rows less one, so the last newline does not scroll
        assert all(len(line) <= 49 for line in lines)  # cut to the width: nothing wraps
        running = [line for line in lines if "<<< running" in line]
        assert len(running) == 1 and f"step {tick:02d}" in running[0]
        assert lines[0] == f"tick {tick}  t={tick * 0.02:.2f}s"  # the header always shows
        # 41 tree lines (root, 40 steps): 9 shown, from a third above the running line
        start = max(0, min(1 + tick - 3, 41 - 9))
        assert lines[-1] == f"... {start} lines above, {41 - start - 9} below"


def test_treeview_round_trips_through_the_journal_form():
    nodes, _ = structure(small_tree())
    from tracer_bt.render.model import NodeInfo

    again = tuple(NodeInfo.from_dict(n.to_dict()) for n in nodes)
    assert again == nodes
    assert render_text(TreeView(again)) == render_text(TreeView(nodes))


class ClosedPipe(io.StringIO):
    """A reader that went away after the first line (`tracer-bt run ... | head -1`)."""

    def write(self, text):
        if self.getvalue():
            raise BrokenPipeError(32, "Broken pipe")
        return super().write(text)


def test_a_closed_pipe_silences_the_display_but_not_the_run():
    pipe = ClosedPipe()
    live = LiveDisplay(pipe, tty=False)
    runner = Runner(
        small_tree(),
        RunContext(),
        RunOptions(),
        display=lambda w, c, t, s: live.update(w.view(), c, t, s),
    )
    result = runner.run()
    live.final(runner.watch.view())
    assert result.outcome == "success" and live.closed
    assert pipe.getvalue().count("\n") == 1
