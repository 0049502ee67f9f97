"""What each built-in verb does; every heavy import happens inside the verb that needs it."""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from collections.abc import Callable
from typing import Any

from tracer_bt.cli.argtypes import UsageError
from tracer_bt.cli.parser import nest_settings
from tracer_bt.cli.schema import cmd_schema
from tracer_bt.result import EXIT_BAD_INPUT, EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK
from tracer_bt.terminal import printable

__all__ = ["COMMANDS", "EXIT_BAD_INPUT", "EXIT_FAILURE", "EXIT_INTERRUPTED", "EXIT_OK"]


def _cmd_run(args: argparse.Namespace) -> int:
    from tracer_bt.launch import run_task
    from tracer_bt.providers import RunOptions

    options = RunOptions(
        backend=args.backend,
        perception=args.perception,
        vlm=args.vlm,
        seed=args.seed,
        texture=args.texture,
        realtime=args.realtime,
        video=args.video,
        run_dir=args.run_dir,
        rate_hz=args.rate,
        timeout_s=args.timeout,
        inject=tuple(args.inject),
        extra=nest_settings(args.set),
    )
    result = run_task(
        args.tree,
        options,
        params=dict(args.param),
        live=not getattr(args, "quiet", False),
        style=args.style,
    )
    result = dataclasses.replace(result, reason=printable(result.reason))  # may name nodes
    try:
        print("\n".join(printable(line) for line in result.summary().splitlines()))
    except BrokenPipeError:  # `tracer-bt run ... | head`: the run's own outcome still counts
        pass
    return result.exit_code


def _load(args: argparse.Namespace) -> Any:
    from tracer_bt.loader import load_tree

    return load_tree(args.tree, params=dict(args.param))


def _cmd_show(args: argparse.Namespace) -> int:
    from tracer_bt.render import render

    loaded = _load(args)
    style = _show_format(args.style, args.output)
    if style == "xml":  # from the files: subtrees stay <SubTree>s, $params stay $params
        from tracer_bt.btcpp import export_xml

        text = export_xml(args.tree)
    else:
        text = render(loaded.root, style, name=loaded.name)
    if args.output:
        with open(args.output, "w", encoding="utf-8") as f:
            f.write(text if text.endswith("\n") else text + "\n")
        print(f"wrote {printable(args.output)}")
    else:  # to the terminal: DOT and XML carry the names raw (a file keeps them as written)
        print("\n".join(printable(line) for line in text.splitlines()))
    return EXIT_OK


_SUFFIX_FORMATS = {".svg": "svg", ".dot": "dot", ".gv": "dot", ".xml": "xml", ".txt": None}


def _show_format(given: str | None, output: str | None) -> str:
    """``--style`` when given, else what ``-o``'s suffix says (``hoodie.svg``), else ascii.

    Raises:
        UsageError: ``-o`` has a suffix show cannot write (``x.pdf``), even with ``--style``.
    """
    suffix = os.path.splitext(output or "")[1].lower()
    if output and suffix and suffix not in _SUFFIX_FORMATS:
        known = ", ".join(_SUFFIX_FORMATS)
        raise UsageError(f"show -o {output!r}: cannot write {suffix} files (suffixes: {known})")
    if given is not None:
        return given
    return _SUFFIX_FORMATS.get(suffix) or "ascii"


def _cmd_validate(args: argparse.Namespace) -> int:
    from tracer_bt.loader import list_trees, validate_files
    from tracer_bt.loader.load import expand_paths

    names = expand_paths(args.files) or [str(path) for path in list_trees().values()]
    if not names:
        print("no trees installed and no file given")
        return EXIT_BAD_INPUT
    diagnostics = validate_files(names)
    for d in diagnostics:
        print(printable(d))  # names and keys come from the files
    files = {d.file for d in diagnostics}
    if diagnostics:
        print(f"{len(diagnostics)} error(s) in {len(files)} of {len(names)} file(s)")
        return EXIT_FAILURE
    print(f"ok: {len(names)} file(s) valid")
    return EXIT_OK


def _cmd_trees(args: argparse.Namespace) -> int:
    from tracer_bt.loader import list_trees
    from tracer_bt.loader.limits import MAX_FILE_BYTES
    from tracer_bt.loader.yamlpos import compose

    trees = list_trees()
    if not trees:
        print("no trees installed")
    rows = []
    for name, path in trees.items():
        try:  # only the header fields: listing must not build (or import skills for) every tree
            small = path.stat().st_size <= MAX_FILE_BYTES  # read within the loader's bounds
            data = compose(path.read_text(encoding="utf-8"), str(path))[0] if small else {}
        except (OSError, UnicodeDecodeError):
            data = {}
        data = data if isinstance(data, dict) else {}
        task = data.get("task")
        task = task if isinstance(task, dict) else {}
        obj = f"[{task['object']}]" if task.get("object") else ""
        description = " ".join(str(data.get("description", "")).split())
        rows.append((name, obj, description))
    widths = [max((len(row[i]) for row in rows), default=0) for i in (0, 1)]
    for name, obj, description in rows:
        print(printable(f"{name:<{widths[0]}}  {obj:<{widths[1]}}  {description}".rstrip()))
    return EXIT_OK


def _format_skill(info: Any) -> str:
    """A skill's name, class, origin, summary, then one entry per parameter with its doc."""
    import textwrap

    lines = [
        f"{info.name}  ({info.cls})" + (f"  [{info.source}]" if info.source != "decorator" else "")
    ]
    wrap = textwrap.TextWrapper(width=100, initial_indent=" " * 8, subsequent_indent=" " * 8)
    if info.doc:
        lines.append(f"    {info.doc}")
    if info.params_doc:
        lines.append(f"    parameters: {info.params_doc}")
    for p in info.params:
        default = "required" if p.required else f"default {p.default!r}"
        lines.append(f"    {p.name}: {p.type} ({default})")
        if p.doc:
            lines.extend(wrap.wrap(p.doc))
    return "\n".join(lines)


def _cmd_skills(args: argparse.Namespace) -> int:
    from tracer_bt.registry import available_skills, get_skill, skill_info

    classes = [get_skill(args.name)] if args.name else list(available_skills().values())
    infos = sorted((skill_info(c) for c in classes), key=lambda i: i.name)
    if not infos:
        print("no skills registered")
    print("\n".join(_format_skill(i) for i in infos))
    return EXIT_OK


def _cmd_replay(args: argparse.Namespace) -> int:
    from tracer_bt.replay import Replay, play

    play(Replay(args.journal), sys.stdout, speed=args.speed, at=args.at, style=args.style)
    return EXIT_OK


def _cmd_import(args: argparse.Namespace) -> int:
    from tracer_bt.btcpp import import_xml
    from tracer_bt.loader import load_tree

    written = import_xml(args.xml, args.output)  # XmlImportError: a located message, exit 2
    for path in written:
        print(f"wrote {path}")
    load_tree(str(written[0]))  # every problem of the imported files, as validate prints them
    return EXIT_OK


COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "run": _cmd_run,
    "show": _cmd_show,
    "validate": _cmd_validate,
    "trees": _cmd_trees,
    "skills": _cmd_skills,
    "replay": _cmd_replay,
    "import": _cmd_import,
    "schema": cmd_schema,
}
