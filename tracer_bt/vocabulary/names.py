"""A closed set of names as a type: ``Annotated[str, Names(...)]`` for skill params and tasks.

A ``Params`` field annotated with :data:`~tracer_bt.vocabulary.Affordance` (or
:data:`~tracer_bt.vocabulary.ObjectName`, :data:`~tracer_bt.vocabulary.MeasureName`) is a plain
``str`` to Python and to type checkers; the marker tells the loader which names are allowed (an
unknown one fails at load time with "did you mean") and tells the JSON Schema to enumerate them
for editor completion.
"""

from __future__ import annotations

from dataclasses import dataclass

from tracer_bt.errors import did_you_mean

__all__ = ["Names"]


@dataclass(frozen=True)
class Names:
    """The allowed values of one kind of name (``kind`` as messages say it: "affordance")."""

    kind: str
    values: tuple[str, ...]

    def __contains__(self, value: object) -> bool:
        return value in self.values

    def problem(self, value: object) -> tuple[str, str]:
        """``(message, hint)`` for a value that is not one of the names (``("", "")`` if it is).

        The message lists the names; the hint is a "did you mean" when one is close.
        """
        if value in self.values:
            return "", ""
        hint = did_you_mean(value, self.values) if isinstance(value, str) else ""
        return f"unknown {self.kind} {value!r} (choose from: {', '.join(self.values)})", hint
