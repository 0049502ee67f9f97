"""Property test: any tree built from the node kinds loads into the matching py_trees structure."""

import py_trees
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tracer_bt.loader import load_tree
from tracer_bt.tacot import Check, Feedback, Gate, LayerSelector, LayerSequence

EXPRESSIONS = st.sampled_from(["true", "n > 1", 'mode == "a"', "not (n == 2 or mode in ['b'])"])
leaf = EXPRESSIONS.map(lambda e: {"check": {"expr": e}})


def branches(children):
    lists = st.lists(children, min_size=1, max_size=4)
    return st.one_of(
        st.tuples(st.sampled_from(["sequence", "selector"]), st.booleans(), lists).map(
            lambda t: {t[0]: {"memory": t[1], "children": t[2]}}
        ),
        st.tuples(st.sampled_from(["type", "structure", "attribute", "finalization"]), lists).map(
            lambda t: {"layer": {"kind": t[0], "composite": "selector", "children": t[1]}}
        ),
        st.tuples(EXPRESSIONS, children).map(
            lambda t: {"gate": {"condition": t[0], "branch": t[1]}}
        ),
        st.tuples(EXPRESSIONS, children, st.integers(1, 4)).map(
            lambda t: {"feedback": {"verify": t[0], "act": t[1], "max_attempts": t[2]}}
        ),
        st.tuples(st.integers(1, 5), children).map(
            lambda t: {"retry": {"attempts": t[0], "child": t[1]}}
        ),
        children.map(lambda c: {"inverter": {"child": c}}),
    )


nodes = st.recursive(leaf, branches, max_leaves=25)
KINDS = {
    "sequence": py_trees.composites.Sequence,
    "selector": py_trees.composites.Selector,
    "gate": Gate,
    "feedback": Feedback,
    "retry": py_trees.decorators.Retry,
    "inverter": py_trees.decorators.Inverter,
    "check": Check,
}


def assert_matches(spec, behaviour):
    ((kind, body),) = spec.items()
    if kind == "layer":
        assert isinstance(behaviour, LayerSelector) and not isinstance(behaviour, LayerSequence)
        assert behaviour.tacot_state() == body["kind"]
    else:
        assert type(behaviour) is KINDS[kind]
    if kind in ("sequence", "selector", "layer"):
        assert len(behaviour.children) == len(body["children"])
        names = [child.name for child in behaviour.children]
        assert len(set(names)) == len(names)  # derived duplicates got suffixes
        for child_spec, child in zip(body["children"], behaviour.children):
            assert_matches(child_spec, child)
    elif kind == "gate":
        assert behaviour.condition.source == body["condition"]
        assert_matches(body["branch"], behaviour.branch)
    elif kind == "feedback":
        assert behaviour.max_attempts == body["max_attempts"]
        assert_matches(body["act"], behaviour.act)
    elif kind == "retry":
        assert behaviour.num_failures == body["attempts"]
        assert_matches(body["child"], behaviour.decorated)
    elif kind == "inverter":
        assert_matches(body["child"], behaviour.decorated)
    else:
        assert behaviour.source == body["expr"]


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(nodes)
def test_generated_trees_load_into_the_same_structure(tmp_path, root):
    document = {
        "tree": "generated",
        "blackboard": {"n": {"type": "int", "default": 2}, "mode": {"type": "str", "default": "a"}},
        "root": root,
    }
    path = tmp_path / "generated.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    tree = load_tree(str(path), skills={})
    assert_matches(root, tree.root)
    for _ in range(30):  # and it ticks to an end (a retry returns RUNNING between its tries)
        for _node in tree.root.tick():
            pass
        if tree.root.status != py_trees.common.Status.RUNNING:
            break
    assert tree.root.status in (py_trees.common.Status.SUCCESS, py_trees.common.Status.FAILURE)
