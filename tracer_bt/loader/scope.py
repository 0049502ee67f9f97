"""What names one tree file's nodes can see while they are built."""

from __future__ import annotations

import pathlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from tracer_bt.blackboard import KeySpec

__all__ = ["Scope"]


@dataclass(frozen=True)
class Scope:
    """One file being built.

    Attributes:
        path: the file (resolved), for relative subtree references.
        keys: the blackboard keys this file declares (expressions and asks may use only these).
        params: the file's bound param values (constants in expressions, ``$name`` in strings).
        chain: the files including this one, outermost first, this one last (cycle detection).
    """

    path: pathlib.Path
    keys: Mapping[str, KeySpec]
    params: Mapping[str, Any]
    chain: tuple[pathlib.Path, ...]
