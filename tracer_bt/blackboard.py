"""Typed blackboard keys, declared by a tree file and checked on every write.

py_trees' blackboard stores anything under any name; a typo or a wrong type surfaces ticks
later as a wrong branch (BehaviorTree.CPP#271 is the classic "a day lost" report). Here a tree
declares each key it uses (``category: {type: str, default: null, enum: [...]}``); the loader
checks expressions against the declarations and :class:`TypedBlackboard` checks values written
by ``ask`` leaves (and by anyone using :meth:`TypedBlackboard.set`).

Values live in py_trees' own storage (``/name``), so py_trees' display and other clients see them;
one py_trees ``Client`` per tree holds write access to every declared key. Reads for expressions
go straight to the storage dict: a check node costs one dict lookup, not a client call.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import py_trees

from tracer_bt.errors import TracerError, did_you_mean

__all__ = ["KEY_TYPES", "BlackboardError", "KeySpec", "TypedBlackboard"]

#: Type names a tree may declare, with the Python types a value may have.
KEY_TYPES: Mapping[str, tuple[type, ...]] = {
    "str": (str,),
    "int": (int,),
    "float": (float, int),
    "bool": (bool,),
    "list": (list, tuple),
    "dict": (dict,),
    "any": (object,),
}


class BlackboardError(TracerError):
    """A write to an undeclared key, or of a value of the wrong type / outside the enum."""


@dataclass(frozen=True)
class KeySpec:
    """One declared key: ``type`` (a :data:`KEY_TYPES` name), ``default``, optional ``enum``."""

    name: str
    type: str = "any"
    default: Any = None
    enum: tuple[Any, ...] | None = None
    description: str = ""

    def problem(self, value: Any) -> str | None:
        """Why ``value`` cannot be stored here, or ``None`` when it can (null always can)."""
        if value is None:
            return None
        allowed = KEY_TYPES[self.type]
        is_bool = isinstance(value, bool)
        if not isinstance(value, allowed) or (is_bool and self.type in ("int", "float")):
            return f"expected {self.type}, got {type(value).__name__} {value!r}"
        if self.enum is not None and value not in self.enum:
            hint = did_you_mean(value, map(str, self.enum)) if isinstance(value, str) else ""
            options = ", ".join(repr(v) for v in self.enum)
            return f"{value!r} is not one of [{options}]" + (f" ({hint})" if hint else "")
        return None


class TypedBlackboard:
    """The declared keys of one tree over py_trees' blackboard storage."""

    def __init__(self, specs: Mapping[str, KeySpec], name: str = "tree"):
        self.specs: dict[str, KeySpec] = dict(specs)
        self._client = py_trees.blackboard.Client(name=f"{name}.blackboard")
        for key in self.specs:
            self._client.register_key(key=key, access=py_trees.common.Access.WRITE)

    def declare(self, spec: KeySpec) -> KeySpec | None:
        """Add a key; return an earlier declaration with another type or enum, else ``None``.

        A second declaration with the same type and enum is accepted and keeps the first default:
        a tree's own declaration is read before its subtrees', so the including tree decides.
        """
        existing = self.specs.get(spec.name)
        if existing is not None:
            same = (existing.type, existing.enum) == (spec.type, spec.enum)
            return None if same else existing
        self.specs[spec.name] = spec
        self._client.register_key(key=spec.name, access=py_trees.common.Access.WRITE)
        return None

    def reset(self) -> None:
        """Write every key's default (a fresh copy, so list defaults are never shared)."""
        for key, spec in self.specs.items():
            self._client.set(key, copy.deepcopy(spec.default))

    def set(self, key: str, value: Any) -> None:
        """Store ``value`` under a declared ``key``.

        Raises:
            BlackboardError: the key is not declared, or the value breaks its type or enum.
        """
        spec = self.specs.get(key)
        if spec is None:
            hint = did_you_mean(key, self.specs)
            raise BlackboardError(
                f"blackboard key {key!r} is not declared; declared: {sorted(self.specs)}"
                + (f" ({hint})" if hint else "")
            )
        problem = spec.problem(value)
        if problem:
            raise BlackboardError(f"blackboard key {key!r}: {problem}")
        self._client.set(key, value)

    def get(self, key: str) -> Any:
        """The current value (the default when nothing was written yet)."""
        return self.getter(key)()

    def getter(self, key: str) -> Callable[[], Any]:
        """A zero-argument reader of ``key`` for compiled expressions (one dict lookup)."""
        storage_key = "/" + key
        default = self.specs[key].default if key in self.specs else None
        storage = py_trees.blackboard.Blackboard.storage  # cleared in place, never rebound
        return lambda: storage.get(storage_key, default)

    def release(self) -> None:
        """Unregister from py_trees' blackboard, leaving the stored values alone.

        py_trees keeps every client and its key registrations in class-level tables; a load
        that fails (or ``validate``, which only builds to check) releases its board so that
        nothing of it stays behind.
        """
        self._client.unregister(clear=False)

    def snapshot(self) -> dict[str, Any]:
        """Every declared key's current value (for the journal)."""
        return {key: self.get(key) for key in self.specs}
