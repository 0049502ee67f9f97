"""Backends, perception models and VLMs, chosen by name and imported only when used.

``tracer-bt run fold_hoodie --backend abb --vlm scripted`` names providers. Every name, tracer-bt's
own included, comes from an entry point (``"module:attr"``) in the groups
``tracer_bt.backends``, ``tracer_bt.perception`` and ``tracer_bt.vlms`` (pyproject.toml), and a
module is imported only when its name is chosen: choosing ``oracle`` never imports torch and
``validate`` never imports mujoco. A provider that a tree never needs is not even imported
(:func:`needed`): a tree with no ``ask`` runs without a VLM.

The factories' contracts (docs/architecture.md "Seams"):

- backend: ``open(task: TaskInfo, options: RunOptions) -> Session``
  (:class:`tracer_bt.protocols.Session`).
- perception / VLM: ``factory(session) -> AffordanceModel`` / ``VLM`` (or ``None``).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tracer_bt import plugins
from tracer_bt.errors import TracerError, did_you_mean

__all__ = [
    "BACKENDS",
    "PERCEPTION",
    "VLMS",
    "ProviderError",
    "ProviderRegistry",
    "RunOptions",
    "needed",
    "no_provider",
    "refuse_none",
    "users",
]


#: Fastest tick rate a run accepts [Hz] (EGM runs at 250 Hz; faster only burns ticks).
MAX_RATE_HZ = 1000.0


class ProviderError(TracerError):
    """An unknown provider name, or a provider whose module cannot be imported."""


@dataclass
class RunOptions:
    """How one run is set up (what ``tracer-bt run`` options fill in).

    Attributes:
        backend: backend name (``mujoco`` simulates, ``abb`` drives controllers over EGM).
        perception: affordance model name (``oracle`` = GT heatmaps from the simulator).
        vlm: VLM name (``oracle`` answers from the world's state).
        seed: seed of the scene and of ``RunContext.rng`` (``None``: drawn, then journalled).
        texture: garment texture name or image path (``None``: the backend's default).
        realtime: hold the tick rate against the wall clock even in simulation.
        video: ask the backend to record a video into the run folder.
        run_dir: the run folder (``None``: ``runs/<tree>-<timestamp>`` under the cwd).
        rate_hz: tick rate [Hz]; the simulation advances ``1 / rate_hz`` s per tick.
        timeout_s: halt the run after this much tree time [s] (``None``: no limit).
        extra: backend-specific settings (``--set key=value``).
        inject: faults to inject, ``KIND[=VALUE][@T]`` each (``--inject``, tracer_bt.inject).
    """

    backend: str = "mujoco"
    perception: str = "oracle"
    vlm: str = "oracle"
    seed: int | None = None
    texture: str | None = None
    realtime: bool = False
    video: bool = False
    run_dir: Path | None = None
    rate_hz: float = 50.0
    timeout_s: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    inject: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not 0 < self.rate_hz <= MAX_RATE_HZ:  # also refuses nan and inf (a run never ends)
            raise ProviderError(f"rate_hz must be in (0, {MAX_RATE_HZ}] Hz, got {self.rate_hz!r}")
        if self.timeout_s is not None and not 0 < self.timeout_s < math.inf:
            raise ProviderError(
                f"timeout_s must be a finite number > 0 (None: no limit), got {self.timeout_s!r}"
            )
        if self.run_dir is not None:
            self.run_dir = Path(self.run_dir)


class ProviderRegistry:
    """Names -> lazily imported factories for one kind of provider.

    Args:
        kind: what the providers are, for messages ("backend", "perception model", "VLM").
        group: entry-point group that declares the names (tracer-bt's own included).
        install_hint: what to install when one of tracer-bt's own providers cannot import.
    """

    def __init__(self, kind: str, group: str, install_hint: str = "") -> None:
        self.kind = kind
        self.group = group
        self._extra: dict[str, str | Callable[..., Any]] = {}
        self.install_hint = install_hint

    def register(self, name: str, target: str | Callable[..., Any]) -> None:
        """Add (or replace) a provider at run time: ``"module:attr"`` or a callable."""
        self._extra[name] = target

    def unregister(self, name: str) -> None:
        """Remove a provider added with :meth:`register` (no error when absent)."""
        self._extra.pop(name, None)

    def _entry_points(self) -> dict[str, Any]:
        return plugins.unique_entry_points(self.group, self.kind)

    def targets(self) -> dict[str, str | Callable[..., Any]]:
        """Every known name and what it points to (entry points found now included)."""
        found: dict[str, str | Callable[..., Any]] = {
            name: ep.value for name, ep in self._entry_points().items()
        }
        found.update(self._extra)
        return found

    def names(self) -> list[str]:
        """Sorted names, for ``--help`` and error messages."""
        return sorted(self.targets())

    def check(self, name: str) -> None:
        """Raise :class:`ProviderError` when ``name`` is unknown; imports nothing."""
        targets = self.targets()
        if name not in targets:
            hint = did_you_mean(name, targets)
            raise ProviderError(
                f"unknown {self.kind} {name!r}{'; ' + hint if hint else ''}"
                f" (choose from: {', '.join(sorted(targets))})"
            )

    def resolve(self, name: str) -> Callable[..., Any]:
        """Import and return the factory registered as ``name``.

        Raises:
            ProviderError: unknown name (with "did you mean" and the valid names), or a
                module that cannot be imported (naming the module, the plug-in's
                distribution, and what to install).
        """
        self.check(name)
        target = self.targets()[name]
        if callable(target):
            return target
        ep = self._entry_points().get(name) if name not in self._extra else None
        origin = plugins.distribution(ep) if ep is not None else None
        by = f" (from plug-in {origin})" if origin and origin != plugins.OWN_DISTRIBUTION else ""
        module_name, _, attr = target.partition(":")
        try:
            module = importlib.import_module(module_name)
        except Exception as exc:  # a plug-in's import-time failure: any exception
            hint = f"; {self.install_hint}" if self.install_hint and not by else ""
            raise ProviderError(
                f"{self.kind} {name!r}{by} needs module {module_name!r}, which failed to import "
                f"({type(exc).__name__}: {exc}){hint}"
            ) from exc
        try:
            obj = module
            for part in attr.split(".") if attr else ():
                obj = getattr(obj, part)
        except AttributeError as exc:
            raise ProviderError(
                f"{self.kind} {name!r}{by}: {module_name!r} has no attribute {attr!r} ({target})"
            ) from exc
        if not callable(obj):
            raise ProviderError(f"{self.kind} {name!r}{by}: {target} is not callable")
        return obj


def no_provider(session: Any) -> None:
    """The ``none`` perception / VLM: for trees that need none (leaves that ask for one fail)."""
    return None


no_provider.SETTINGS = {}  # type: ignore[attr-defined]  # reads no --set (run_settings)


_SIM_HINT = "install the simulation extras: pip install 'tracer-bt[sim]'"

BACKENDS = ProviderRegistry("backend", "tracer_bt.backends", _SIM_HINT)
PERCEPTION = ProviderRegistry("perception model", "tracer_bt.perception", _SIM_HINT)
VLMS = ProviderRegistry("VLM", "tracer_bt.vlms", _SIM_HINT)


def users(root: Any, provider: str) -> list[str]:
    """Names of the tree's nodes that use ``provider`` (``"vlm"``, ``"perception"``), in order."""
    out: list[str] = []
    stack = [root]
    while stack:
        node = stack.pop()
        if provider in getattr(type(node), "providers", ()):
            out.append(node.name)
        stack.extend(reversed(getattr(node, "children", ()) or ()))
    return out


def refuse_none(root: Any, tree: str, chosen: dict[str, str]) -> None:
    """Raise :class:`ProviderError` before a run starts when a provider the tree uses is ``none``.

    Args:
        root: the loaded tree.
        tree: its name, for the message.
        chosen: provider -> chosen name, e.g. ``{"vlm": "none", "perception": "oracle"}``.
    """
    flags = {"vlm": ("--vlm", VLMS), "perception": ("--perception", PERCEPTION)}
    for provider, name in chosen.items():
        if name != "none":
            continue
        nodes = users(root, provider)
        if nodes:
            flag, registry = flags[provider]
            shown = ", ".join(repr(n) for n in nodes[:3]) + (", ..." if len(nodes) > 3 else "")
            others = ", ".join(n for n in registry.names() if n != "none")
            raise ProviderError(
                f"tree {tree!r} uses a {registry.kind} in {len(nodes)} node(s) ({shown}), "
                f"but {flag} none gives it none; choose one of: {others}"
            )


def needed(root: Any) -> set[str]:
    """The context providers (``"vlm"``, ``"perception"``) that some node of the tree uses.

    A node class says what it uses in its ``providers`` class attribute: ``Ask`` declares
    ``("vlm",)``, :class:`~tracer_bt.skill.Skill` ``("perception",)`` (a skill that uses none
    sets ``providers = ()``); composites and decorators use none themselves.
    """
    out: set[str] = set()
    stack = [root]
    while stack:
        node = stack.pop()
        out.update(getattr(type(node), "providers", ()))
        stack.extend(getattr(node, "children", ()) or ())
    return out
