"""Hostile tree files end in one located diagnostic, quickly: the bounds of loader.limits."""

import pathlib
import time

import py_trees
import pytest

from tracer_bt.errors import TreeLoadError
from tracer_bt.expr import evaluate
from tracer_bt.loader import limits, load_tree, validate_files
from tracer_bt.loader.yamlpos import compose

from .loader_skills import SKILLS


@pytest.fixture(autouse=True)
def _in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # diagnostics name the files as given: relative


def write(folder: pathlib.Path, name: str, text: str) -> pathlib.Path:
    (folder / name).write_text(text, encoding="utf-8")
    return pathlib.Path(name)


def problems(path: pathlib.Path, budget_s: float = 15.0) -> list[str]:
    """The load's diagnostics as printed; the load must end within ``budget_s``."""
    start = time.perf_counter()
    with pytest.raises(TreeLoadError) as info:
        load_tree(str(path), skills=SKILLS)
    assert time.perf_counter() - start < budget_s
    return [str(d) for d in info.value.diagnostics]


def alias_bomb(levels: int) -> str:
    lines = ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        refs = ", ".join([f"*a{i - 1}"] * 9)
        lines.append(f"a{i}: &a{i} [{refs}]")
    return "tree: bomb\nroot: {check: {expr: 'true'}}\nextra:\n" + "".join(
        f"  {line}\n" for line in lines
    )


def test_alias_bomb_stops_at_the_alias_that_passes_the_bound(tmp_path):
    found = problems(write(tmp_path, "bomb.yaml", alias_bomb(9)))  # 9**9 values if expanded
    assert len(found) == 1
    assert f"repeat more than {limits.MAX_ALIAS_VALUES} values" in found[0]
    assert found[0].startswith("bomb.yaml:")
    line = int(found[0].split(".yaml:")[1].split(":")[0])
    assert 3 <= line <= 12  # at an alias line, not at line 0


def test_small_aliases_still_work(tmp_path):
    text = (
        "tree: ok\nroot:\n  sequence:\n    memory: true\n    children:\n"
        "      - &c {check: {expr: 'true'}}\n      - *c\n"
    )
    tree = load_tree(str(write(tmp_path, "ok.yaml", text)), skills=SKILLS)
    assert len(tree.root.children) == 2


def test_an_alias_of_its_own_collection_is_a_cycle_not_a_recursion():
    document, found = compose("a: &x [1, *x]\n", "cycle.yaml")
    assert document is None
    assert [str(d) for d in found] == [
        "cycle.yaml:1:11: a[1]: the alias *x repeats a collection that contains it (a cycle) "
        "(an alias can only repeat a value written before it)"
    ]


def test_too_many_values_are_refused(monkeypatch):
    import tracer_bt.loader.yamlbuild as build

    monkeypatch.setattr(build, "MAX_YAML_VALUES", 50)
    _, found = compose("a: [" + ", ".join(["1"] * 60) + "]\n", "big.yaml")
    assert len(found) == 1 and "more than 50 YAML values" in found[0].message


def test_deep_yaml_is_refused_without_recursion():
    depth = 900  # libyaml itself refuses 1000
    document, found = compose("a: " + "[" * depth + "]" * depth + "\n", "deep.yaml")
    assert document is None
    assert found[0].message == f"YAML nested more than {limits.MAX_YAML_DEPTH} levels deep"
    assert found[0].line == 1 and found[0].column > limits.MAX_YAML_DEPTH


def test_include_bomb_stops_at_the_include_bound(tmp_path):
    # 25 files that each include the next twice: 2**25 subtree builds if unbounded
    for i in range(25):
        child = f"t{i + 1}.yaml" if i < 24 else None
        body = (
            f"  sequence:\n    memory: true\n    children:\n"
            f"      - subtree: {{tree: {child}}}\n      - subtree: {{tree: {child}}}\n"
            if child
            else "  check: {expr: 'true'}\n"
        )
        write(tmp_path, f"t{i}.yaml", f"tree: t{i}\nroot:\n{body}")
    found = problems(pathlib.Path("t0.yaml"))
    assert any(f"more than {limits.MAX_INCLUDES} subtree uses in one load" in d for d in found)
    assert len(found) == 1


def test_include_chain_depth_is_bounded(tmp_path):
    count = limits.MAX_INCLUDE_DEPTH + 5
    for i in range(count):
        root = f"subtree: {{tree: c{i + 1}.yaml}}" if i < count - 1 else "check: {expr: 'true'}"
        write(tmp_path, f"c{i}.yaml", f"tree: c{i}\nroot: {{{root}}}\n")
    found = problems(pathlib.Path("c0.yaml"))
    last = limits.MAX_INCLUDE_DEPTH - 1  # c0 includes c1 ... c31, whose include is refused
    assert found == [
        f"c{last}.yaml:2:24: root.subtree.tree: subtrees nested more than "
        f"{limits.MAX_INCLUDE_DEPTH} deep (split the tree into smaller ones; "
        f"included from c{last - 1}.yaml:2)"
    ]


def test_a_deep_tree_gets_a_depth_error_not_a_recursion_error(tmp_path):
    depth = 100  # YAML nesting 200: within its bound; ~250 used to raise RecursionError
    text = "tree: deep\nroot: " + "{inverter: {child: " * depth + "{check: {expr: 'true'}}"
    text += "}}" * depth + "\n"
    found = problems(write(tmp_path, "deep.yaml", text))
    assert len(found) == 1
    assert f"nodes nested more than {limits.MAX_TREE_DEPTH} levels deep" in found[0]
    assert found[0].startswith("deep.yaml:2:")


def test_a_tree_at_the_depth_bound_still_loads(tmp_path):
    depth = limits.MAX_TREE_DEPTH - 1
    text = "tree: deep\nroot: " + "{inverter: {child: " * depth + "{check: {expr: 'true'}}"
    text += "}}" * depth + "\n"
    load_tree(str(write(tmp_path, "deep.yaml", text)), skills=SKILLS)


def test_node_count_is_bounded(tmp_path, monkeypatch):
    monkeypatch.setattr(limits, "MAX_TREE_NODES", 20)
    children = "".join("      - check: {expr: 'true'}\n" for _ in range(30))
    text = f"tree: wide\nroot:\n  sequence:\n    memory: true\n    children:\n{children}"
    found = problems(write(tmp_path, "wide.yaml", text))
    assert len(found) == 1 and "more than 20 nodes in one tree" in found[0]


def test_file_size_is_checked_before_reading(tmp_path):
    path = write(tmp_path, "huge.yaml", "tree: huge\n# " + "x" * limits.MAX_FILE_BYTES + "\n")
    found = validate_files([str(path)], skills=SKILLS)
    assert len(found) == 1
    assert f"a tree file has at most {limits.MAX_FILE_BYTES}" in found[0].message


def test_a_5000_digit_integer_is_a_located_error(tmp_path):
    text = "tree: big\nroot:\n  retry:\n    attempts: " + "9" * 5000 + "\n"
    text += "    child: {check: {expr: 'true'}}\n"
    found = problems(write(tmp_path, "big.yaml", text))
    assert found[0].startswith("big.yaml:4:15: root.retry.attempts: an integer of 5000")


HEAD = "tree: e\nblackboard: {n: {type: int, default: 1}}\n"


@pytest.mark.parametrize(
    ("expr", "column", "message"),
    [
        ("(" * 200 + "n" + ")" * 200, 1 + 32, "nested more than 32 levels deep"),
        ("not " * 200 + "n", 1 + 4 * 32, "nested more than 32 levels deep"),
        ("n == " + "9" * 5000, 6, "an integer literal of 5000 digits; at most 64"),
    ],
)
def test_hostile_expressions_are_located_errors(tmp_path, expr, column, message):
    found = problems(write(tmp_path, "e.yaml", HEAD + f"root: {{check: {{expr: '{expr}'}}}}\n"))
    assert len(found) == 1
    # the scalar's quote is at column 22: the error points into the expression
    assert found[0].startswith(f"e.yaml:3:{22 + column}: root.check.expr: bad expression")
    assert message in found[0]


def test_a_1000_term_or_loads_and_evaluates(tmp_path):
    expr = " or ".join(["n == 5"] * 999 + ["n == 1"])
    text = HEAD + f"root: {{check: {{expr: '{expr}'}}}}\n"
    tree = load_tree(str(write(tmp_path, "e.yaml", text)), skills=SKILLS)
    tree.root.tick_once()
    assert tree.root.status == py_trees.common.Status.SUCCESS
    assert evaluate(expr, {"n": 1}) is True and evaluate(expr, {"n": 2}) is False
    assert evaluate(" and ".join(["n > 0"] * 1000), {"n": 1}) is True
