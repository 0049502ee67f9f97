"""Argument checking and help layout shared by every verb: one-line errors, visible defaults.

argparse's own ``error()`` prints the whole usage block (a dozen lines for ``run``) before the
message; :class:`Parser` prints one line naming the verb and where to read more, with exit 2
like every other bad input. :class:`HelpFormatter` keeps epilogs' line breaks (they hold the
examples) and appends ``(default: X)`` to every option that has a real default. The ``type=``
callables here refuse what would otherwise fail late (``--seed -1``) or never end
(``--rate inf``).
"""

from __future__ import annotations

import argparse
import math
from typing import NoReturn

from tracer_bt.errors import TracerError

__all__ = [
    "HelpFormatter",
    "Parser",
    "UsageError",
    "non_negative_int",
    "positive_int",
    "seed",
    "finite_positive",
    "finite_non_negative",
    "tick_rate",
]

MAX_SEED = 2**63 - 1


class UsageError(TracerError):
    """Options that do not fit together (found after parsing): one line, exit 2."""


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Examples keep their layout; options show their defaults (not ``None``, ``False``, ``[]``)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        default = action.default
        if (
            "%(default)" in text
            or "default" in text.lower()
            or default in (None, False, [], argparse.SUPPRESS)
            or not action.option_strings
        ):
            return text
        return f"{text} (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line (exit 2); sub-parsers inherit it."""

    def error(self, message: str) -> NoReturn:
        from tracer_bt.terminal import printable

        self.exit(2, f"{self.prog}: error: {printable(message)} (see `{self.prog} --help`)\n")


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None


def seed(text: str) -> int:
    """A seed: a whole number in [0, 2**63 - 1] (numpy's generators refuse negative seeds)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"a seed is in 0..2**63-1, got {value}")
    return value


def _whole(text: str, least: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"expected a number >= {least}, got {value}")
    return value


def non_negative_int(text: str) -> int:
    """A whole number >= 0 (a tick)."""
    return _whole(text, 0)


def positive_int(text: str) -> int:
    """A whole number >= 1 (a count of episodes or workers)."""
    return _whole(text, 1)


def finite_positive(text: str) -> float:
    """A finite number > 0 (a timeout in seconds)."""
    value = _number(text)
    if not 0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def finite_non_negative(text: str) -> float:
    """A finite number >= 0 (a playback speed; 0: no waiting)."""
    value = _number(text)
    if not 0 <= value < math.inf:
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return value


def tick_rate(text: str) -> float:
    """A tick rate [Hz] in (0, MAX_RATE_HZ]: ``inf`` would tick forever without time passing."""
    from tracer_bt.providers import MAX_RATE_HZ

    value = _number(text)
    if not 0 < value <= MAX_RATE_HZ:
        raise argparse.ArgumentTypeError(f"a tick rate is in (0, {MAX_RATE_HZ:g}] Hz, got {text!r}")
    return value
