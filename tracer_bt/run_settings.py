"""``--set key=value`` checked against what the chosen providers say they read.

A provider factory (backend, perception model, VLM) may declare the settings it reads in a
``SETTINGS`` attribute, ``{name: type}`` with type one of ``float``, ``int``, ``bool``, ``str``,
``dict`` (a nested ``--set name.field=...`` group the provider checks itself)::

    def open_fake(task, options): ...
    open_fake.SETTINGS = {"fake_speed": float}

Before anything opens, each given setting is converted to its declared type (``--set
fake_speed=abc`` is a one-line error, not a ValueError deep inside the backend), and when every
chosen provider declares its settings, an unknown key is refused with "did you mean" instead of
being ignored. A provider that declares nothing (a plug-in written before this contract) may
read any key, so with one of those chosen unknown keys pass; a provider the tree never uses (the
VLM of a tree with no ``ask``) is never built, so it reads none.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from tracer_bt.errors import did_you_mean
from tracer_bt.providers import ProviderError

__all__ = ["check_settings"]

_NAMES = {float: "a number", int: "a whole number", bool: "true or false", str: "text",
          dict: "a group of settings (--set KEY.FIELD=VALUE)"}  # fmt: skip


def _convert(key: str, value: Any, kind: type) -> Any:
    ok = {
        float: isinstance(value, int | float) and not isinstance(value, bool),
        int: isinstance(value, int) and not isinstance(value, bool),
        bool: isinstance(value, bool),
        str: isinstance(value, str | int | float) and not isinstance(value, bool),
        dict: isinstance(value, Mapping),
    }.get(kind, True)
    if ok and kind is float and not math.isfinite(value):
        ok = False
    if not ok:
        raise ProviderError(
            f"--set {key}={value!r}: expected {_NAMES.get(kind, kind.__name__)}, "
            f"got {type(value).__name__} {value!r}"
        )
    return kind(value) if kind in (float, str) else value


def check_settings(
    extra: Mapping[str, Any], providers: Sequence[tuple[str, Callable[..., Any]]]
) -> dict[str, Any]:
    """``extra`` with each declared setting converted to its type; unknown keys refused.

    Args:
        extra: the settings (``--set``, nested by dotted keys).
        providers: ``(label, factory)`` of each provider the run builds, e.g.
            ``("backend 'fake'", open_fake)``; one the tree never uses is left out (it reads
            nothing, and is not even imported).

    Raises:
        ProviderError: a value of the wrong type, or a key no provider of the run reads.
    """
    declared: dict[str, type] = {}
    strict = True
    for _, factory in providers:
        settings = getattr(factory, "SETTINGS", None)
        if isinstance(settings, Mapping):
            declared.update(settings)
        else:  # a provider that does not say what it reads may read anything
            strict = False
    out = dict(extra)
    for key, value in extra.items():
        if key in declared:
            out[key] = _convert(key, value, declared[key])
        elif strict:
            chosen = ", ".join(label for label, _ in providers)
            hint = did_you_mean(key, declared)
            known = ", ".join(sorted(declared)) or "none"
            raise ProviderError(
                f"unknown setting --set {key}=...{'; ' + hint if hint else ''} "
                f"(the settings of {chosen}: {known})"
            )
    return out
