"""The layers hold: read every module's imports (ast) and check which way they point.

- the core (``tracer_bt/`` itself) imports none of ``tracer_bt.skills``, ``tracer_bt.perception``
  or ``tracer_bt.robots`` anywhere (it reaches them through entry points only);
- ``robots`` and ``perception`` never import ``tracer_bt.skills``;
- the core imports ``torch``, ``mujoco`` and ``pinocchio`` nowhere at module level (a function
  may, when it is called; ``if TYPE_CHECKING:`` blocks are free).

``importlib.import_module("...")`` with a literal name counts as an import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
OUTER = ("tracer_bt.skills", "tracer_bt.perception", "tracer_bt.robots")
HEAVY = ("torch", "mujoco", "pinocchio")


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _resolve(module: str | None, level: int, package: str) -> str:
    """The absolute name of ``from <level dots><module> import ...`` inside ``package``."""
    if level == 0:
        return module or ""
    base = package.split(".")[: len(package.split(".")) - (level - 1)]
    return ".".join([*base, module] if module else base)


def imports(path: Path, package: str) -> list[tuple[int, str, bool]]:
    """``(line, imported module, at module level)`` for every import in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found: list[tuple[int, str, bool]] = []

    def visit(node: ast.AST, top: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                for stmt in child.orelse:
                    visit_stmt(stmt, top)
                continue
            visit_stmt(child, top)

    def visit_stmt(child: ast.AST, top: bool) -> None:
        if isinstance(child, ast.Import):
            found.extend((child.lineno, alias.name, top) for alias in child.names)
        elif isinstance(child, ast.ImportFrom):
            name = _resolve(child.module, child.level, package)
            found.append((child.lineno, name, top))
            # `from tracer_bt import robots` imports the subpackage itself
            found.extend((child.lineno, f"{name}.{a.name}", top) for a in child.names)
        elif isinstance(child, ast.Call) and _literal_import(child):
            found.append((child.lineno, child.args[0].value, top))
        inner = top and not isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)
        visit(child, inner)

    visit(tree, True)
    return found


def _literal_import(call: ast.Call) -> bool:
    func = call.func
    name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
    return (
        name == "import_module"
        and bool(call.args)
        and isinstance(call.args[0], ast.Constant)
        and isinstance(call.args[0].value, str)
    )


def _within(name: str, prefixes: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def modules(folder: str, package: str) -> list[tuple[Path, str]]:
    """Every ``.py`` file below ``ROOT/folder`` with the package it is a module of."""
    out = []
    for path in sorted((ROOT / folder).rglob("*.py")):
        parts = path.relative_to(ROOT / folder).with_suffix("").parts
        out.append((path, ".".join([package, *parts[:-1]])))
    return out


def violations(folder: str, package: str, banned: tuple[str, ...], top_only: bool) -> list[str]:
    return [
        f"{path.relative_to(ROOT)}:{line}: imports {name}"
        for path, pkg in modules(folder, package)
        for line, name, top in imports(path, pkg)
        if _within(name, banned) and (top or not top_only)
    ]


def test_the_core_imports_no_outer_package():
    assert violations("tracer_bt", "tracer_bt", OUTER, top_only=False) == []


def test_robots_and_perception_import_no_skills():
    banned = ("tracer_bt.skills",)
    found = violations("robots", "tracer_bt.robots", banned, top_only=False)
    found += violations("perception", "tracer_bt.perception", banned, top_only=False)
    assert found == []


def test_the_core_imports_no_heavy_library_at_module_level():
    assert violations("tracer_bt", "tracer_bt", HEAVY, top_only=True) == []


SAMPLE = """
import numpy
from typing import TYPE_CHECKING
import mujoco.viewer
from . import robots
if TYPE_CHECKING:
    import torch
else:
    import pinocchio
try:
    from tracer_bt.skills.pick_place import PickPlace
except ImportError:
    pass

def later():
    import torch
    importlib.import_module("tracer_bt.perception.oracle")

class K:
    import mujoco
"""


@pytest.mark.parametrize(
    ("banned", "top_only", "expected"),
    [
        (HEAVY, True, [(4, "mujoco.viewer"), (9, "pinocchio"), (20, "mujoco")]),
        (HEAVY, False, [(4, "mujoco.viewer"), (9, "pinocchio"), (16, "torch"), (20, "mujoco")]),
        (
            OUTER,
            False,
            [
                (5, "tracer_bt.robots"),
                (11, "tracer_bt.skills.pick_place"),
                (11, "tracer_bt.skills.pick_place.PickPlace"),
                (17, "tracer_bt.perception.oracle"),
            ],
        ),
    ],
)
def test_the_checker_sees_every_kind_of_import(tmp_path, banned, top_only, expected):
    """What the checker must catch: plain, dotted, relative, guarded, lazy, class-level."""
    sample = tmp_path / "sample.py"
    sample.write_text(SAMPLE)
    found = [
        (line, name)
        for line, name, top in imports(sample, "tracer_bt")
        if _within(name, banned) and (top or not top_only)
    ]
    assert found == expected
