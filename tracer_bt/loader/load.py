"""One load of a tree: read the files, bind params, declare keys, build nodes, then all or nothing.

:func:`load_tree` raises :class:`~tracer_bt.errors.TreeLoadError` with every diagnostic of the
file and of the files it includes; :func:`validate_files` returns them instead.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import pathlib
import re
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import py_trees

from tracer_bt.blackboard import KeySpec, TypedBlackboard
from tracer_bt.errors import Diagnostic, TreeLoadError, did_you_mean
from tracer_bt.inject import FaultSpec
from tracer_bt.loader.builder import NodeBuilder
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.fields import MISSING
from tracer_bt.loader.limits import MAX_FILE_BYTES
from tracer_bt.loader.resolve import find_tree
from tracer_bt.loader.scope import Scope
from tracer_bt.loader.skills import default_skills
from tracer_bt.loader.substitute import substitute
from tracer_bt.loader.tree_file import TreeFile, read_tree_file
from tracer_bt.loader.yamlpos import Mark, compose
from tracer_bt.skill import Skill

__all__ = [
    "LoadedTree",
    "TaskInfo",
    "default_skills",
    "expand_paths",
    "load_tree",
    "validate_files",
]


log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TaskInfo:
    """A tree's ``task:`` section: the object ``run`` builds, the measure that decides success."""

    tree: str
    object: str | None
    success: str | None


@dataclass
class LoadedTree:
    """A built tree and what was declared with it.

    Attributes:
        name: the file's ``tree:`` name.
        root: the root behaviour (subtrees already inlined).
        blackboard: every declared key (of the tree and its subtrees).
        task: the ``task:`` section, or ``None``.
        files: every file read, the tree's own first.
        description: the file's ``description:``.
        store: the typed blackboard over those keys (defaults already written).
        params: the bound param values of the top tree.
        faults: the top file's ``faults:`` (what ``tracer-bt run`` injects).
    """

    name: str
    root: py_trees.behaviour.Behaviour
    blackboard: dict[str, KeySpec]
    task: TaskInfo | None
    files: list[pathlib.Path]
    description: str
    store: TypedBlackboard | None = None
    params: dict[str, Any] = field(default_factory=dict)
    faults: tuple[FaultSpec, ...] = ()


def _placeholder(spec: KeySpec) -> Any:
    """A valid stand-in for a missing or bad param, so its uses do not repeat the error."""
    if spec.enum:
        return spec.enum[0]
    return {"str": "", "int": 0, "float": 0.0, "bool": False, "list": [], "dict": {}}.get(spec.type)


def _display(path: pathlib.Path) -> str:
    relative = os.path.relpath(path)
    return path.as_posix() if relative.startswith("..") else relative


class _Load:
    """The state of one load: diagnostics, the shared blackboard, parsed files."""

    def __init__(self, skills: Mapping[str, type[Skill[Any]]]):
        self.out = Collector("")
        self.board = TypedBlackboard({})
        self.parsed: dict[pathlib.Path, TreeFile | None] = {}
        self.files: list[pathlib.Path] = []
        self.builder = NodeBuilder(skills, self.out, self.board, self.include)

    def read(self, path: pathlib.Path, display: str) -> TreeFile | None:
        key = path.resolve()
        if key not in self.parsed:
            self.files.append(path)
            self.out.file = display
            try:
                size = path.stat().st_size
                if size > MAX_FILE_BYTES:  # checked before reading: a tree file is untrusted
                    message = f"the file has {size} bytes; a tree file has at most {MAX_FILE_BYTES}"
                    self.out.error(None, "", message, "split it into subtrees")
                    self.parsed[key] = None
                    return None
                text = path.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                self.out.error(None, "", f"cannot read the file: {exc}")
                self.parsed[key] = None
                return None
            document, problems = compose(text, display)
            self.out.extend(problems)
            tree = None if document is None else read_tree_file(document, display, self.out)
            if tree is not None:
                tree.has_dollar = "$" in text
            self.parsed[key] = tree
        return self.parsed[key]

    def bind(
        self,
        tree: TreeFile,
        given: Mapping[str, Any],
        marks: Mapping[Any, Mark],
        site: tuple[str, Mark | None, str],
    ) -> dict[str, Any]:
        """Param values for one use of ``tree``; problems are reported at the using site."""
        file, mark, where = site
        values: dict[str, Any] = {}
        for name, spec in tree.params.items():
            if name in given:
                problem = spec.problem(given[name])
                if problem:
                    self.out.error(
                        marks.get(name, mark),
                        f"{where}.{name}",
                        f"param of tree {tree.name!r}: {problem}",
                        file=file,
                    )
                values[name] = _placeholder(spec) if problem else given[name]
            elif name in tree.required_params:
                self.out.error(
                    mark,
                    where,
                    f"tree {tree.name!r} needs the param {name!r} ({spec.type})",
                    file=file,
                )
                values[name] = _placeholder(spec)
            else:
                values[name] = spec.default
        for name in given:
            if name not in tree.params:
                hint = did_you_mean(str(name), tree.params) or (
                    f"its params: {', '.join(tree.params)}"
                    if tree.params
                    else "it declares no params"
                )
                self.out.error(
                    marks.get(name, mark),
                    f"{where}.{name}",
                    f"tree {tree.name!r} has no param {name!r}",
                    hint,
                    file=file,
                )
        return values

    def build(
        self,
        path: pathlib.Path,
        display: str,
        given: Mapping[str, Any],
        marks: Mapping[Any, Mark],
        site: tuple[str, Mark | None, str] | None,
        chain: tuple[pathlib.Path, ...],
    ) -> tuple[TreeFile | None, py_trees.behaviour.Behaviour | None, dict[str, Any]]:
        previous = self.out.file
        tree = self.read(path, display)
        if tree is None:
            self.out.file = previous
            return None, None, {}
        values = self.bind(tree, given, marks, site or (display, Mark(1, 1), "params"))
        self.out.file = display
        for name, spec in tree.keys.items():
            conflict = self.board.declare(spec)
            if conflict is not None:
                self.out.error(
                    tree.key_marks[name],
                    f"blackboard.{name}",
                    f"key {name!r} is declared differently by another file of this tree "
                    f"(type {conflict.type}, enum {conflict.enum and list(conflict.enum)})",
                    "declare the same type and enum everywhere",
                )
        scope = Scope(path.resolve(), tree.keys, values, (*chain, path.resolve()))
        root = None
        if tree.root is not MISSING:
            bound = tree.root
            if tree.has_dollar:
                bound = substitute(bound, values, tree.root_mark or Mark(0, 0), "root", self.out)
            root = self.builder.node(bound, tree.root_mark, "root", scope)
        self.out.file = previous
        return tree, root, values

    def include(
        self,
        target: pathlib.Path,
        params: Mapping[str, Any],
        marks: Mapping[Any, Mark],
        site: tuple[str, Mark | None, str],
        chain: tuple[pathlib.Path, ...],
    ) -> py_trees.behaviour.Behaviour | None:
        """Build an included file; its problems say where it was included from."""
        display, first = _display(target), len(self.out.diagnostics)
        _, root, _ = self.build(target, display, params, marks, site, chain)
        file, mark, _ = site
        where = f"included from {file}:{mark.line if mark else 0}"
        for i in range(first, len(self.out.diagnostics)):
            d = self.out.diagnostics[i]
            if d.file == display and "included from" not in d.hint:
                hint = f"{d.hint}; {where}" if d.hint else where
                self.out.diagnostics[i] = dataclasses.replace(d, hint=hint)
        return root


def _run(
    path: pathlib.Path,
    display: str,
    params: Mapping[str, Any] | None,
    skills: Mapping[str, type[Skill[Any]]] | None,
) -> tuple[_Load, Any]:
    load = _Load(default_skills() if skills is None else skills)
    result = load.build(path, display, dict(params or {}), {}, None, ())
    return load, result


def load_tree(
    name_or_path: str,
    *,
    params: dict[str, Any] | None = None,
    skills: Mapping[str, type[Skill[Any]]] | None = None,
) -> LoadedTree:
    """Load and build a tree file (by path or installed name), all or nothing.

    Args:
        name_or_path: a file path, or an installed tree's name (``fold_hoodie``).
        params: values for the tree's declared ``params``.
        skills: skill classes by name (default: :func:`default_skills`).

    Raises:
        TreeLoadError: with every diagnostic of the tree and its subtrees.
    """
    path = find_tree(name_or_path)
    if path.suffix.lower() == ".xml":
        return _load_xml(path, params, skills)
    display = name_or_path if path == pathlib.Path(name_or_path) else _display(path)
    started = time.perf_counter()
    load, (tree, root, values) = _run(path, display, params, skills)
    problems = load.out.unique()
    log.debug(
        "loaded %s: %d file(s), %d node(s), %d problem(s) in %.1f ms",
        display, len(load.files), load.builder.budget.nodes, len(problems),
        1000 * (time.perf_counter() - started),
    )  # fmt: skip
    if problems or tree is None or root is None:
        load.board.release()  # all or nothing: a failed load leaves no blackboard client behind
        raise TreeLoadError(problems or [Diagnostic(display, 0, 0, "", "the tree did not build")])
    load.board.reset()
    task = None
    if tree.task is not None:
        task = TaskInfo(tree.name, tree.task.get("object"), tree.task.get("success"))
    return LoadedTree(
        tree.name,
        root,
        dict(load.board.specs),
        task,
        list(load.files),
        tree.description,
        load.board,
        values,
        faults=tuple(tree.faults),
    )


def _load_xml(
    path: pathlib.Path,
    params: dict[str, Any] | None,
    skills: Mapping[str, type[Skill[Any]]] | None,
) -> LoadedTree:
    """A BehaviorTree.CPP v4 file: imported into a scratch folder, then loaded from there."""
    import tempfile

    from tracer_bt.btcpp import import_xml

    with tempfile.TemporaryDirectory(prefix="tracer-bt-xml-") as scratch:
        written = import_xml(path, pathlib.Path(scratch) / f"{path.stem}.yaml")
        try:
            return load_tree(str(written[0]), params=params, skills=skills)
        except TreeLoadError as exc:
            # Name the XML, not the scratch files: "hoodie.xml[tacot.yaml]:169:43: ..."
            scratch_name = re.compile(
                re.escape(scratch)
                + r"/([^/:\s]+)|\S*"
                + re.escape(pathlib.Path(scratch).name)
                + r"/([^/:\s]+)"
            )

            def where(text: str) -> str:
                return scratch_name.sub(lambda m: f"{path}[{m.group(1) or m.group(2)}]", text)

            raise TreeLoadError(
                [
                    dataclasses.replace(
                        d, file=where(d.file), message=where(d.message), hint=where(d.hint)
                    )
                    for d in exc.diagnostics
                ]
            ) from None


def expand_paths(paths: Sequence[str]) -> list[str]:
    """``paths`` with each folder replaced by the ``*.yaml`` / ``*.yml`` files below it."""
    expanded: list[str] = []
    for name in paths:
        folder = pathlib.Path(name)
        if folder.is_dir():
            files = sorted(p for p in folder.rglob("*") if p.suffix in (".yaml", ".yml"))
            expanded.extend(str(p) for p in files)
        else:
            expanded.append(name)
    return expanded


def validate_files(
    paths: Sequence[str], *, skills: Mapping[str, type[Skill[Any]]] | None = None
) -> list[Diagnostic]:
    """Every diagnostic of every file (an empty list: all of them load).

    Args:
        paths: files, installed tree names, or folders (every ``*.yaml`` / ``*.yml`` below them).
        skills: skill classes by name (default: the registered ones).
    """
    found: list[Diagnostic] = []
    for name in expand_paths(paths):
        try:
            path = find_tree(name)
        except TreeLoadError as exc:
            found.extend(exc.diagnostics)
            continue
        if path.suffix.lower() == ".xml":  # BehaviorTree.CPP: checked as the YAML it imports to
            from tracer_bt.btcpp import XmlImportError

            try:
                store = _load_xml(path, None, skills).store
                if store is not None:  # a loaded tree always has one
                    store.release()
            except TreeLoadError as exc:
                found.extend(exc.diagnostics)
            except XmlImportError as exc:
                found.append(Diagnostic(exc.file, exc.line, 0, "", exc.detail))
            continue
        display = name if path == pathlib.Path(name) else _display(path)
        load, (tree, root, _) = _run(path, display, None, skills)
        load.board.release()  # built only to be checked
        problems = load.out.unique()
        if not problems and (tree is None or root is None):
            problems = [Diagnostic(display, 0, 0, "", "the tree did not build")]
        found.extend(problems)
    return found
