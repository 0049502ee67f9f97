"""Building py_trees behaviours from checked YAML, collecting every error on the way.

Each node kind has one method here (``_sequence``, ``_gate``, ...). A method returns the
behaviour, or ``None`` after reporting why; parents keep building their other children so that
one load reports all problems. The caller raises if anything was reported, so a half-built tree
never escapes.

The build is bounded (:mod:`tracer_bt.loader.limits`): past the deepest nesting, the most nodes
or subtree uses, one diagnostic says which bound was passed and the build stops there.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import py_trees

from tracer_bt.blackboard import TypedBlackboard
from tracer_bt.errors import did_you_mean
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.expressions import compile_check
from tracer_bt.loader.fields import MISSING, describe, quote_hint, read_fields
from tracer_bt.loader.limits import BuildBudget
from tracer_bt.loader.resolve import resolve_subtree
from tracer_bt.loader.schema import NODE_KINDS
from tracer_bt.loader.scope import Scope
from tracer_bt.loader.siblings import check_explicit_names, number_derived_names
from tracer_bt.loader.skills import build_skill
from tracer_bt.loader.yamlpos import Mark, YMap
from tracer_bt.skill import Skill
from tracer_bt.tacot import Ask, Feedback, Gate, make_layer

__all__ = ["NodeBuilder"]

Behaviour = py_trees.behaviour.Behaviour
#: A node's fields as :func:`~tracer_bt.loader.fields.read_fields` returns them.
Fields = dict[str, Any]
_PARALLEL: dict[str, Callable[[bool], py_trees.common.ParallelPolicy.Base]] = {
    "success_on_all": lambda sync: py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=sync),
    "success_on_one": lambda sync: py_trees.common.ParallelPolicy.SuccessOnOne(),
}
_ONESHOT = {
    "on_completion": py_trees.common.OneShotPolicy.ON_COMPLETION,
    "on_successful_completion": py_trees.common.OneShotPolicy.ON_SUCCESSFUL_COMPLETION,
}


class NodeBuilder:
    """Turns node mappings into behaviours for one load.

    Args:
        skills: registered skill classes by name.
        out: where problems go.
        board: the blackboard shared by the tree and all its subtrees.
        include: builds a subtree file: ``include(path, params, marks, site, chain) -> root``.
    """

    def __init__(
        self,
        skills: Mapping[str, type[Skill[Any]]],
        out: Collector,
        board: TypedBlackboard,
        include: Callable[..., Behaviour | None],
    ):
        self.skills = skills
        self.out = out
        self.board = board
        self.include = include
        self.budget = BuildBudget(out)

    # ------------------------------------------------------------------ dispatch
    def node(self, value: Any, mark: Mark | None, path: str, scope: Scope) -> Behaviour | None:
        """Build one node (a mapping with exactly one key, its kind), within the bounds."""
        if not self.budget.enter(mark, path):
            return None
        try:
            return self._node(value, mark, path, scope)
        finally:
            self.budget.leave()

    def _node(self, value: Any, mark: Mark | None, path: str, scope: Scope) -> Behaviour | None:
        if not isinstance(value, YMap) or len(value) != 1:
            kinds = [k for k in value if k in NODE_KINDS] if isinstance(value, YMap) else []
            hint = "kinds: " + ", ".join(NODE_KINDS)
            if kinds and len(value) > 1:
                hint = f"indent the other keys under '{kinds[0]}:' (they are its fields)"
            message = "expected a node (a mapping with one key, the node kind)"
            self.out.error(mark, path, f"{message}, got {describe(value)}", hint)
            return None
        kind = next(iter(value))
        where = f"{path}.{kind}" if path else str(kind)
        if kind not in NODE_KINDS:
            hint = did_you_mean(str(kind), NODE_KINDS) or "kinds: " + ", ".join(NODE_KINDS)
            self.out.error(value.key_marks[kind], where, f"unknown node kind {kind!r}", hint)
            return None
        body = value[kind]
        if not isinstance(body, YMap):
            self.out.error(
                value.marks[kind],
                where,
                f"expected the fields of a {kind} node, got {describe(body)}",
                "fields: " + ", ".join(NODE_KINDS[kind]),
            )
            return None
        article = "an" if kind[0] in "aeiou" else "a"
        fields = read_fields(NODE_KINDS[kind], body, where, self.out, f"{article} {kind} node")
        if fields.get("name") is MISSING:  # reported (``name: 5``); build on to find the rest
            fields["name"] = None
        build: Callable[[Fields, YMap, str, Scope], Behaviour | None] = getattr(self, f"_{kind}")
        return build(fields, body, where, scope)

    # ------------------------------------------------------------------ helpers
    def _children(
        self, fields: Fields, body: YMap, path: str, scope: Scope
    ) -> list[Behaviour] | None:
        items = fields["children"]
        if items is MISSING:
            return None
        built = [
            self.node(item, items.marks[i], f"{path}.children[{i}]", scope)
            for i, item in enumerate(items)
        ]
        explicit = check_explicit_names(items, built, path, self.out)
        if any(child is None for child in built):
            return None
        number_derived_names(items, built, explicit)  # type: ignore[arg-type]
        return built  # type: ignore[return-value]

    def _condition(
        self, value: Any, body: YMap, field: str, path: str, scope: Scope
    ) -> Behaviour | None:
        """An ``expr_or_node`` field: a string becomes a Check leaf, a mapping a node."""
        if value is MISSING:
            return None
        if isinstance(value, str):
            return compile_check(
                value, body.marks[field], f"{path}.{field}", scope, self.board, self.out
            )
        if isinstance(value, YMap):
            return self.node(value, body.marks[field], f"{path}.{field}", scope)
        self.out.error(
            body.marks[field],
            f"{path}.{field}",
            f"expected an expression string or a node, got {describe(value)}",
            quote_hint(value, body.marks[field]),
        )
        return None

    # ------------------------------------------------------------------ composites
    def _sequence(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        return self._memory_composite(py_trees.composites.Sequence, f, body, path, scope)

    def _selector(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        return self._memory_composite(py_trees.composites.Selector, f, body, path, scope)

    def _memory_composite(
        self,
        cls: type[py_trees.composites.Sequence | py_trees.composites.Selector],
        f: Fields,
        body: YMap,
        path: str,
        scope: Scope,
    ) -> Behaviour | None:
        children = self._children(f, body, path, scope)
        if children is None or f["memory"] is MISSING:
            return None
        return cls(f["name"] or cls.__name__.lower(), memory=f["memory"], children=children)

    def _parallel(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        children = self._children(f, body, path, scope)
        if children is None or MISSING in (f["policy"], f["synchronise"]):
            return None
        policy = _PARALLEL[f["policy"]](f["synchronise"])
        return py_trees.composites.Parallel(
            f["name"] or "parallel", policy=policy, children=children
        )

    def _layer(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        children = self._children(f, body, path, scope)
        if children is None or MISSING in (f["kind"], f["composite"], f["memory"]):
            return None
        name = f["name"] or f"{f['kind']} layer"
        return make_layer(name, f["kind"], children, composite=f["composite"], memory=f["memory"])

    # ------------------------------------------------------------------ TA-CoT
    def _gate(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        condition = self._condition(f["condition"], body, "condition", path, scope)
        branch = self._node_field(f, body, "branch", path, scope)
        if condition is None or branch is None:
            return None
        return Gate(f["name"] or f"gate: {condition.name}", condition, branch)

    def _feedback(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        verify = self._condition(f["verify"], body, "verify", path, scope)
        act = self._node_field(f, body, "act", path, scope)
        if verify is None or act is None or f["max_attempts"] is MISSING:
            return None
        default = f"feedback: {verify.name}"
        return Feedback(f["name"] or default, verify, act, max_attempts=f["max_attempts"])

    def _ask(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        key, answers = f["key"], f["answers"]
        ok = MISSING not in (key, answers, f["question"])
        if isinstance(key, str) and key not in scope.keys:
            hint = (
                did_you_mean(key, scope.keys) or f"declared keys: {', '.join(scope.keys) or 'none'}"
            )
            self.out.error(
                body.marks["key"], f"{path}.key", f"blackboard key {key!r} is not declared", hint
            )
            ok = False
        elif isinstance(key, str):
            spec = scope.keys[key]
            if spec.type not in ("str", "any"):
                self.out.error(
                    body.marks["key"],
                    f"{path}.key",
                    f"key {key!r} is declared {spec.type}; an ask writes a str answer",
                )
                ok = False
            elif spec.enum is not None and answers is not MISSING:
                for i, answer in enumerate(answers):
                    if answer not in spec.enum:
                        hint = did_you_mean(answer, map(str, spec.enum))
                        self.out.error(
                            answers.marks[i],
                            f"{path}.answers[{i}]",
                            f"answer {answer!r} is not in the enum of key {key!r}",
                            hint,
                        )
                        ok = False
        if not ok:
            return None
        return Ask(f["name"] or f"ask {key}", f["question"], answers, key, self.board)

    def _check(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        if f["expr"] is MISSING:
            return None
        return compile_check(
            f["expr"], body.marks["expr"], f"{path}.expr", scope, self.board, self.out, f["name"]
        )

    # ------------------------------------------------------------------ leaves and includes
    def _skill(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        if MISSING in (f["skill"], f["params"]):
            return None
        return build_skill(f["skill"], f["name"], f["params"], body, path, self.skills, self.out)

    def _subtree(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        reference, params = f["tree"], f["params"]
        if MISSING in (reference, params):
            return None
        target, problem = resolve_subtree(reference, scope.path)
        if target is None:
            self.out.error(body.marks["tree"], f"{path}.tree", problem)
            return None
        if target in scope.chain:
            names = [p.name for p in (*scope.chain[scope.chain.index(target) :], target)]
            self.out.error(
                body.marks["tree"],
                f"{path}.tree",
                "include cycle: " + " -> ".join(names),
                "a tree cannot include itself, directly or through its subtrees",
            )
            return None
        if not self.budget.include(len(scope.chain), body.marks["tree"], f"{path}.tree"):
            return None
        site = (self.out.file, body.marks.get("params", body.mark), f"{path}.params")
        root = self.include(target, params, getattr(params, "marks", {}), site, scope.chain)
        if root is not None and f["name"]:
            root.name = f["name"]
        return root

    def _retry(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        child = self._child(f, body, path, scope)
        if child is None or f["attempts"] is MISSING:
            return None
        return py_trees.decorators.Retry(
            f["name"] or f"retry x{f['attempts']}", child, num_failures=f["attempts"]
        )

    def _timeout(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        child = self._child(f, body, path, scope)
        if child is None or f["seconds"] is MISSING:
            return None
        seconds = float(f["seconds"])
        return py_trees.decorators.Timeout(
            f["name"] or f"timeout {seconds:g} s", child, duration=seconds
        )

    def _inverter(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        child = self._child(f, body, path, scope)
        return (
            None if child is None else py_trees.decorators.Inverter(f["name"] or "inverter", child)
        )

    def _oneshot(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        child = self._child(f, body, path, scope)
        if child is None or f["policy"] is MISSING:
            return None
        return py_trees.decorators.OneShot(
            f["name"] or "oneshot", child, policy=_ONESHOT[f["policy"]]
        )

    def _child(self, f: Fields, body: YMap, path: str, scope: Scope) -> Behaviour | None:
        return self._node_field(f, body, "child", path, scope)

    def _node_field(
        self, f: Fields, body: YMap, field: str, path: str, scope: Scope
    ) -> Behaviour | None:
        """The node under ``field`` (``branch``, ``act``, ``child``); ``None`` if missing or bad."""
        if f[field] is MISSING:
            return None
        return self.node(f[field], body.marks[field], f"{path}.{field}", scope)
