"""ABB backend: EGM driver, the Robot over it, and a two-controller stub for loopback tests."""

from __future__ import annotations

from typing import TYPE_CHECKING

__all__ = ["AbbRobot", "EgmControllerStub", "EgmDriver", "StubConfig", "open_abb"]

if TYPE_CHECKING:
    from robots.abb.driver import EgmDriver
    from robots.abb.robot import AbbRobot
    from robots.abb.session import open_abb
    from robots.abb.stub import EgmControllerStub, StubConfig

_WHERE = {
    "AbbRobot": "robots.abb.robot",
    "EgmDriver": "robots.abb.driver",
    "EgmControllerStub": "robots.abb.stub",
    "StubConfig": "robots.abb.stub",
    "open_abb": "robots.abb.session",
}


def __getattr__(name: str):
    if name in _WHERE:
        import importlib

        return getattr(importlib.import_module(_WHERE[name]), name)
    raise AttributeError(f"module 'robots.abb' has no attribute {name!r}")
