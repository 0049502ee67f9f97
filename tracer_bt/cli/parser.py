"""The ``tracer-bt`` argument parser: verbs, their options, help texts with examples.

Plug-in verbs come from the ``tracer_bt.verbs`` entry-point group (:mod:`tracer_bt.cli.verbs`);
their modules are imported only when invoked (``--help`` reads their ``HELP`` line from source).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from tracer_bt.cli.argtypes import (
    HelpFormatter,
    Parser,
    finite_non_negative,
    finite_positive,
    non_negative_int,
    seed,
    tick_rate,
)
from tracer_bt.cli.schema import add_schema_verb
from tracer_bt.cli.verbs import load_verb, plugin_verbs

__all__ = ["build_parser", "nest_settings"]

_RUN_EPILOG = """examples:
  tracer-bt run fold_hoodie                       simulate with oracle perception and VLM
  tracer-bt run fold_towel --seed 3 --texture plaid --timeout 120
  tracer-bt run trees/my_task.yaml --vlm scripted --set vlm_answers.category=towel
  tracer-bt run fold_tshirt --backend abb --realtime   drive the controllers over EGM

exit codes: 0 success, 1 failure (tree failed or the success measure failed, timeout),
2 bad input, 130 interrupted (Ctrl-C / SIGTERM: the tree is halted, the robot braked)."""

_SHOW_EPILOG = """examples:
  tracer-bt show fold_hoodie                      ASCII tree with TA-CoT layer kinds
  tracer-bt show fold_hoodie --style unicode
  tracer-bt show fold_hoodie -o hoodie.svg        SVG (the suffix picks it; needs Graphviz's dot)
  tracer-bt show fold_hoodie --style xml -o hoodie.xml      (open in Groot2)"""

_VALIDATE_EPILOG = """examples:
  tracer-bt validate                              every installed tree
  tracer-bt validate trees/*.yaml                 every error of every file, file:line:col
  tracer-bt validate my_trees/                    every *.yaml below a folder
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


def nest_settings(pairs: Sequence[tuple[str, Any]]) -> dict[str, Any]:
    """``[("a.b", 1)] -> {"a": {"b": 1}}`` (dotted keys make nested settings).

    Raises:
        ProviderError: a key used both as a value and as a group (``a=1`` and ``a.b=2``).
    """
    from tracer_bt.providers import ProviderError

    out: dict[str, Any] = {}
    given: dict[tuple[str, ...], str] = {}  # the path of each value set -> its --set
    for key, value in pairs:
        node, parts = out, tuple(key.split("."))
        for depth, part in enumerate(parts[:-1]):
            if parts[: depth + 1] in given:  # `a=1` then `a.b=2`: a is no group
                raise ProviderError(
                    f"--set {key}=... conflicts with --set {given[parts[: depth + 1]]}"
                )
            node = node.setdefault(part, {})
        if isinstance(node.get(parts[-1]), dict):  # `a.b=2` then `a=1`: a is a group
            clash = next(g for p, g in given.items() if p[: len(parts)] == parts)
            raise ProviderError(f"--set {key}=... conflicts with --set {clash}")
        node[parts[-1]] = value  # the same key again: the last one wins
        given[parts] = f"{key}={value!r}"
    return out


def _verb(sub: Any, name: str, help: str, description: str, epilog: str = "") -> Any:
    """One sub-command; epilogs keep their line breaks (they hold examples)."""
    return sub.add_parser(
        name,
        help=help,
        description=description,
        epilog=epilog or None,
        formatter_class=HelpFormatter,
    )


class _StyleAction(argparse.Action):
    """``--style``; ``--format`` (show's old spelling) still works, with a warning."""

    def __call__(self, parser: Any, namespace: Any, values: Any, option: str | None = None) -> None:
        if option == "--format":
            import sys

            print("warning: show --format is deprecated; use --style", file=sys.stderr)
        setattr(namespace, self.dest, values)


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
    from tracer_bt.providers import BACKENDS, PERCEPTION, VLMS  # names only: nothing imported

    for option, default, what, registry in (
        ("--backend", "mujoco", "robot backend", BACKENDS),
        ("--perception", "oracle", "affordance model", PERCEPTION),
        ("--vlm", "oracle", "VLM for ask nodes", VLMS),
    ):
        names = ", ".join(registry.names())  # installed plug-ins' entry points included
        p.add_argument(option, default=default, help=f"{what}: {names} (default {default})")
    p.add_argument(
        "--seed", type=seed, help="scene and run seed, >= 0 (default: drawn and journalled)"
    )
    p.add_argument("--texture", help="garment texture name or image path")
    p.add_argument("--realtime", action="store_true", help="hold the tick rate to the wall clock")
    p.add_argument("--video", action="store_true", help="record a video into the run folder")
    p.add_argument("--run-dir", help="run folder (default: runs/<tree>-<timestamp>)")
    p.add_argument("--rate", type=tick_rate, default=50.0, help="tick rate [Hz], at most 1000")
    p.add_argument("--timeout", type=finite_positive, help="halt after this much tree time [s]")
    p.add_argument("--inject", action="append", default=[], metavar="FAULT",
                   help="inject a fault KIND[=VALUE][@T], e.g. estop@2 (repeatable)")  # fmt: skip
    _add_param(p)
    p.add_argument("--set", action="append", type=_key_value, default=[], metavar="K=V",
                   help="backend/provider setting, dotted keys nest (repeatable)")  # fmt: skip
    p.add_argument("--style", choices=("ascii", "unicode"), default="ascii", help="tree drawing")
    p.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                   help="no live tree: a line per action started and finished, then the "
                   "summary; warnings only in the log")  # fmt: skip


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
    styles = ("ascii", "unicode", "dot", "svg", "xml")
    p.add_argument(
        "--style",
        choices=styles,
        help="ascii (default; or what -o's suffix says: .txt, .svg, .dot, .gv, .xml), unicode, "
        "dot (Graphviz source), svg (needs Graphviz's dot), "
        "xml (BehaviorTree.CPP v4: Groot2 opens it, py_trees parses it back)",
    )
    # the old spelling, deprecated (run and replay say --style): works, warns, is not listed
    p.add_argument("--format", dest="style", choices=styles, action=_StyleAction,
                   help=argparse.SUPPRESS)  # fmt: skip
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
    p.add_argument(
        "files",
        nargs="*",
        help="YAML tree files, folders (every *.yaml below) or installed tree names; "
        "none: every installed tree",
    )
    _verb(
        sub,
        "trees",
        "list installed trees",
        "List the trees tracer-bt finds (installed package trees), with the "
        "task's object and description.",
        "examples:\n  tracer-bt trees\n  tracer-bt trees | grep fold_",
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
    p.add_argument(
        "--speed", type=finite_non_negative, default=1.0, help="playback speed (0: no waiting)"
    )
    p.add_argument(
        "--at", type=non_negative_int, metavar="TICK", help="draw only the tree after TICK"
    )
    p.add_argument("--style", choices=("ascii", "unicode"), default="ascii", help="tree drawing")


_IMPORT_EPILOG = """examples:
  tracer-bt show fold_hoodie -o hoodie.xml        export (subtrees stay <SubTree>s)
  tracer-bt import hoodie.xml -o my_hoodie.yaml   back after editing it in Groot2
  tracer-bt validate my_hoodie.yaml

The other trees of the document are written beside the output as <ID>.yaml, where a
subtree reference by name finds them first."""


def _add_import(sub: Any) -> None:
    p = _verb(
        sub,
        "import",
        "read a BehaviorTree.CPP v4 / Groot2 XML file into tree YAML",
        "Read a BehaviorTree.CPP v4 document (as `show -o x.xml` writes it or Groot2 saves "
        "it) into tracer-bt tree files, then load them to check every error.",
        _IMPORT_EPILOG,
    )
    p.add_argument("xml", help="the BT.CPP XML file")
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        help="the main tree's YAML file (default: <main tree ID>.yaml beside the XML)",
    )


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser; a plug-in verb's module is imported only if ``argv`` invokes it.

    Raises:
        VerbError: the invoked plug-in verb's module fails to import (names its distribution).
    """
    parser = Parser(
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
    add_schema_verb(sub)
    _add_import(sub)
    invoked = next((a for a in (argv or []) if not a.startswith("-")), None)
    for verb in plugin_verbs(set(sub.choices)).values():
        p = sub.add_parser(verb.name, help=verb.help, description=verb.help)
        p.set_defaults(_plugin=verb)
        if verb.name == invoked:
            module = load_verb(verb)
            module.add_arguments(p)
            p.epilog = p.epilog or getattr(module, "EXAMPLES", None)  # the verb's examples
    _add_log_options(parser, 0, False)
    for p in sub.choices.values():  # every verb's help keeps its examples, shows its defaults
        p.formatter_class = HelpFormatter
        _add_log_options(p, argparse.SUPPRESS, argparse.SUPPRESS)  # after the verb, too
    return parser


def _add_log_options(p: argparse.ArgumentParser, verbose: Any, quiet: Any) -> None:
    """``-v`` (info, ``-vv`` debug) and ``-q`` (errors only) for the log, where still free."""
    taken = p._option_string_actions
    if "-v" not in taken and "--verbose" not in taken:
        p.add_argument("-v", "--verbose", action="count", default=verbose,
                       help="log more: -v progress of the library, -vv debugging")  # fmt: skip
    if "-q" not in taken and "--quiet" not in taken:
        p.add_argument("-q", "--quiet", action="store_true", default=quiet,
                       help="log errors only (no warnings)")  # fmt: skip
