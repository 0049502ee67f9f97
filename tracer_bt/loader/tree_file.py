"""One tree file's top level: its name, params, blackboard declarations, task and root node.

Read once per file and load (a subtree included twice is parsed once); binding params and
building nodes happen per include in :mod:`tracer_bt.loader.builder`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from tracer_bt.blackboard import KEY_TYPES, KeySpec
from tracer_bt.errors import did_you_mean
from tracer_bt.inject import FaultSpec, InjectError, parse_fault
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.fields import MISSING, describe, read_fields
from tracer_bt.loader.schema import DECLARATION_FIELDS, FILE_FIELDS, TASK_FIELDS
from tracer_bt.loader.yamlpos import Mark, YMap
from tracer_bt.vocabulary import MEASURE_NAMES, OBJECT_NAMES, OBJECT_SPECS

__all__ = ["OBJECTS", "TreeFile", "read_tree_file"]

#: The 15 AGDDO15 objects a task may name (the vocabulary's, re-exported for the loader's users).
OBJECTS: tuple[str, ...] = OBJECT_NAMES
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass
class TreeFile:
    """The checked top level of one file (``root`` still raw YAML)."""

    display: str  # the path as diagnostics name it
    name: str
    description: str
    params: dict[str, KeySpec] = field(default_factory=dict)
    required_params: set[str] = field(default_factory=set)
    keys: dict[str, KeySpec] = field(default_factory=dict)
    key_marks: dict[str, Mark] = field(default_factory=dict)
    task: dict[str, Any] | None = None
    faults: list[FaultSpec] = field(default_factory=list)  # tracer_bt.inject
    root: Any = MISSING
    root_mark: Mark | None = None
    mark: Mark = Mark(1, 1)
    has_dollar: bool = True  # the text holds a '$': root strings need param substitution


def _declarations(
    section: Any, where: str, out: Collector, params: bool
) -> dict[str, tuple[KeySpec, bool, Mark]]:
    """``{name: (spec, has_default, mark)}`` of a ``params`` or ``blackboard`` section."""
    found: dict[str, tuple[KeySpec, bool, Mark]] = {}
    if not isinstance(section, YMap):
        return found
    for name, decl in section.items():
        path, mark = f"{where}.{name}", section.key_marks[name]
        if not isinstance(name, str) or not _IDENTIFIER.match(name):
            out.error(mark, path, f"{name!r} is not a valid name", "use letters, digits and '_'")
            continue
        # a declaration with errors still declares its name (type any), so that the uses of
        # the name do not add "unknown name" errors on top of the one that matters
        found[name] = (KeySpec(name, "any"), True, mark)
        if not isinstance(decl, YMap):
            kind = decl if isinstance(decl, str) and decl in KEY_TYPES else "str"
            hint = f"write {{type: {kind}, default: null}}"
            out.error(
                section.marks[name],
                path,
                f"expected a declaration mapping, got {describe(decl)}",
                hint,
            )
            continue
        what = "a param declaration" if params else "a blackboard key declaration"
        values = read_fields(DECLARATION_FIELDS, decl, path, out, what)
        if MISSING in values.values():
            continue
        enum = values["enum"]
        if enum is not None and not (isinstance(enum, list) and enum):
            out.error(
                decl.marks["enum"],
                f"{path}.enum",
                f"expected a non-empty list, got {describe(enum)}",
            )
            continue
        spec = KeySpec(
            name,
            values["type"],
            values["default"],
            tuple(enum) if enum else None,
            values["description"],
        )
        problem = spec.problem(spec.default)
        if problem:
            out.error(
                decl.marks.get("default", decl.mark), f"{path}.default", f"the default: {problem}"
            )
            continue
        for i, option in enumerate(spec.enum or ()):
            problem = KeySpec(name, spec.type).problem(option)
            if problem:
                out.error(decl.marks["enum"], f"{path}.enum[{i}]", f"enum value: {problem}")
        found[name] = (spec, "default" in decl, mark)
    return found


def _check_task(obj: Any, success: Any, task: YMap, out: Collector) -> None:
    """``task.object`` is a vocabulary object; ``task.success`` a measure that applies to it."""
    if isinstance(obj, str) and obj not in OBJECTS:
        out.error(
            task.marks["object"],
            "task.object",
            f"unknown object {obj!r}; AGDDO15 objects: {', '.join(OBJECTS)}",
            did_you_mean(obj, OBJECTS),
        )
        obj = None
    if not isinstance(success, str):
        return
    if success not in MEASURE_NAMES:
        out.error(
            task.marks["success"],
            "task.success",
            f"unknown measure {success!r}; measures: {', '.join(MEASURE_NAMES)}",
            did_you_mean(success, MEASURE_NAMES),
        )
    elif isinstance(obj, str) and success not in (measures := OBJECT_SPECS[obj].measures):
        out.error(
            task.marks["success"],
            "task.success",
            f"the measure {success!r} does not apply to {obj!r} (its measures: "
            f"{', '.join(measures)})",
            f"did you mean {OBJECT_SPECS[obj].success!r}?",
        )


def read_tree_file(document: Any, display: str, out: Collector) -> TreeFile | None:
    """Check the top level of a composed document; ``None`` when it is not a mapping at all."""
    if not isinstance(document, YMap):
        out.error(
            getattr(document, "mark", Mark(1, 1)),
            "",
            f"a tree file is a mapping, got {describe(document)}",
            "start with 'tree: <name>' and 'root:'",
        )
        return None
    values = read_fields(FILE_FIELDS, document, "", out, "a tree file")
    name = values["tree"]
    if name is not MISSING and not _IDENTIFIER.match(name):
        out.error(
            document.marks["tree"],
            "tree",
            f"the tree name {name!r} is not an identifier",
            "use letters, digits and '_'",
        )
    tree = TreeFile(
        display,
        name if isinstance(name, str) else "tree",
        values["description"] if isinstance(values["description"], str) else "",
        mark=document.mark,
    )
    for pname, (spec, has_default, _) in _declarations(
        values["params"], "params", out, True
    ).items():
        tree.params[pname] = spec
        if not has_default:
            tree.required_params.add(pname)
    for kname, (spec, _, mark) in _declarations(
        values["blackboard"], "blackboard", out, False
    ).items():
        if kname in tree.params:
            out.error(
                mark,
                f"blackboard.{kname}",
                f"{kname!r} is both a param and a blackboard key",
                "rename one of them",
            )
        tree.keys[kname] = spec
        tree.key_marks[kname] = mark
    task = values["task"]
    if isinstance(task, YMap):
        fields = read_fields(TASK_FIELDS, task, "task", out, "task")
        _check_task(fields["object"], fields["success"], task, out)
        tree.task = {k: (v if v is not MISSING else None) for k, v in fields.items()}
    elif task is not None and task is not MISSING:
        out.error(document.marks["task"], "task", f"expected a mapping, got {describe(task)}")
    for i, text in enumerate(values["faults"] if isinstance(values["faults"], list) else ()):
        try:
            tree.faults.append(parse_fault(text, ""))
        except InjectError as exc:
            out.error(document.marks["faults"], f"faults[{i}]", str(exc))
    tree.root = values["root"]
    tree.root_mark = document.marks.get("root")
    return tree
