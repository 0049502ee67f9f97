"""One root exception with a subclass per family.

Every error a user can cause names what was wrong and what would be right. Tree-file errors
carry :class:`Diagnostic` records (file, line, column, key path, expected, hint) so that
``tracer-bt validate`` can print all of them at once instead of stopping at the first.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass

from tracer_bt.failures import Failure, FailureKind

__all__ = [
    "Diagnostic",
    "PerceptionError",
    "RobotError",
    "SkillError",
    "TracerError",
    "TreeLoadError",
    "VLMError",
    "did_you_mean",
]


class TracerError(Exception):
    """Root of every exception tracer-bt raises on purpose."""


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in a tree file.

    Attributes:
        file: path of the YAML file as the user gave it.
        line: 1-based line of the offending node (0 when unknown).
        column: 1-based column (0 when unknown).
        key_path: dotted path to the key, e.g. ``root.sequence.children[2].skill.params.arm``.
        message: what is wrong and what was expected.
        hint: a suggestion, e.g. ``did you mean 'pick_place'?`` (empty when none).
    """

    file: str
    line: int
    column: int
    key_path: str
    message: str
    hint: str = ""

    def __str__(self) -> str:
        # ``file:line:column`` as compilers print it; a file that was never read (a missing
        # path, an unknown tree name) has no position, and ``file:0:0`` would point nowhere.
        where = f"{self.file}:{self.line}:{self.column}" if self.line > 0 else self.file
        text = (
            f"{where}: {self.key_path}: {self.message}"
            if self.key_path
            else f"{where}: {self.message}"
        )
        return f"{text} ({self.hint})" if self.hint else text


class TreeLoadError(TracerError):
    """A tree file (or one it includes) could not be loaded; holds every diagnostic found."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics: list[Diagnostic] = list(diagnostics)
        super().__init__("\n".join(str(d) for d in self.diagnostics) or "tree failed to load")


class SkillError(TracerError):
    """A skill was misregistered, misconfigured or failed in a way the caller must see."""


class RobotError(TracerError):
    """A robot backend refused a command or entered a fault.

    Args:
        message: what went wrong, in words.
        kind: what kind of failure it is (default: the class's ``default_kind``, ``refused``
            here), so that a handle and a skill can branch on it (see :mod:`tracer_bt.failures`).
        parts: the bodies or arms concerned (a collision's two capsules).
    """

    default_kind: FailureKind = FailureKind.REFUSED

    def __init__(
        self, message: str = "", kind: FailureKind | None = None, parts: Iterable[str] = ()
    ):
        super().__init__(message)
        self.kind = FailureKind(kind) if kind is not None else self.default_kind
        self.parts = tuple(parts)

    @property
    def failure(self) -> Failure:
        """The error as a :class:`~tracer_bt.failures.Failure` (kind, message, parts)."""
        return Failure(self.kind, str(self), self.parts)


class PerceptionError(TracerError):
    """The affordance model or a perception step could not produce a result."""


class VLMError(TracerError):
    """A vision-language backend failed or answered outside the allowed answers."""


def did_you_mean(name: str, options: Iterable[str], n: int = 1) -> str:
    """Return ``"did you mean 'x'?"`` for the closest option, or ``""`` when none is close.

    Args:
        name: the unknown name the user wrote.
        options: the valid names.
        n: how many suggestions to offer at most.
    """
    options = sorted(set(options))
    close = difflib.get_close_matches(name, options, n=n, cutoff=0.6)
    if not close:
        lowered = {o.lower(): o for o in options}
        close = [lowered[name.lower()]] if name.lower() in lowered else []
    if not close:
        return ""
    return "did you mean " + " or ".join(f"'{c}'" for c in close) + "?"
