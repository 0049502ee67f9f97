"""The vocabulary, the simulated world and the shipped trees name the same things.

Every object of the vocabulary is built by the world with the same facts and measures; every
tree's task names an object the world builds and a measure that applies to it; and every
affordance a tree hands a skill is one of the 15 and means a region of each object that the
universal tree's gates route to that skill.
"""

import typing

import pytest
import tracer_bt.skills  # noqa: F401  (registered now: other tests swap the registry)
import yaml
from tracer_bt.robots.world.objects import OBJECTS, object_def

from tracer_bt.expr import CONSTANTS, parse
from tracer_bt.loader import list_trees
from tracer_bt.loader.params import vocabulary_names
from tracer_bt.loader.skills import default_skills
from tracer_bt.vocabulary import (
    AFFORDANCES,
    MEASURE_NAMES,
    OBJECT_NAMES,
    OBJECT_SPECS,
    TOPIC_SPECS,
)

TREES = {
    name: tree
    for name, path in list_trees().items()
    if isinstance(tree := yaml.safe_load(path.read_text()), dict) and "root" in tree
}


def test_the_world_builds_every_vocabulary_object_with_its_facts_and_measures():
    assert tuple(OBJECTS) == OBJECT_NAMES
    for name, spec in OBJECT_SPECS.items():
        odef = object_def(name)
        assert odef.name == name
        assert dict(odef.facts) == spec.facts(), name
        assert odef.measures == spec.measures, name
        assert set(spec.measures) <= set(MEASURE_NAMES)
        assert set(odef.affordances) <= set(AFFORDANCES), name


def test_every_affordance_means_a_region_of_some_object():
    used = {a for n in OBJECT_NAMES for a, regions in object_def(n).affordances.items() if regions}
    assert used == set(AFFORDANCES)


@pytest.mark.parametrize("name", [n for n, t in TREES.items() if t.get("task")])
def test_a_tasks_object_and_success_are_the_worlds(name):
    task = TREES[name]["task"]
    assert task["object"] in OBJECTS
    assert task["success"] in object_def(task["object"]).measures


def _walk(node, gates, out):
    """(skill body, gate conditions above it) for every skill node below ``node``."""
    if isinstance(node, list):
        for child in node:
            _walk(child, gates, out)
        return
    if not isinstance(node, dict):
        return
    if "skill" in node and isinstance(node["skill"], dict) and "skill" in node["skill"]:
        out.append((node["skill"], gates))
        return
    if "gate" in node:
        gate = node["gate"]
        _walk(gate["branch"], [*gates, _conditions(gate["condition"])], out)
        return
    for value in node.values():
        _walk(value, gates, out)


def _conditions(condition):
    """The expressions of a gate: its string, or every ``check`` inside its condition node."""
    if isinstance(condition, str):
        return [condition]
    found = []

    def collect(node):
        if isinstance(node, dict):
            if "check" in node:
                found.append(node["check"]["expr"])
            for value in node.values():
                collect(value)
        elif isinstance(node, list):
            for child in node:
                collect(child)

    collect(condition)
    return found


def _routes_to(gates, values):
    def lookup(name):
        return lambda: values.get(name)

    return all(parse(expr).compile(lookup)() for exprs in gates for expr in exprs)


def _affordance_params(skills, body):
    cls = skills[body["skill"]]
    hints = typing.get_type_hints(cls.Params, include_extras=True)
    params = body.get("params") or {}
    for field, annotation in hints.items():
        names = vocabulary_names(annotation)
        if names is not None and names.kind == "affordance":
            yield field, params.get(field, getattr(cls.Params(), field))


def test_every_affordance_a_tree_routes_an_object_to_is_a_region_of_that_object():
    skills = default_skills()
    leaves = []
    _walk(TREES["tacot"]["root"], [], leaves)
    assert len(leaves) >= 10
    for name, spec in OBJECT_SPECS.items():
        values = {**CONSTANTS, **spec.facts()}
        reached = [body for body, gates in leaves if _routes_to(gates, values)]
        assert reached, f"no skill of tacot is routed to {name}"
        regions = object_def(name).affordances
        for body in reached:
            for field, affordance in _affordance_params(skills, body):
                assert affordance in AFFORDANCES, (name, body)
                assert regions.get(affordance), f"{name}: {body['name']}: {field}={affordance}"


def test_asks_and_declared_topics_allow_only_the_vocabularys_answers():
    asks = []

    def collect(node):
        if isinstance(node, dict):
            if "ask" in node and isinstance(node["ask"], dict):
                asks.append(node["ask"])
            for value in node.values():
                collect(value)
        elif isinstance(node, list):
            for child in node:
                collect(child)

    for tree in TREES.values():
        collect(tree["root"])
        for key, declaration in (tree.get("blackboard") or {}).items():
            if key in TOPIC_SPECS and declaration.get("enum"):
                assert set(declaration["enum"]) <= set(TOPIC_SPECS[key].answers), key
    assert asks
    for ask in asks:
        assert set(ask["answers"]) <= set(TOPIC_SPECS[ask["key"]].answers), ask["question"]
    category = next(a for a in asks if a["key"] == "category")
    assert tuple(sorted(category["answers"])) == OBJECT_NAMES
