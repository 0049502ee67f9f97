"""Verbs that live outside the core, found through the ``tracer_bt.verbs`` entry-point group.

Contract of a verb (tracer-bt's own ``scene``, ``abb-stub`` and ``bench`` follow it too)::

    [project.entry-points."tracer_bt.verbs"]
    my-verb = "my_package.cli"        # a module defining:

    HELP: str = "one line for `tracer-bt --help`"
    def add_arguments(parser: argparse.ArgumentParser) -> None: ...
    def main(args: argparse.Namespace) -> int: ...        # the exit code

``tracer-bt --help`` must stay fast, so listing verbs imports none of their modules: ``HELP``
is read from the module's source (a string literal assigned at module level), found on disk
without importing its parent packages. Only the verb that is invoked is imported. A verb whose
module fails to import is a one-line error naming its distribution (exit 2), and breaks no
other verb; a verb that takes a core verb's name is ignored with a warning naming the plug-in.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

from tracer_bt import plugins
from tracer_bt.errors import TracerError

__all__ = ["GROUP", "PluginVerb", "VerbError", "load_verb", "plugin_verbs"]

GROUP = "tracer_bt.verbs"


class VerbError(TracerError):
    """A plug-in verb whose module cannot be imported or breaks the verb contract."""


@dataclass(frozen=True)
class PluginVerb:
    """One verb of the ``tracer_bt.verbs`` group: its name, module, help line and origin."""

    name: str
    module: str
    help: str
    distribution: str


def _module_file(module: str) -> Path | None:
    """The source file of ``module``, found without importing its parent packages.

    ``importlib.util.find_spec("tracer_bt.robots.world.cli")`` would import
    ``tracer_bt.robots.world`` (tens of milliseconds of scene code) just to list a verb; only
    the top package is looked up (``tracer_bt.X`` for the folders installed under tracer_bt's
    namespace), the rest is a file check.
    """
    parts = module.split(".")
    depth = 2 if parts[0] == "tracer_bt" and len(parts) > 1 else 1
    top, rest = ".".join(parts[:depth]), parts[depth:]
    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError):
        return None
    if spec is None:
        return None
    if not rest:
        return Path(spec.origin) if spec.origin and spec.origin.endswith(".py") else None
    for location in spec.submodule_search_locations or ():
        folder = Path(location, *rest[:-1])
        for candidate in (folder / f"{rest[-1]}.py", folder / rest[-1] / "__init__.py"):
            if candidate.is_file():
                return candidate
    return None


def _help_from_source(path: Path) -> str | None:
    """The string literal assigned to ``HELP`` at module level, or ``None``."""
    try:
        tree = ast.parse(path.read_text(encoding="utf-8"))
    except (OSError, SyntaxError, UnicodeDecodeError):
        return None
    for node in tree.body:
        value: ast.expr | None
        if isinstance(node, ast.Assign):
            targets: list[ast.expr] = node.targets
            value = node.value
        elif isinstance(node, ast.AnnAssign):
            targets, value = [node.target], node.value
        else:
            continue
        named = any(isinstance(t, ast.Name) and t.id == "HELP" for t in targets)
        if named and isinstance(value, ast.Constant) and isinstance(value.value, str):
            return " ".join(value.value.split())
    return None


def plugin_verbs(core: set[str] | frozenset[str] = frozenset()) -> dict[str, PluginVerb]:
    """Every installed plug-in verb by name, none of their modules imported.

    Args:
        core: the core's own verbs; a plug-in verb of the same name is ignored (with a
            warning naming the plug-in).

    A verb whose module is not on disk is left out (reported once as a broken plug-in).
    """
    out: dict[str, PluginVerb] = {}
    for name, ep in plugins.unique_entry_points(GROUP, "verb").items():
        dist = plugins.distribution(ep)
        if name in core:
            plugins.log.warning(
                "plug-in %s: verb %r is one of tracer-bt's own verbs; the plug-in's is ignored",
                dist,
                name,
            )
            continue
        path = _module_file(ep.value)
        if path is None:
            plugins.report_broken(GROUP, ep, f"module {ep.value!r} not found")
            continue
        text = _help_from_source(path)
        out[name] = PluginVerb(name, ep.value, text or f"(from {dist}; no HELP line)", dist)
    return out


def load_verb(verb: PluginVerb) -> ModuleType:
    """Import the verb's module and check that it has ``add_arguments`` and ``main``.

    Raises:
        VerbError: it fails to import or lacks one of them (the message names the plug-in).
    """
    origin = f"verb {verb.name!r} (module {verb.module!r}, distribution {verb.distribution})"
    try:
        module = importlib.import_module(verb.module)
    except Exception as exc:  # third-party code at import time: any exception
        raise VerbError(f"{origin} failed to import: {type(exc).__name__}: {exc}") from exc
    missing = [f for f in ("add_arguments", "main") if not callable(getattr(module, f, None))]
    if missing:
        raise VerbError(f"{origin} defines no {' and no '.join(missing)}()")
    return module
