r"""Text that is safe to print on a terminal: control characters shown, never obeyed.

Node names, messages, tree names and journal contents come from files a user may have been
sent (``replay`` reads journals from other machines). Printed raw, an escape sequence in a node
name can clear the screen, rewrite earlier lines or retitle the window, and a newline forges a
line of output. :func:`printable` is the one place that makes such text inert: every C0 and C1
control character, DEL and the Unicode bidirectional overrides are written as Python-style
escapes (``\x1b``, ``\n``, ``\u202e``). Every verb passes untrusted text through it before
printing; the drawing code's own escapes (the live view's cursor moves) are added after.
"""

from __future__ import annotations

import re

__all__ = ["printable"]

_UNSAFE = re.compile("[\x00-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escape(match: re.Match[str]) -> str:
    char = match.group()
    code = ord(char)
    return _NAMED.get(char) or (f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}")


def printable(text: object) -> str:
    r"""``str(text)`` with every control character written as an escape (one output line).

    Examples:
        >>> print(printable("grasp\x1b[2J"))
        grasp\x1b[2J
        >>> print(printable("two\nlines"))
        two\nlines
    """
    value = text if isinstance(text, str) else str(text)
    return _UNSAFE.sub(_escape, value) if _UNSAFE.search(value) else value
