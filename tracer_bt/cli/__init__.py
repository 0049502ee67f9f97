"""``tracer-bt``: run, show, validate, list and replay behaviour trees.

Startup matters for ``validate`` and ``show`` (editors and CI call them often), so this module
imports only argparse at import time; each verb imports what it needs when it runs, and
plug-in verbs (``abb-stub``, ``scene``, ``bench``) are imported only when invoked. A user's
mistake (a bad tree file, an unknown provider or skill, a missing journal) ends with exit code
2 and a short message, never a traceback.
"""

from __future__ import annotations

import logging
import signal
import sys
import threading
from collections.abc import Sequence
from typing import Any

from tracer_bt.cli.commands import COMMANDS, EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK
from tracer_bt.cli.parser import build_parser

__all__ = ["build_parser", "main"]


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
    if not logging.getLogger().handlers:  # library warnings (a broken plug-in) reach stderr
        logging.basicConfig(format="%(levelname)s: %(message)s")
    from tracer_bt.cli.verbs import VerbError, load_verb

    try:
        parser = build_parser(argv)
    except VerbError as exc:  # the invoked plug-in verb is broken; the others are not
        _print_error(exc)
        return EXIT_BAD_INPUT
    args = parser.parse_args(argv)
    if args.verb is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    from tracer_bt.errors import TracerError

    previous = _sigterm_interrupts()
    try:
        verb = getattr(args, "_plugin", None)
        if verb is not None:
            return int(load_verb(verb).main(args))
        return COMMANDS[args.verb](args)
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
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _sigterm_interrupts() -> Any:
    """Make SIGTERM act like Ctrl-C while a verb runs; returns the handler it replaced.

    The runner installs its own handlers while the tree ticks (halt, brake, flush); this covers
    the rest - a simulator compiling its scene, a replay - which would otherwise be killed by
    the default handler with no cleanup and exit code 143 instead of 130.
    """
    if threading.current_thread() is not threading.main_thread():
        return None

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    return signal.signal(signal.SIGTERM, interrupt)
