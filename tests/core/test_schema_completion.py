"""The JSON Schema's completion data: skills and their params, vocabulary names, located errors.

What yaml-language-server completes and flags comes from these parts of the schema; each test
validates a small tree with the ``jsonschema`` package, as the editor would, and checks where
the error points.
"""

import json
import os
import subprocess
import sys
import textwrap

import pytest
import tracer_bt.skills  # noqa: F401  (registered now: other tests swap the registry)
import yaml

from tracer_bt.cli import main
from tracer_bt.loader import default_skills, list_trees
from tracer_bt.loader.jsonschema import generate_schema, schema_text, shipped_skills
from tracer_bt.loader.param_schema import annotation_schema
from tracer_bt.vocabulary import AFFORDANCES, MEASURE_NAMES, OBJECT_NAMES, TOPIC_SPECS

from .loader_skills import SKILLS

jsonschema = pytest.importorskip("jsonschema")


@pytest.fixture(scope="module")
def schema():
    schema = generate_schema({**shipped_skills(), **SKILLS})
    jsonschema.Draft202012Validator.check_schema(schema)
    return schema


@pytest.fixture(scope="module")
def validator(schema):
    return jsonschema.Draft202012Validator(schema)


def errors(validator, text):
    """``{"root/.../key": message}`` of every error, at the deepest path each one names."""
    document = yaml.safe_load(textwrap.dedent(text))
    return {"/".join(map(str, e.absolute_path)): e.message for e in validator.iter_errors(document)}


def skill_tree(params: str, skill: str = "pick_place") -> str:
    return f"""
    tree: t
    params:
      arms: {{type: str, default: both}}
    root:
      sequence:
        memory: true
        children:
          - check: {{expr: "true"}}
          - skill: {{skill: {skill}, params: {params}}}
    """


PARAMS = "root/sequence/children/1/skill/params"


def test_a_shipped_tree_validates_and_a_param_reference_is_accepted(validator):
    assert errors(validator, skill_tree("{pick: grasp_sleeve, place: put_hem, arm: $arms}")) == {}
    text = list_trees()["fold_hoodie"].read_text()
    assert errors(validator, text) == {}


def test_a_bad_param_type_is_flagged_at_the_param(validator):
    found = errors(validator, skill_tree("{threshold: high, attempts: 2.5}"))
    assert set(found) == {f"{PARAMS}/threshold", f"{PARAMS}/attempts"}


def test_an_unknown_affordance_or_param_is_flagged_at_the_param(validator):
    found = errors(validator, skill_tree("{pick: grasp_sleve, place: put_hem}"))
    assert list(found) == [f"{PARAMS}/pick"]
    found = errors(validator, skill_tree("{pick: grasp_sleeve, plcae: put_hem}"))
    assert list(found) == [PARAMS]
    assert "'plcae' was unexpected" in found[PARAMS]
    found = errors(validator, skill_tree("{affordance: hang, arm: both}", skill="hang"))
    assert list(found) == [f"{PARAMS}/arm"]  # hang's arms are left, right, auto


def test_an_unknown_object_or_a_measure_of_another_object_is_flagged_at_the_task(validator):
    tree = """
    tree: t
    task: {object: %s, success: %s}
    root: {check: {expr: "true"}}
    """
    assert errors(validator, tree % ("towel", "final_fold")) == {}
    assert list(errors(validator, tree % ("hoody", "final_fold"))) == ["task/object"]
    assert list(errors(validator, tree % ("towel", "final_fould"))) == ["task/success"]
    assert list(errors(validator, tree % ("mask", "final_fold"))) == ["task/success"]


def test_an_ask_on_a_topic_completes_and_checks_its_answers(validator, schema):
    tree = """
    tree: t
    blackboard:
      sleeve: {type: str, default: null, enum: [short, long]}
    root:
      ask: {question: "How long?", answers: %s, key: sleeve}
    """
    assert errors(validator, tree % "[short, long]") == {}
    assert list(errors(validator, tree % "[short, medium]")) == ["root/ask/answers/1"]
    key = schema["$defs"]["ask"]["properties"]["key"]
    assert key["anyOf"][0]["enum"] == list(TOPIC_SPECS)  # completion; any declared key is valid
    bad = tree.replace("enum: [short, long]", "enum: [short, lnog]") % "[short]"
    assert list(errors(validator, bad)) == ["blackboard/sleeve/enum/1"]


def test_a_subtree_of_an_installed_tree_completes_and_checks_its_params(validator, schema):
    tree = """
    tree: t
    root:
      subtree: {tree: tacot, params: %s}
    """
    assert errors(validator, tree % "{arms: left}") == {}
    assert errors(validator, tree % "{arms: $arms}") == {}
    assert list(errors(validator, tree % "{arms: four}")) == ["root/subtree/params/arms"]
    assert list(errors(validator, tree % "{arm: left}")) == ["root/subtree/params"]
    assert errors(validator, tree.replace("tacot", "../my/own.yaml") % "{anything: 1}") == {}
    assert "tacot" in schema["$defs"]["subtree"]["properties"]["tree"]["anyOf"][0]["enum"]


def test_a_mistake_deep_in_the_tree_points_at_its_node_not_at_root(validator):
    tree = """
    tree: t
    root:
      sequence:
        memory: true
        children:
          - selector:
              memory: true
              children:
                - check: {expr: "true"}
                - sequence: {children: []}
    """
    found = errors(validator, tree)
    assert found == {
        "root/sequence/children/0/selector/children/1/sequence": "'memory' is a required property"
    }


def test_each_skills_params_carry_types_enums_defaults_and_docs(schema):
    assert schema["$defs"]["skill"]["properties"]["skill"]["enum"] == sorted(
        {**shipped_skills(), **SKILLS}
    )
    params = schema["$defs"]["skill_params"]["pick_place"]
    assert params["additionalProperties"] is False
    pick = params["properties"]["pick"]
    assert pick["anyOf"][0] == {"$ref": "#/$defs/names/affordance"}
    assert pick["default"] == "pick" and "grasp region" in pick["description"]
    assert params["properties"]["arm"]["anyOf"][0] == {"enum": ["left", "right", "both", "auto"]}
    assert params["properties"]["attempts"]["anyOf"][0] == {"type": "integer"}
    names = schema["$defs"]["names"]
    assert names["affordance"]["enum"] == list(AFFORDANCES)
    assert names["object"]["enum"] == list(OBJECT_NAMES)
    hoodie = names["object"]["enumDescriptions"][OBJECT_NAMES.index("cloth_hat")]
    assert hoodie == "a hoodie: hood, long sleeves"  # what the editor shows beside it
    assert names["measure"]["enum"] == list(MEASURE_NAMES)
    grasp = schema["$defs"]["skill_params"]["t_grasp"]
    assert grasp["required"] == ["affordance"]
    assert grasp["properties"]["side"]["anyOf"][0] == {"enum": ["left", "right"]}
    point = grasp["properties"]["point"]["anyOf"][0]
    assert point["anyOf"][1] == {"type": "null"}
    assert point["anyOf"][0]["prefixItems"] == [{"type": "number"}, {"type": "number"}]


def test_annotations_without_a_json_meaning_are_left_open():
    assert annotation_schema(object) == {}
    assert annotation_schema(dict[str, int]) == {
        "type": "object",
        "additionalProperties": {"type": "integer"},
    }


def test_the_committed_schema_leaves_out_skills_of_other_packages():
    assert set(SKILLS) <= set(default_skills())
    assert not set(SKILLS) & set(shipped_skills())
    assert {"pick_place", "pull", "pull_out", "hang"} <= set(shipped_skills())


def test_schema_verb_writes_every_installed_skill(tmp_path, capsys):
    out = tmp_path / "schema.json"
    assert main(["schema", "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    written = json.loads(out.read_text())
    assert set(SKILLS) <= set(written["$defs"]["skill_params"])  # decorated ones too
    assert out.read_text() == schema_text(default_skills())
    assert main(["schema", "-o", str(tmp_path / "missing" / "schema.json")]) == 2


PLUGIN = '''
from dataclasses import dataclass
from tracer_bt.skill import Skill, register_skill
from tracer_bt.vocabulary import Affordance

@register_skill("plug_smooth")
class Smooth(Skill):
    """Smooth the cloth at an affordance."""

    @dataclass
    class Params:
        """Where and how hard.

        Attributes:
            at: the region to smooth.
            passes: strokes over it.
        """

        at: Affordance = "put_center"
        passes: int = 3
'''


def test_schema_verb_includes_a_plugin_installed_through_an_entry_point(tmp_path):
    """A real distribution (dist-info + entry point) on the path of a fresh ``tracer-bt``."""
    info = tmp_path / "plugdist-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: plugdist\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[tracer_bt.skills]\nsmooth = plug_smooth\n")
    (tmp_path / "plug_smooth.py").write_text(PLUGIN)
    out = tmp_path / "schema.json"
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    done = subprocess.run(
        [sys.executable, "-m", "tracer_bt", "schema", "-o", str(out)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert "plug_smooth" in done.stdout and "pick_place" in done.stdout
    schema = json.loads(out.read_text())
    params = schema["$defs"]["skill_params"]["plug_smooth"]["properties"]
    assert params["at"]["anyOf"][0] == {"$ref": "#/$defs/names/affordance"}
    assert params["at"]["description"] == "the region to smooth."
    assert params["passes"]["default"] == 3
    validator = jsonschema.Draft202012Validator(schema)
    assert list(errors(validator, skill_tree("{at: put_hem, passes: 2}", "plug_smooth"))) == []
    bad = errors(validator, skill_tree("{at: put_hme}", "plug_smooth"))
    assert list(bad) == [f"{PARAMS}/at"]
    assert "plug_smooth" not in generate_schema()["$defs"]["skill_params"]  # not committed
