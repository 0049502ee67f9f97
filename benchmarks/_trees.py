"""Generated trees shared by the loader benchmarks (one shape, two builders)."""

from __future__ import annotations

import operator
from dataclasses import dataclass

import py_trees

from tracer_bt.skill import Skill

GROUP_LEAVES = 22  # leaves per group: a group is selector + failing check + sequence + leaves


class Succeed(Skill):
    """A skill that succeeds at once (the cheapest real skill leaf)."""

    @dataclass
    class Params:
        label: str = ""


SKILLS = {"bench_succeed": Succeed}


def groups_for(nodes: int) -> int:
    return max(1, round((nodes - 1) / (GROUP_LEAVES + 3)))


def tree_yaml(nodes: int = 1000) -> str:
    """A tree of about ``nodes`` nodes where every node is ticked on every tick."""
    lines = [
        "tree: bench",
        "blackboard:",
        "  x: {type: int, default: 1}",
        "  mode: {type: str, default: a, enum: [a, b, c]}",
        "root:",
        "  sequence:",
        "    name: root",
        "    memory: false",
        "    children:",
    ]
    for g in range(groups_for(nodes)):
        lines += [
            "      - selector:",
            f"          name: group {g}",
            "          memory: false",
            "          children:",
            "            - check: {expr: x > 5}",
            "            - sequence:",
            "                memory: false",
            "                children:",
        ]
        for i in range(GROUP_LEAVES):
            if i % 2:
                lines.append(
                    "                  - skill: "
                    f"{{name: s{i}, skill: bench_succeed, params: {{label: l{i}}}}}"
                )
            else:
                expr = "x == 1" if i % 4 == 0 else 'mode in ["a", "b"]'
                lines.append(f"                  - check: {{name: c{i}, expr: '{expr}'}}")
    return "\n".join(lines) + "\n"


class ClosureCheck(py_trees.behaviour.Behaviour):
    """The cheapest hand-written check: one closure call (a lower bound for any check leaf)."""

    def __init__(self, name, predicate):
        super().__init__(name)
        self.predicate = predicate

    def update(self):
        return (
            py_trees.common.Status.SUCCESS if self.predicate() else py_trees.common.Status.FAILURE
        )


class Done(py_trees.behaviour.Behaviour):
    """The cheapest hand-written success leaf (py_trees' own Success logs on every tick)."""

    def update(self):
        return py_trees.common.Status.SUCCESS


def tree_direct(nodes: int = 1000, checks: str = "py_trees") -> py_trees.behaviour.Behaviour:
    """The same shape built directly with py_trees.

    Args:
        checks: ``"py_trees"``: py_trees' own CheckBlackboardVariableValue and Success (what a
            py_trees user writes); ``"closure"``: :class:`ClosureCheck` reading the storage dict
            directly and :class:`Done` leaves (a lower bound: the least work a leaf can do).
    """
    storage = py_trees.blackboard.Blackboard.storage
    client = py_trees.blackboard.Client(name="bench-direct")
    for key, value in (("x", 1), ("mode", "a")):
        client.register_key(key=key, access=py_trees.common.Access.WRITE)
        client.set(key, value)

    def check(name, key, op, value):
        if checks == "closure":
            return ClosureCheck(
                name, lambda: (v := storage.get("/" + key)) is not None and op(v, value)
            )
        expression = py_trees.common.ComparisonExpression(variable=key, value=value, operator=op)
        return py_trees.behaviours.CheckBlackboardVariableValue(name=name, check=expression)

    def contained(v, options):
        return v in options

    groups = []
    for g in range(groups_for(nodes)):
        leaves = []
        for i in range(GROUP_LEAVES):
            if i % 2:
                success = Done if checks == "closure" else py_trees.behaviours.Success
                leaves.append(success(name=f"s{i}"))
            elif i % 4 == 0:
                leaves.append(check(f"c{i}", "x", operator.eq, 1))
            else:
                leaves.append(check(f"c{i}", "mode", contained, ("a", "b")))
        body = py_trees.composites.Sequence("sequence", memory=False, children=leaves)
        first = check("x > 5", "x", operator.gt, 5)
        groups.append(
            py_trees.composites.Selector(f"group {g}", memory=False, children=[first, body])
        )
    return py_trees.composites.Sequence("root", memory=False, children=groups)


def count(root: py_trees.behaviour.Behaviour) -> int:
    return sum(1 for _ in root.iterate())
