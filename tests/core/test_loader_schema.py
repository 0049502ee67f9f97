"""The generated JSON Schema accepts every installed tree and rejects structural mistakes."""

import pathlib

import pytest
import yaml

from tracer_bt.loader import list_trees
from tracer_bt.loader.jsonschema import generate_schema

jsonschema = pytest.importorskip("jsonschema")
BROKEN = pathlib.Path(__file__).parent.parent / "data" / "broken"


@pytest.fixture(scope="module")
def validator():
    schema = generate_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def test_installed_trees_match_the_schema(validator):
    trees = list_trees()
    assert trees
    for name, path in trees.items():
        errors = [e.message for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
        assert errors == [], f"{name}: {errors}"


@pytest.mark.parametrize(
    "name",
    ["unknown_kind", "memory_missing", "bad_layer_kind", "max_attempts_zero", "unknown_field",
     "fields_not_indented", "wrong_answers_type", "many_errors", "bad_task_object",
     "bad_task_success", "task_success_of_another_object", "unknown_skill"],
)  # fmt: skip
def test_structural_mistakes_fail_the_schema_too(validator, name):
    document = yaml.safe_load((BROKEN / f"{name}.yaml").read_text())
    assert list(validator.iter_errors(document)), name
