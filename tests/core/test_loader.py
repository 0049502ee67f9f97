"""Loading good trees: node kinds map onto py_trees, params are typed, subtrees are bound."""

import json
import pathlib
import textwrap
import threading
import time

import py_trees
import pytest

from tracer_bt.context import RunContext
from tracer_bt.errors import TreeLoadError
from tracer_bt.loader import TaskInfo, find_tree, list_trees, load_tree, validate_files
from tracer_bt.loader.jsonschema import SCHEMA_PATH, generate_schema, schema_text
from tracer_bt.loader.schema import NODE_KINDS
from tracer_bt.protocols import VLMAnswer
from tracer_bt.tacot import Ask, Check, Feedback, Gate, LayerSelector, TickTracker, annotate

from .loader_skills import SKILLS, Grasp, Side, Wave
from .snippets import run_python

S, F, R = (
    py_trees.common.Status.SUCCESS,
    py_trees.common.Status.FAILURE,
    py_trees.common.Status.RUNNING,
)


def write(folder: pathlib.Path, name: str, text: str) -> pathlib.Path:
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path


ALL_KINDS = """
tree: all_kinds
description: one of each kind
blackboard:
  category: {type: str, default: null, enum: [towel, tissue, cloth_hat]}
  count: {type: int, default: 2}
task: {object: towel, success: final_fold}
root:
  sequence:
    name: main
    memory: true
    children:
      - ask: {question: "Which object?", answers: [towel, tissue], key: category}
      - layer:
          kind: type
          composite: selector
          children:
            - gate: {condition: 'category in single_step', branch: {check: {expr: "false"}}}
            - gate:
                name: multi
                condition: category in multi_step and count >= 2
                branch:
                  parallel:
                    policy: success_on_all
                    synchronise: false
                    children:
                      - retry: {attempts: 3, child: {skill: {skill: t_wave, params: {times: 1}}}}
                      - timeout:
                          seconds: 2.5
                          child: {inverter: {child: {check: {expr: "false"}}}}
      - oneshot:
          policy: on_successful_completion
          child:
            feedback:
              verify: count == 3
              act:
                skill:
                  skill: t_grasp
                  params: {affordance: pick, speed: 1, side: right, point: [0.5, -0.25]}
              max_attempts: 2
      - selector:
          memory: false
          children:
            - check: {expr: "count > 100"}
            - check: {expr: "count > 100"}
            - check: {name: fallback, expr: "true"}
"""


def test_every_kind_maps_onto_its_behaviour(tmp_path):
    tree = load_tree(str(write(tmp_path, "all.yaml", ALL_KINDS)), skills=SKILLS)
    assert tree.name == "all_kinds" and tree.description == "one of each kind"
    assert tree.task == TaskInfo("all_kinds", "towel", "final_fold")
    assert tree.files == [tmp_path / "all.yaml"]
    main = tree.root
    assert isinstance(main, py_trees.composites.Sequence) and main.memory and main.name == "main"
    ask, layer, oneshot, selector = main.children
    assert (
        isinstance(ask, Ask) and ask.answers == ("towel", "tissue") and ask.name == "ask category"
    )
    assert isinstance(layer, LayerSelector) and layer.tacot_state() == "type"
    reject_gate, gate = layer.children
    assert isinstance(gate, Gate) and gate.name == "multi"
    assert reject_gate.name == "gate: category in single_step"
    parallel = gate.branch
    assert isinstance(parallel.policy, py_trees.common.ParallelPolicy.SuccessOnAll)
    assert parallel.policy.synchronise is False
    retry, timeout = parallel.children
    assert isinstance(retry, py_trees.decorators.Retry) and retry.num_failures == 3
    assert isinstance(retry.decorated, Wave) and retry.decorated.params.times == 1
    assert isinstance(timeout, py_trees.decorators.Timeout) and timeout.duration == 2.5
    assert isinstance(timeout.decorated, py_trees.decorators.Inverter)
    assert isinstance(oneshot, py_trees.decorators.OneShot)
    assert oneshot.policy == py_trees.common.OneShotPolicy.ON_SUCCESSFUL_COMPLETION
    feedback = oneshot.decorated
    assert isinstance(feedback, Feedback) and feedback.max_attempts == 2
    assert isinstance(feedback.verify, Check) and feedback.verify.source == "count == 3"
    grasp = feedback.act
    assert isinstance(grasp, Grasp)
    assert grasp.params == Grasp.Params("pick", 1.0, Side.RIGHT, (0.5, -0.25))
    assert isinstance(grasp.params.speed, float)
    assert not selector.memory
    # derived names that collide get a suffix; explicit ones are kept
    assert [c.name for c in selector.children] == ["count > 100", "count > 100 (2)", "fallback"]
    # blackboard: declared keys with defaults written
    assert set(tree.blackboard) == {"category", "count"}
    assert py_trees.blackboard.Blackboard.storage["/count"] == 2
    assert py_trees.blackboard.Blackboard.storage["/category"] is None


class AnswerVLM:
    def __init__(self, answer):
        self.answer = answer

    def ask(self, query):
        time.sleep(0.01)  # slower than a tick: the tree must keep ticking meanwhile
        return VLMAnswer(self.answer)


def run(root, context, limit=500):
    for node in root.iterate():
        node.setup(context=context)
    tracker = TickTracker()
    statuses = []
    for _ in range(limit):
        statuses.append(tracker.tick(root))
        if statuses[-1] != R:
            return statuses, tracker
        time.sleep(0.001)
    raise AssertionError("tree did not finish")


@pytest.mark.parametrize("answer", ["towel", "tissue"])
def test_loaded_tree_runs_with_a_vlm_and_reports_gate_states(tmp_path, answer):
    tree = load_tree(str(write(tmp_path, "all.yaml", ALL_KINDS)), skills=SKILLS)
    statuses, tracker = run(tree.root, RunContext(vlm=AnswerVLM(answer)))
    assert statuses[0] == R  # the ask is still in flight
    assert statuses[-1] == F
    assert tree.store.get("category") == answer
    ask, layer, oneshot, selector = tree.root.children
    single_gate, multi_gate = layer.children
    feedback = oneshot.decorated
    labels = annotate(tree.root, tracker.ticked)
    if answer == "towel":  # multi-step: the type layer passes, the feedback never sees count == 3
        assert (single_gate.decision, multi_gate.decision) == ("reject", "accept")
        assert labels[single_gate.branch.id] == "dormant"
        assert labels[multi_gate.id] == "accept" and labels[layer.id] == "type"
        assert feedback.attempts == 2 and labels[feedback.id] == "exhausted"
    else:  # single-step: its gate accepts, its branch fails, the multi-step gate rejects
        assert (single_gate.decision, multi_gate.decision) == ("accept", "reject")
        assert labels[single_gate.branch.id] == ""
        assert labels[multi_gate.branch.id] == "dormant"
        assert {labels[n.id] for n in oneshot.iterate()} == {"dormant"}  # never reached
    assert {labels[n.id] for n in selector.iterate()} == {"dormant"}


def test_subtree_params_typed_and_substituted(tmp_path):
    write(
        tmp_path,
        "fold_sleeve.yaml",
        """
        tree: fold_sleeve
        params:
          arm: {type: str, enum: [left, right]}
          times: {type: int, default: 1}
        blackboard:
          sleeve: {type: str, default: null}
        root:
          gate:
            name: fold $arm sleeve
            condition: 'sleeve == "long" and times >= 1'
            branch:
              skill: {name: "wave ${arm}", skill: t_wave, params: {arm: $arm, times: $times}}
        """,
    )
    main = write(
        tmp_path,
        "main.yaml",
        """
        tree: main
        params:
          arm: {type: str, default: right}
        blackboard:
          sleeve: {type: str, default: long}
        root:
          sequence:
            memory: true
            children:
              - subtree: {tree: fold_sleeve, params: {arm: left, times: 3}}
              - subtree: {name: other arm, tree: ./fold_sleeve.yaml, params: {arm: $arm}}
        """,
    )
    tree = load_tree(str(main), skills=SKILLS)
    first, second = tree.root.children
    assert first.name == "fold left sleeve" and second.name == "other arm"
    assert first.branch.name == "wave left" and first.branch.params == Wave.Params("left", 3)
    assert second.branch.params == Wave.Params("right", 1)
    assert first.branch is not second.branch  # each include is built afresh
    assert tree.files == [main, (tmp_path / "fold_sleeve.yaml").resolve()]
    assert TickTracker().tick(first) == R  # sleeve == "long" (parent's default): gate accepts
    assert first.decision == "accept"
    # the caller's params override the top tree's defaults
    tree = load_tree(str(main), params={"arm": "left"}, skills=SKILLS)
    assert tree.root.children[1].branch.params.arm == "left" and tree.params == {"arm": "left"}


def test_conflicting_key_declarations_across_files(tmp_path):
    write(
        tmp_path,
        "part.yaml",
        "tree: part\nblackboard:\n  x: {type: int, default: 0}\nroot:\n  check: {expr: x > 1}\n",
    )
    main = write(
        tmp_path,
        "main.yaml",
        "tree: main\nblackboard:\n  x: {type: str, default: a}\nroot:\n  subtree: {tree: part}\n",
    )
    with pytest.raises(TreeLoadError) as info:
        load_tree(str(main), skills=SKILLS)
    (diag,) = info.value.diagnostics
    assert diag.file.endswith("part.yaml") and diag.line == 3 and diag.key_path == "blackboard.x"
    assert "declared differently" in diag.message


def test_top_level_param_errors_name_the_param(tmp_path):
    path = write(
        tmp_path,
        "p.yaml",
        "tree: p\nparams:\n  n: {type: int, default: 1}\nroot:\n  check: {expr: n > 0}\n",
    )
    with pytest.raises(TreeLoadError) as info:
        load_tree(str(path), params={"nn": 2, "n": "x"}, skills=SKILLS)
    messages = [d.message for d in info.value.diagnostics]
    assert messages == [
        "param of tree 'p': expected int, got str 'x'",
        "tree 'p' has no param 'nn'",
    ]
    assert info.value.diagnostics[1].hint == "did you mean 'n'?"


def test_find_tree_by_path_and_name(tmp_path):
    path = write(tmp_path, "x.yaml", "tree: x\nroot: {check: {expr: 'true'}}\n")
    assert find_tree(str(path)) == path
    installed = list_trees()
    for name, file in installed.items():
        assert find_tree(name) == file and file.suffix in (".yaml", ".yml")
    if installed:
        name = next(iter(installed))
        with pytest.raises(TreeLoadError, match=f"did you mean '{name}'"):
            find_tree(name[:-1] + "x" if len(name) > 3 else name + "x")
    with pytest.raises(TreeLoadError, match="unknown tree 'no_such_tree_at_all'"):
        find_tree("no_such_tree_at_all")
    with pytest.raises(TreeLoadError, match="no tree file 'missing/dir.yaml'"):
        find_tree("missing/dir.yaml")


def test_find_tree_works_from_any_directory(tmp_path, monkeypatch):
    before = list_trees()
    monkeypatch.chdir(tmp_path)
    assert list_trees() == before


def test_validate_files_is_empty_for_good_files(tmp_path):
    path = write(tmp_path, "all.yaml", ALL_KINDS)
    assert validate_files([str(path)], skills=SKILLS) == []


def test_a_failing_skill_constructor_is_a_diagnostic(tmp_path):
    class Boom(Wave):
        def __init__(self, name, params):
            raise RuntimeError("no arm free")

    path = write(tmp_path, "b.yaml", "tree: b\nroot:\n  skill: {skill: boom}\n")
    with pytest.raises(
        TreeLoadError, match="skill 'boom' could not be created: RuntimeError: no arm free"
    ):
        load_tree(str(path), skills={"boom": Boom})


def test_yaml_anchors_and_quoted_expression_columns(tmp_path):
    path = write(
        tmp_path,
        "a.yaml",
        """
        tree: a
        blackboard:
          s: {type: str, default: null}
        root:
          sequence:
            memory: true
            children:
              - &c {check: {expr: "s == 'x'"}}
              - *c
              - check: {expr: "s === 'x'"}
        """,
    )
    with pytest.raises(TreeLoadError) as info:
        load_tree(str(path), skills=SKILLS)
    (diag,) = info.value.diagnostics
    # line 11 (leading blank line); the quote is at column 23, the third "=" at 23 + 1 + 4
    assert (diag.line, diag.column) == (11, 28)
    assert "unexpected character '='" in diag.message


def test_committed_schema_is_fresh_and_covers_every_kind():
    assert SCHEMA_PATH.read_text() == schema_text(), "run python -m tracer_bt.loader.jsonschema"
    schema = json.loads(SCHEMA_PATH.read_text())
    assert schema == generate_schema()
    assert set(schema["$defs"]["node"]["properties"]) == set(NODE_KINDS)
    for kind, fields in NODE_KINDS.items():
        properties = schema["$defs"][kind]["properties"]
        assert set(properties) == set(fields)
    assert schema["$defs"]["sequence"]["required"] == [
        "memory",
        "children",
    ]


def test_ask_inside_a_gate_condition_runs_off_the_tick(tmp_path):
    path = write(
        tmp_path,
        "g.yaml",
        """
        tree: g
        blackboard:
          hood: {type: str, default: null, enum: ["yes", "no"]}
        root:
          gate:
            condition: {ask: {question: "Is there a hood?", answers: ["yes", "no"], key: hood}}
            branch: {check: {expr: hood == "yes"}}
        """,
    )
    release = threading.Event()

    class SlowVLM:
        def ask(self, query):
            release.wait(5)
            return VLMAnswer("yes")

    tree = load_tree(str(path), skills=SKILLS)
    for node in tree.root.iterate():
        node.setup(context=RunContext(vlm=SlowVLM()))
    assert TickTracker().tick(tree.root) == R
    assert tree.root.decision is None
    release.set()
    statuses, _ = run(tree.root, RunContext(vlm=SlowVLM()))
    assert statuses[-1] == S and tree.root.decision == "accept"


def test_loader_imports_no_heavy_library_even_when_validating():
    code = (
        "import sys\n"
        "import tracer_bt.loader, tracer_bt.tacot, tracer_bt.expr, tracer_bt.blackboard\n"
        "from tracer_bt.loader import list_trees, validate_files\n"
        "validate_files([str(p) for p in list_trees().values()])\n"
        "heavy = ('torch', 'mujoco', 'pinocchio', 'ruckig', 'cv2')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
    )
    assert run_python(code) == "[]"


def test_installed_trees_validate_with_the_registered_skills():
    trees = list_trees()
    problems = validate_files([str(p) for p in trees.values()])
    assert problems == [], "\n".join(map(str, problems))


def test_behaviour_tree_setup_reaches_every_node_and_tracker_sees_ticks(tmp_path):
    path = write(
        tmp_path,
        "t.yaml",
        """
        tree: t
        blackboard:
          hood: {type: str, default: null, enum: ["yes", "no"]}
        root:
          layer:
            kind: structure
            children:
              - ask: {question: "Is there a hood?", answers: ["yes", "no"], key: hood}
              - layer:
                  kind: attribute
                  composite: selector
                  children:
                    - gate: {condition: hood == "yes", branch: {skill: {skill: t_wave}}}
                    - gate: {condition: hood == "no", branch: {skill: {skill: t_wave}}}
        """,
    )
    tree = load_tree(str(path), skills=SKILLS)
    behaviour_tree = py_trees.trees.BehaviourTree(tree.root)
    tracker = TickTracker()
    behaviour_tree.visitors.append(tracker)
    behaviour_tree.setup(context=RunContext(vlm=AnswerVLM("no")))
    for _ in range(500):
        behaviour_tree.tick()
        if tree.root.status != R:
            break
        time.sleep(0.001)
    assert tree.root.status == S
    hood_yes, hood_no = tree.root.children[1].children
    labels = annotate(tree.root, tracker.ticked)
    assert (labels[hood_yes.id], labels[hood_yes.branch.id]) == ("reject", "dormant")
    assert (labels[hood_no.id], labels[hood_no.branch.id]) == ("accept", "")
    assert labels[tree.root.id] == "structure"


def test_top_level_typos_and_tabs_in_block_text(tmp_path):
    path = write(tmp_path, "t.yaml", "tree: t\ndescripton: x\nroot: {check: {expr: 'true'}}\n")
    with pytest.raises(TreeLoadError) as info:
        load_tree(str(path), skills=SKILLS)
    (diag,) = info.value.diagnostics
    assert (diag.line, diag.column, diag.key_path) == (2, 1, "descripton")
    assert diag.hint == "did you mean 'description'?"
    # a tab inside a block scalar's text is valid YAML, not an indentation error
    path = write(
        tmp_path,
        "u.yaml",
        "tree: u\ndescription: |\n  first\n  \tindented\nroot: {check: {expr: 'true'}}\n",
    )
    assert load_tree(str(path), skills=SKILLS).description == "first\n\tindented\n"


def test_validate_files_expands_folders(tmp_path):
    write(tmp_path, "good.yaml", "tree: good\nroot: {check: {expr: 'true'}}\n")
    (tmp_path / "sub").mkdir()
    write(tmp_path / "sub", "bad.yml", "tree: bad\nroot: {check: {expr: 'nope'}}\n")
    (diag,) = validate_files([str(tmp_path)], skills=SKILLS)
    assert diag.file.endswith("bad.yml") and "unknown name 'nope'" in diag.message


def test_a_failed_check_says_what_the_values_were(tmp_path):
    path = write(
        tmp_path,
        "why.yaml",
        """
        tree: why
        params: {least: {type: int, default: 3}}
        blackboard:
          sleeve: {type: str, default: short, enum: [short, long]}
          count: {type: int, default: 2}
        root: {check: {expr: 'sleeve == "long" and count >= least'}}
        """,
    )
    check = load_tree(str(path), skills=SKILLS).root
    assert check.reason == ""  # not failed (yet): nothing to explain, nothing read
    py_trees.trees.setup(check)
    check.tick_once()
    assert check.status == F
    # the blackboard keys it read, in the order written; params and constants are not keys
    assert (
        check.reason
        == "sleeve == \"long\" and count >= least is false: sleeve = 'short', count = 2"
    )
    tree = load_tree(str(path), skills=SKILLS)
    tree.store.set("sleeve", "long")
    tree.store.set("count", 3)
    tree.root.tick_once()
    assert tree.root.status == S and tree.root.reason == ""


def test_failed_loads_and_validation_leave_nothing_on_the_blackboard(tmp_path):
    """All or nothing: py_trees' global blackboard tables look as they did before."""
    Blackboard = py_trees.blackboard.Blackboard
    bad = write(
        tmp_path,
        "half.yaml",
        """
        tree: half
        blackboard: {sleeve: {type: str, default: long}}
        root:
          sequence:
            memory: true
            children: [{check: {expr: 'sleeve == "long"'}}, {skill: {skill: nope}}]
        """,
    )
    good = write(tmp_path, "good.yaml", "tree: good\nroot: {check: {expr: 'true'}}\n")
    before = (dict(Blackboard.clients), dict(Blackboard.storage), set(Blackboard.metadata))
    with pytest.raises(TreeLoadError, match="unknown skill 'nope'"):
        load_tree(str(bad), skills=SKILLS)
    assert len(validate_files([str(bad), str(good)], skills=SKILLS)) == 1
    after = (dict(Blackboard.clients), dict(Blackboard.storage), set(Blackboard.metadata))
    assert after == before
    loaded = load_tree(
        str(write(tmp_path, "ok.yaml", bad.read_text().replace("nope", "t_wave"))), skills=SKILLS
    )
    assert Blackboard.storage["/sleeve"] == "long" and loaded.store.get("sleeve") == "long"


def test_a_misspelt_required_field_is_one_error_an_unrelated_key_is_two(tmp_path):
    typo = write(tmp_path, "typo.yaml", "tree: t\nroot: {sequence: {memroy: true, children: []}}\n")
    with pytest.raises(TreeLoadError) as info:
        load_tree(str(typo), skills=SKILLS)
    assert [d.message for d in info.value.diagnostics] == [
        "unknown field 'memroy' of a sequence node"  # not also "needs the field 'memory'"
    ]
    assert info.value.diagnostics[0].hint == "did you mean 'memory'?"
    other = write(
        tmp_path, "other.yaml", "tree: t\nroot: {sequence: {colour: red, children: []}}\n"
    )
    with pytest.raises(TreeLoadError) as info:
        load_tree(str(other), skills=SKILLS)
    assert [d.message for d in info.value.diagnostics] == [
        "unknown field 'colour' of a sequence node",
        "a sequence node needs the field 'memory'",
    ]
