"""``tracer-bt``: run, show, validate, list and replay behaviour trees.

Startup matters for ``validate`` and ``show`` (editors and CI call them often), so this module
imports only argparse at import time; each verb imports what it needs when it runs, and
plug-in verbs (``abb-stub``, ``scene``, ``bench``) are imported only when invoked. A user's
mistake (a bad tree file, an unknown provider or skill, a missing journal) ends with exit code
2 and a short message, never a traceback: a missing ``[sim]`` module says what to install, a
file that cannot be read or written (a full disk) names itself, and every message is escaped
(:func:`tracer_bt.terminal.printable`).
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


#: Modules of the ``[sim]`` extra (import names): missing, they mean a core-only install.
_SIM_MODULES = frozenset(
    {"mujoco", "torch", "cv2", "ruckig", "pinocchio", "abb_robot_client", "imageio_ffmpeg"}
)
_SIM_HINT = "install the simulation extras: pip install 'tracer-bt[sim]'"


def _missing_sim_module(exc: BaseException) -> str | None:
    """The ``[sim]`` module whose absence caused ``exc`` (through its causes), if any."""
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        seen.add(id(current))
        name = current.name if isinstance(current, ImportError) else None
        if name and name.split(".")[0] in _SIM_MODULES:
            return name.split(".")[0]
        current = current.__cause__ or current.__context__
    return None


def _print_error(exc: BaseException) -> None:
    """One line per problem on stderr, control characters escaped (names come from files)."""
    from tracer_bt.errors import TreeLoadError
    from tracer_bt.terminal import printable

    if isinstance(exc, TreeLoadError):
        for d in exc.diagnostics:
            print(printable(d), file=sys.stderr)
        print(
            f"error: the tree failed to load ({len(exc.diagnostics)} problem(s))", file=sys.stderr
        )
        return
    message = str(exc) or type(exc).__name__
    missing = _missing_sim_module(exc)
    if missing and _SIM_HINT not in message:
        message = f"{message}; {_SIM_HINT}"
    print(f"error: {printable(message)}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``tracer-bt``; returns the exit code (see ``tracer-bt run --help``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not logging.getLogger().handlers:  # library warnings (a broken plug-in) reach stderr
        logging.basicConfig(format="%(levelname)s: %(message)s")
        for handler in logging.getLogger().handlers:  # plug-in names and messages: escaped
            handler.setFormatter(_EscapingFormatter("%(levelname)s: %(message)s"))
    logger = logging.getLogger("tracer_bt")
    previous = logger.level
    _log_level(argv)
    try:
        return _main(argv)
    finally:  # an embedding program (or a test) keeps its own log level
        logger.setLevel(previous)


def _main(argv: list[str]) -> int:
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
    except ImportError as exc:  # a core-only install: the verb needs the [sim] extra
        missing = _missing_sim_module(exc)
        if missing is None:
            raise
        print(f"error: module {missing!r} is not installed; {_SIM_HINT}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `tracer-bt show ... | head`
        return EXIT_OK
    except OSError as exc:  # a missing file, a full disk, no permission: say which, no traceback
        _print_error(exc)
        return EXIT_BAD_INPUT
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


class _EscapingFormatter(logging.Formatter):
    """Log lines with control characters escaped (a message may quote a file or a plug-in)."""

    def format(self, record: logging.LogRecord) -> str:  # noqa: D102
        from tracer_bt.terminal import printable

        return "\n".join(printable(line) for line in super().format(record).splitlines())


def _log_level(argv: Sequence[str]) -> None:
    """``-v`` / ``-vv`` / ``-q`` set the level of tracer-bt's loggers (default: warnings).

    Read from ``argv`` before parsing, so that the warnings given while the parser is built (a
    broken plug-in) obey ``-q`` too; ``--`` ends the options.
    """
    options = list(argv[: argv.index("--")] if "--" in argv else argv)
    verbose = options.count("--verbose") + sum(
        len(a) - 1 for a in options if len(a) > 1 and a.startswith("-") and set(a[1:]) == {"v"}
    )
    quiet = "-q" in options or "--quiet" in options
    level = logging.ERROR if quiet else max(logging.DEBUG, logging.WARNING - 10 * verbose)
    logging.getLogger("tracer_bt").setLevel(level)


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
