"""``tracer-bt``: run, show, validate, list and replay behaviour trees.

Startup matters for ``validate`` and ``show`` (editors and CI call them often), so this module
imports only argparse at import time; each verb imports what it needs when it runs, and
plug-in verbs (``abb-stub``, ``scene``, ``bench``) are imported only when invoked. A user's
mistake (a bad tree file, an unknown provider or skill, a missing journal) ends with exit code
2 and a short message, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys
from collections.abc import Callable, Sequence
from typing import Any

__all__ = ["PLUGIN_VERBS", "build_parser", "main"]

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130

#: Verbs that live in other packages: verb -> (module with add_arguments/main, one-line help).
PLUGIN_VERBS: dict[str, tuple[str, str]] = {
    "abb-stub": ("robots.abb.cli", "run the ABB controller stub (EGM over UDP on loopback)"),
    "scene": ("robots.world.cli", "build a simulated scene and save its images"),
    "bench": ("skills.bench_cli", "benchmark skills and trees in simulation"),
}

_RUN_EPILOG = """examples:
  tracer-bt run fold_hoodie                       simulate with oracle perception and VLM
  tracer-bt run fold_towel --seed 3 --texture plaid --timeout 120
  tracer-bt run trees/my_task.yaml --vlm scripted --set vlm_answers.category=towel
  tracer-bt run fold_tshirt --backend abb --realtime   drive the controllers over EGM

exit codes: 0 success, 1 failure (tree failed or the success measure failed, timeout),
2 bad input, 130 interrupted (Ctrl-C / SIGTERM: the tree is halted, the robot braked)."""

_SHOW_EPILOG = """examples:
  tracer-bt show fold_hoodie                      ASCII tree with TA-CoT layer kinds
  tracer-bt show fold_hoodie --format unicode
  tracer-bt show fold_hoodie --format svg -o hoodie.svg     (needs Graphviz's dot)
  tracer-bt show fold_hoodie --format xml -o hoodie.xml     (open in Groot2)"""

_VALIDATE_EPILOG = """examples:
  tracer-bt validate trees/*.yaml                 every error of every file, file:line:col
exit codes: 0 all files valid, 1 any error."""

_REPLAY_EPILOG = """examples:
  tracer-bt replay runs/fold_hoodie-20260101-120000          play at the run's pace
  tracer-bt replay runs/fold_hoodie-20260101-120000 --speed 0   every change, no waiting
  tracer-bt replay runs/.../journal.jsonl --at 250           the tree after tick 250"""


def _key_value(text: str) -> tuple[str, Any]:
    """``key=value`` with the value read as YAML (numbers, booleans, lists)."""
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    key, _, raw = text.partition("=")
    import yaml

    try:
        value = yaml.safe_load(raw) if raw else ""
    except yaml.YAMLError:
        value = raw
    return key.strip(), value


def _nest(pairs: Sequence[tuple[str, Any]]) -> dict[str, Any]:
    """``[("a.b", 1)] -> {"a": {"b": 1}}`` (dotted keys make nested settings)."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        node = out
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return out


def _verb(sub: Any, name: str, help: str, description: str, epilog: str = "") -> Any:
    """One sub-command; epilogs keep their line breaks (they hold examples)."""
    return sub.add_parser(
        name,
        help=help,
        description=description,
        epilog=epilog or None,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def _add_param(p: Any) -> None:
    p.add_argument("--param", action="append", type=_key_value, default=[], metavar="K=V",
                   help="tree parameter (repeatable)")  # fmt: skip


def _add_run(sub: Any) -> None:
    p = _verb(
        sub,
        "run",
        "run a tree (simulated by default) with a live status view",
        "Run a tree to its end: tick it at --rate, show its status live, and "
        "write a run folder (journal.jsonl, before/after images).",
        _RUN_EPILOG,
    )
    p.add_argument("tree", help="installed tree name (see `tracer-bt trees`) or YAML path")
    p.add_argument("--backend", default="mujoco", help="robot backend (default: mujoco; abb, fake)")
    p.add_argument(
        "--perception", default="oracle", help="affordance model (oracle, learned, none)"
    )
    p.add_argument("--vlm", default="oracle", help="VLM for ask nodes (oracle, scripted, none)")
    p.add_argument("--seed", type=int, help="scene and run seed (default: drawn and journalled)")
    p.add_argument("--texture", help="garment texture name or image path")
    p.add_argument("--realtime", action="store_true", help="hold the tick rate to the wall clock")
    p.add_argument("--video", action="store_true", help="record a video into the run folder")
    p.add_argument("--run-dir", help="run folder (default: runs/<tree>-<timestamp>)")
    p.add_argument("--rate", type=float, default=50.0, help="tick rate [Hz] (default 50)")
    p.add_argument("--timeout", type=float, help="halt after this much tree time [s]")
    _add_param(p)
    p.add_argument("--set", action="append", type=_key_value, default=[], metavar="K=V",
                   help="backend/provider setting, dotted keys nest (repeatable)")  # fmt: skip
    p.add_argument("--style", choices=("ascii", "unicode"), default="ascii", help="tree drawing")
    p.add_argument("--quiet", action="store_true", help="no live tree; only the summary")


def _add_show(sub: Any) -> None:
    p = _verb(
        sub,
        "show",
        "draw a tree (ascii, unicode, dot, svg, BehaviorTree.CPP XML)",
        "Draw a tree without running it: TA-CoT layer kinds, gates, feedback "
        "bounds and skills. XML is BehaviorTree.CPP v4 (Groot2 opens it).",
        _SHOW_EPILOG,
    )
    p.add_argument("tree", help="installed tree name or YAML path")
    p.add_argument("--format", default="ascii", choices=("ascii", "unicode", "dot", "svg", "xml"))
    p.add_argument("-o", "--output", help="write to this file instead of stdout")
    _add_param(p)


def _add_simple(sub: Any) -> None:
    p = _verb(
        sub,
        "validate",
        "check tree files and print every error",
        "Load each file as the runner would (schema, skills and their parameter "
        "types, blackboard keys, expressions, subtrees) and print every problem found.",
        _VALIDATE_EPILOG,
    )
    p.add_argument("files", nargs="+", help="YAML tree files (or installed tree names)")
    _verb(
        sub,
        "trees",
        "list installed trees",
        "List the trees tracer-bt finds (installed package trees), with the "
        "task's object and description.",
    )
    p = _verb(
        sub,
        "skills",
        "list skills and their parameters",
        "List every registered skill (built in, decorated, or from an installed plug-in's "
        "`tracer_bt.skills` entry point) with its parameters and defaults.",
        "examples:\n  tracer-bt skills\n  tracer-bt skills pick_place",
    )
    p.add_argument("name", nargs="?", help="show only this skill")
    p = _verb(
        sub,
        "replay",
        "re-draw a run from its journal",
        "Re-draw the tree's status over time from a run's journal alone "
        "(the header stores the tree's structure).",
        _REPLAY_EPILOG,
    )
    p.add_argument("journal", help="journal.jsonl or the run folder")
    p.add_argument("--speed", type=float, default=1.0, help="playback speed (0: no waiting)")
    p.add_argument("--at", type=int, metavar="TICK", help="draw only the tree after TICK")
    p.add_argument("--style", choices=("ascii", "unicode"), default="ascii")


def _plugin_available(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # a parent package missing or broken
        return False


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser; a plug-in verb's module is imported only if ``argv`` invokes it."""
    parser = argparse.ArgumentParser(
        prog="tracer-bt",
        description="Behaviour trees for dual-arm garment folding (TRACER: TA-CoT layers and "
        "gates, affordance-grounded pick-and-place).",
        epilog="`tracer-bt VERB --help` explains each verb, with examples.",
    )
    from tracer_bt import __version__

    parser.add_argument("--version", action="version", version=f"tracer-bt {__version__}")
    sub = parser.add_subparsers(dest="verb", metavar="VERB")
    _add_run(sub)
    _add_show(sub)
    _add_simple(sub)
    invoked = next((a for a in (argv or []) if not a.startswith("-")), None)
    for verb, (module, text) in PLUGIN_VERBS.items():
        if not _plugin_available(module):
            continue
        p = sub.add_parser(verb, help=text, description=text)
        p.set_defaults(_plugin=module)
        if verb == invoked:
            importlib.import_module(module).add_arguments(p)
    return parser


# --------------------------------------------------------------------------- verbs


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
        extra=_nest(args.set),
    )
    result = run_task(
        args.tree, options, params=dict(args.param), live=not args.quiet, style=args.style
    )
    print(result.summary())
    return result.exit_code


def _load(args: argparse.Namespace) -> Any:
    from tracer_bt.loader import load_tree

    return load_tree(args.tree, params=dict(args.param))


def _cmd_show(args: argparse.Namespace) -> int:
    from tracer_bt.render import render

    loaded = _load(args)
    text = render(loaded.root, args.format, name=loaded.name)
    if args.output:
        with open(args.output, "w", encoding="utf-8") as f:
            f.write(text if text.endswith("\n") else text + "\n")
        print(f"wrote {args.output}")
    else:
        print(text)
    return EXIT_OK


def _cmd_validate(args: argparse.Namespace) -> int:
    from tracer_bt.loader import validate_files

    diagnostics = validate_files(args.files)
    for d in diagnostics:
        print(d)
    files = {d.file for d in diagnostics}
    if diagnostics:
        print(f"{len(diagnostics)} error(s) in {len(files)} of {len(args.files)} file(s)")
        return EXIT_FAILURE
    print(f"ok: {len(args.files)} file(s) valid")
    return EXIT_OK


def _cmd_trees(args: argparse.Namespace) -> int:
    import yaml

    from tracer_bt.loader import list_trees

    trees = list_trees()
    if not trees:
        print("no trees installed")
    for name, path in trees.items():
        try:  # only the header fields: listing must not build (or import skills for) every tree
            data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        except (OSError, yaml.YAMLError):
            data = {}
        data = data if isinstance(data, dict) else {}
        task = data.get("task") if isinstance(data.get("task"), dict) else {}
        obj = f"[{task['object']}]" if task.get("object") else ""
        description = " ".join(str(data.get("description", "")).split())
        print(f"{name:<20} {obj:<16} {description}".rstrip())
    return EXIT_OK


def _format_skill(info: Any) -> str:
    lines = [
        f"{info.name}  ({info.cls})" + (f"  [{info.source}]" if info.source != "decorator" else "")
    ]
    if info.doc:
        lines.append(f"    {info.doc}")
    for p in info.params:
        default = "required" if p.required else f"default {p.default!r}"
        lines.append(f"    {p.name}: {p.type} ({default})")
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


_COMMANDS: dict[str, Callable[[argparse.Namespace], int]] = {
    "run": _cmd_run,
    "show": _cmd_show,
    "validate": _cmd_validate,
    "trees": _cmd_trees,
    "skills": _cmd_skills,
    "replay": _cmd_replay,
}


def _print_error(exc: BaseException) -> None:
    from tracer_bt.errors import TreeLoadError

    if isinstance(exc, TreeLoadError):
        for d in exc.diagnostics:
            print(d, file=sys.stderr)
        print(
            f"error: the tree failed to load ({len(exc.diagnostics)} problem(s))", file=sys.stderr
        )
    else:
        print(f"error: {exc}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``tracer-bt``; returns the exit code (see ``tracer-bt run --help``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if args.verb is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    from tracer_bt.errors import TracerError

    try:
        module = getattr(args, "_plugin", None)
        if module is not None:
            return int(importlib.import_module(module).main(args))
        return _COMMANDS[args.verb](args)
    except TracerError as exc:
        _print_error(exc)
        return EXIT_BAD_INPUT
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `tracer-bt show ... | head`
        return EXIT_OK
