"""Backends, perception models and VLMs, chosen by name and imported only when used.

``tracer-bt run fold_hoodie --backend abb --vlm scripted`` names providers; each name maps to a
``"module:attr"`` string, so choosing ``oracle`` never imports torch and ``validate`` never
imports mujoco. Installed packages add names through the entry-point groups
``tracer_bt.backends``, ``tracer_bt.perception`` and ``tracer_bt.vlms``.

The factories' contracts (docs/contracts.md "Provider seams"):

- backend: ``open(task: TaskInfo, options: RunOptions) -> Session``; a Session has ``robot``,
  ``world`` (or ``None``), ``describe() -> dict``, ``snapshot(path)`` and ``close()``.
- perception / VLM: ``factory(session) -> AffordanceModel`` / ``VLM``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

from tracer_bt.errors import TracerError, did_you_mean

__all__ = [
    "BACKENDS",
    "PERCEPTION",
    "VLMS",
    "ProviderError",
    "ProviderRegistry",
    "RunOptions",
    "no_provider",
]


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

    def __post_init__(self) -> None:
        if not self.rate_hz > 0:
            raise ProviderError(f"rate_hz must be > 0, got {self.rate_hz!r}")
        if self.timeout_s is not None and not self.timeout_s > 0:
            raise ProviderError(f"timeout_s must be > 0 (or None), got {self.timeout_s!r}")
        if self.run_dir is not None:
            self.run_dir = Path(self.run_dir)


class ProviderRegistry:
    """Names -> lazily imported factories for one kind of provider.

    Args:
        kind: what the providers are, for messages ("backend", "perception model", "VLM").
        group: entry-point group that adds names.
        builtins: ``{name: "module:attr"}`` shipped with tracer-bt.
        install_hint: what to install when a built-in's module is missing.
    """

    def __init__(
        self, kind: str, group: str, builtins: Mapping[str, str], install_hint: str = ""
    ) -> None:
        self.kind = kind
        self.group = group
        self._builtins = dict(builtins)
        self._extra: dict[str, str | Callable[..., Any]] = {}
        self.install_hint = install_hint

    def register(self, name: str, target: str | Callable[..., Any]) -> None:
        """Add (or replace) a provider at run time: ``"module:attr"`` or a callable."""
        self._extra[name] = target

    def unregister(self, name: str) -> None:
        """Remove a provider added with :meth:`register` (no error when absent)."""
        self._extra.pop(name, None)

    def targets(self) -> dict[str, str | Callable[..., Any]]:
        """Every known name and what it points to (entry points found now included)."""
        found: dict[str, str | Callable[..., Any]] = dict(self._builtins)
        for ep in metadata.entry_points(group=self.group):
            found.setdefault(ep.name, ep.value)
        found.update(self._extra)
        return found

    def names(self) -> list[str]:
        """Sorted names, for ``--help`` and error messages."""
        return sorted(self.targets())

    def resolve(self, name: str) -> Callable[..., Any]:
        """Import and return the factory registered as ``name``.

        Raises:
            ProviderError: unknown name (with "did you mean" and the valid names), or a
                module that cannot be imported (naming the module and what to install).
        """
        targets = self.targets()
        if name not in targets:
            hint = did_you_mean(name, targets)
            raise ProviderError(
                f"unknown {self.kind} {name!r}{'; ' + hint if hint else ''}"
                f" (choose from: {', '.join(sorted(targets))})"
            )
        target = targets[name]
        if callable(target):
            return target
        module_name, _, attr = target.partition(":")
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:
            missing = getattr(exc, "name", None) or module_name
            hint = f"; {self.install_hint}" if self.install_hint else ""
            raise ProviderError(
                f"{self.kind} {name!r} needs module {module_name!r}, which failed to import "
                f"(missing: {missing!r}: {exc}){hint}"
            ) from exc
        try:
            obj = module
            for part in attr.split(".") if attr else ():
                obj = getattr(obj, part)
        except AttributeError as exc:
            raise ProviderError(
                f"{self.kind} {name!r}: {module_name!r} has no attribute {attr!r} ({target})"
            ) from exc
        if not callable(obj):
            raise ProviderError(f"{self.kind} {name!r}: {target} is not callable")
        return obj


def no_provider(session: Any) -> None:
    """The ``none`` perception / VLM: for trees that need none (leaves that ask for one fail)."""
    return None


_SIM_HINT = "install the simulation extras: pip install 'tracer-bt[sim]'"

BACKENDS = ProviderRegistry(
    "backend",
    "tracer_bt.backends",
    {
        "mujoco": "tracer_bt.robots.session:open_sim",
        "abb": "tracer_bt.robots.abb.session:open_abb",
        "fake": "tracer_bt.testing:open_fake",
    },
    _SIM_HINT,
)
PERCEPTION = ProviderRegistry(
    "perception model",
    "tracer_bt.perception",
    {
        "oracle": "tracer_bt.perception.oracle:OracleAffordance",
        "none": "tracer_bt.providers:no_provider",
    },
    _SIM_HINT,
)
VLMS = ProviderRegistry(
    "VLM",
    "tracer_bt.vlms",
    {
        "oracle": "tracer_bt.perception.vlm.oracle:OracleVLM",
        "scripted": "tracer_bt.testing:ScriptedVLM",
        "none": "tracer_bt.providers:no_provider",
    },
    _SIM_HINT,
)
