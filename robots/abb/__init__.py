"""ABB backend: EGM channels and their health, the driver (on a thread or in its own process),
the Robot over it, and a two-controller stub for loopback tests.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__all__ = [
    "AbbRobot",
    "EgmChannel",
    "EgmControllerStub",
    "EgmDriver",
    "EgmProcess",
    "LinkHealth",
    "StubConfig",
    "open_abb",
]

if TYPE_CHECKING:
    from tracer_bt.robots.abb.channel import EgmChannel
    from tracer_bt.robots.abb.driver import EgmDriver
    from tracer_bt.robots.abb.health import LinkHealth
    from tracer_bt.robots.abb.process import EgmProcess
    from tracer_bt.robots.abb.robot import AbbRobot
    from tracer_bt.robots.abb.session import open_abb
    from tracer_bt.robots.abb.stub import EgmControllerStub, StubConfig

_WHERE = {
    "AbbRobot": "tracer_bt.robots.abb.robot",
    "EgmDriver": "tracer_bt.robots.abb.driver",
    "EgmChannel": "tracer_bt.robots.abb.channel",
    "EgmProcess": "tracer_bt.robots.abb.process",
    "LinkHealth": "tracer_bt.robots.abb.health",
    "EgmControllerStub": "tracer_bt.robots.abb.stub",
    "StubConfig": "tracer_bt.robots.abb.stub",
    "open_abb": "tracer_bt.robots.abb.session",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        import importlib

        return getattr(importlib.import_module(_WHERE[name]), name)
    raise AttributeError(f"module 'tracer_bt.robots.abb' has no attribute {name!r}")
