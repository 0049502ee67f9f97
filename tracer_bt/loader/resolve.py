"""Finding tree files: a path, a name in the installed ``trees`` package, or a subtree reference.

Names are file stems looked up recursively in the ``trees`` package folder through
``importlib.resources`` (so ``tracer-bt run fold_hoodie`` works from any directory); a subtree
may also name a sibling file of the tree that includes it, or give a path relative to it.
"""

from __future__ import annotations

import importlib.resources
import pathlib

from tracer_bt.errors import Diagnostic, TreeLoadError, did_you_mean

__all__ = ["find_tree", "list_trees", "resolve_subtree"]

_SUFFIXES = (".yaml", ".yml")


def list_trees() -> dict[str, pathlib.Path]:
    """Installed trees by name (file stem), sorted; empty when no ``trees`` package exists.

    Files named ``<tree>.<what>.yaml`` (a tree's sidecar, such as its VLM prompts) are skipped.
    """
    try:
        root = importlib.resources.files("tracer_bt.trees")
    except ModuleNotFoundError:
        return {}
    found: dict[str, pathlib.Path] = {}
    folder = pathlib.Path(str(root))
    if not folder.is_dir():
        return {}
    for path in sorted(folder.rglob("*")):
        # ``<tree>.<what>.yaml`` beside a tree is its sidecar (e.g. tacot.prompts.yaml), not a tree
        if path.suffix in _SUFFIXES and path.is_file() and "." not in path.stem:
            found.setdefault(path.stem, path)
    return dict(sorted(found.items()))


def _unknown(name: str, options: list[str], what: str) -> str:
    hint = did_you_mean(name, options)
    listing = ", ".join(options) if options else "none"
    return f"unknown {what} {name!r}; installed trees: {listing}" + (f" ({hint})" if hint else "")


def find_tree(name_or_path: str) -> pathlib.Path:
    """The tree file for a path that exists, else for an installed tree's name.

    Raises:
        TreeLoadError: neither a file nor an installed tree name (with a did-you-mean).
    """
    path = pathlib.Path(name_or_path)
    if path.is_file():
        return path
    trees = list_trees()
    if name_or_path in trees:
        return trees[name_or_path]
    if path.suffix in _SUFFIXES or len(path.parts) > 1:
        message = f"no tree file {name_or_path!r}"
        folder = path.parent
        siblings = [str(folder / p.name) for p in folder.glob("*") if p.suffix in _SUFFIXES]
        hint = did_you_mean(str(path), siblings) or did_you_mean(path.stem, trees)
        if not hint and not folder.is_dir():
            hint = f"there is no folder {str(folder)!r} (relative to {pathlib.Path.cwd()})"
        raise TreeLoadError([Diagnostic(name_or_path, 0, 0, "", message, hint)])
    local = next(
        (name_or_path + s for s in _SUFFIXES if pathlib.Path(name_or_path + s).is_file()), None
    )
    if local is not None:  # `tracer-bt run my_task` next to my_task.yaml: names are installed trees
        message = f"unknown tree {name_or_path!r}: installed trees are found by name, files by path"
        raise TreeLoadError(
            [Diagnostic(name_or_path, 0, 0, "", message, f"did you mean '{local}'?")]
        )
    message = _unknown(name_or_path, list(trees), "tree")
    raise TreeLoadError([Diagnostic(name_or_path, 0, 0, "", message)])


def resolve_subtree(
    reference: str, including_file: pathlib.Path
) -> tuple[pathlib.Path | None, str]:
    """The file a ``subtree: {tree: ...}`` means, or ``(None, message with did-you-mean)``.

    A reference with a suffix or a slash is a path relative to the including file; a bare name
    is a sibling file first, then an installed tree.
    """
    here = including_file.parent
    if reference.endswith(_SUFFIXES) or "/" in reference:
        path = (here / reference).resolve()
        if path.is_file():
            return path, ""
        siblings = [p.name for p in here.glob("*") if p.suffix in _SUFFIXES]
        hint = did_you_mean(pathlib.Path(reference).name, siblings)
        return None, f"no subtree file {reference!r} (relative to {here})" + (
            f" ({hint})" if hint else ""
        )
    for suffix in _SUFFIXES:
        sibling = here / f"{reference}{suffix}"
        if sibling.is_file():
            return sibling.resolve(), ""
    trees = list_trees()
    if reference in trees:
        return trees[reference].resolve(), ""
    options = sorted(set(trees) | {p.stem for p in here.glob("*") if p.suffix in _SUFFIXES})
    hint = did_you_mean(reference, options)
    message = (
        f"unknown subtree {reference!r}: neither {here.name}/{reference}.yaml nor an installed tree"
    )
    return None, message + (f" ({hint})" if hint else "")
