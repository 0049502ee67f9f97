"""Entry points, the one way tracer-bt finds what installed packages add.

Skills, backends, perception models, VLMs and CLI verbs are all found through entry-point
groups (the groups and their contracts are in docs/architecture.md "Seams"). This module holds
what the groups share:

- **Order**: tracer-bt's own entry points come first, then the plug-ins' by distribution and
  name, so a plug-in can never take a name tracer-bt ships, and a name clash is always detected
  while the plug-in loads and blamed on the plug-in.
- **Clashes**: two entry points with one name in one group keep the first (see Order) and warn
  once, naming the plug-in's distribution.
- **Broken plug-ins**: an entry point that fails to import is reported once as a warning that
  names its distribution; what it would have added is missing, so only the trees (or verbs)
  that use it fail, and their "unknown ..." messages mention the broken plug-in.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from importlib import metadata

__all__ = [
    "BrokenPlugin",
    "OWN_DISTRIBUTION",
    "broken_hint",
    "broken_plugins",
    "distribution",
    "entry_points",
    "forget_broken",
    "report_broken",
    "unique_entry_points",
    "where",
]

OWN_DISTRIBUTION = "tracer-bt"

log = logging.getLogger("tracer_bt.plugins")


@dataclass(frozen=True)
class BrokenPlugin:
    """An entry point that failed to import (or named the wrong kind of object)."""

    group: str
    name: str
    value: str
    distribution: str
    reason: str

    def __str__(self) -> str:
        return (
            f"plug-in {self.distribution} (entry point {self.name!r} = {self.value!r} in "
            f"{self.group}) failed to load: {self.reason}"
        )


# (group, name, value) -> what went wrong; each broken entry point is reported once.
_BROKEN: dict[tuple[str, str, str], BrokenPlugin] = {}
_WARNED_CLASHES: set[tuple[str, str, str]] = set()


def distribution(ep: metadata.EntryPoint) -> str:
    """The name of the distribution that declares ``ep`` (``?`` when unknown)."""
    dist = getattr(ep, "dist", None)
    if dist is None:
        return "?"
    try:
        return str(dist.metadata["Name"] or dist.name)
    except Exception:  # a broken dist-info: the name is all we wanted
        return str(getattr(dist, "name", "?"))


def _is_own(ep: metadata.EntryPoint) -> bool:
    return distribution(ep).lower().replace("_", "-") == OWN_DISTRIBUTION


def where(ep: metadata.EntryPoint) -> str:
    """``entry point 'name' = 'value' (distribution D)``, for messages."""
    return f"entry point {ep.name!r} = {ep.value!r} (distribution {distribution(ep)})"


def entry_points(group: str) -> list[metadata.EntryPoint]:
    """Every entry point of ``group``: tracer-bt's own first, then by distribution and name.

    Re-read on each call, so a package installed (or put on ``sys.path``) since is seen.
    """
    found = metadata.entry_points(group=group)
    return sorted(found, key=lambda ep: (not _is_own(ep), distribution(ep), ep.name, ep.value))


def unique_entry_points(group: str, kind: str) -> dict[str, metadata.EntryPoint]:
    """``{name: entry point}`` of ``group``, the first of each name kept (see :func:`entry_points`).

    Args:
        group: entry-point group.
        kind: what the names are ("backend", "verb"), for the clash warning.
    """
    out: dict[str, metadata.EntryPoint] = {}
    for ep in entry_points(group):
        kept = out.setdefault(ep.name, ep)
        if kept is ep or kept.value == ep.value and distribution(kept) == distribution(ep):
            continue
        key = (group, ep.name, ep.value)
        if key not in _WARNED_CLASHES:
            _WARNED_CLASHES.add(key)
            log.warning(
                "plug-in %s: %s %r is already provided by %s (%s); the plug-in's is ignored",
                distribution(ep),
                kind,
                ep.name,
                distribution(kept),
                kept.value,
            )
    return out


def report_broken(group: str, ep: metadata.EntryPoint, reason: str) -> BrokenPlugin:
    """Remember that ``ep`` failed to load and warn about it (once per entry point)."""
    key = (group, ep.name, ep.value)
    if key not in _BROKEN:
        _BROKEN[key] = BrokenPlugin(group, ep.name, ep.value, distribution(ep), reason)
        log.warning("%s", _BROKEN[key])
    return _BROKEN[key]


def broken_plugins(group: str | None = None) -> list[BrokenPlugin]:
    """Entry points that failed to load so far (of ``group``, or of every group)."""
    return [b for b in _BROKEN.values() if group is None or b.group == group]


def broken_hint(group: str) -> str:
    """``"; plug-in(s) that failed to load: D1, D2"`` for an "unknown name" message, or ""."""
    names = sorted({b.distribution for b in broken_plugins(group)})
    return f"; plug-in(s) that failed to load: {', '.join(names)}" if names else ""


def forget_broken() -> None:
    """Forget the broken entry points seen so far (tests; a fixed install is then re-tried)."""
    _BROKEN.clear()
    _WARNED_CLASHES.clear()
