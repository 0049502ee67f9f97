"""tracer-bt: behaviour trees for deformable-object manipulation (the TRACER method).

The public face: what a user needs to load, draw and run a tree and to write a skill::

    import tracer_bt as tb

    tree = tb.load_tree("fold_towel")                  # TreeLoadError lists every problem
    print(tb.render(tree.root, "unicode"))
    result = tb.run_task("fold_towel", tb.RunOptions(seed=3, timeout_s=120))

Import-light on purpose (``tracer-bt validate`` and ``show`` start in well under 0.5 s): only
the errors and the skill base class are imported eagerly; every other name is imported on
first use through the module ``__getattr__`` (PEP 562), so ``import tracer_bt`` pulls in
neither the loader nor the runner, and never torch, mujoco or pinocchio.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from tracer_bt.errors import (
    Diagnostic,
    PerceptionError,
    RobotError,
    SkillError,
    TracerError,
    TreeLoadError,
    VLMError,
)
from tracer_bt.skill import Skill, register_skill

if TYPE_CHECKING:  # what type checkers and IDEs see; at run time these come lazily
    from tracer_bt.context import RunContext
    from tracer_bt.failures import Failure, FailureKind
    from tracer_bt.geometry import Pose
    from tracer_bt.journal import Journal, read_journal
    from tracer_bt.launch import run_task
    from tracer_bt.loader import (
        LoadedTree,
        TaskInfo,
        find_tree,
        list_trees,
        load_tree,
        validate_files,
    )
    from tracer_bt.providers import ProviderError, RunOptions
    from tracer_bt.registry import available_skills, get_skill, skill_info
    from tracer_bt.render import render
    from tracer_bt.replay import Replay
    from tracer_bt.runner import Runner, RunResult

__version__ = "0.1.0"

#: Lazily imported public names: name -> the module that defines it.
_LAZY: dict[str, str] = {
    "Failure": "tracer_bt.failures",
    "FailureKind": "tracer_bt.failures",
    "Journal": "tracer_bt.journal",
    "LoadedTree": "tracer_bt.loader",
    "Pose": "tracer_bt.geometry",
    "ProviderError": "tracer_bt.providers",
    "Replay": "tracer_bt.replay",
    "RunContext": "tracer_bt.context",
    "RunOptions": "tracer_bt.providers",
    "RunResult": "tracer_bt.runner",
    "Runner": "tracer_bt.runner",
    "TaskInfo": "tracer_bt.loader",
    "available_skills": "tracer_bt.registry",
    "find_tree": "tracer_bt.loader",
    "get_skill": "tracer_bt.registry",
    "list_trees": "tracer_bt.loader",
    "load_tree": "tracer_bt.loader",
    "read_journal": "tracer_bt.journal",
    "render": "tracer_bt.render",
    "run_task": "tracer_bt.launch",
    "skill_info": "tracer_bt.registry",
    "validate_files": "tracer_bt.loader",
}

__all__ = [  # every name is also checked to import by tests/core/test_public_api.py
    "Diagnostic",
    "Failure",
    "FailureKind",
    "Journal",
    "LoadedTree",
    "PerceptionError",
    "Pose",
    "ProviderError",
    "Replay",
    "RobotError",
    "RunContext",
    "RunOptions",
    "RunResult",
    "Runner",
    "Skill",
    "SkillError",
    "TaskInfo",
    "TracerError",
    "TreeLoadError",
    "VLMError",
    "available_skills",
    "find_tree",
    "get_skill",
    "list_trees",
    "load_tree",
    "read_journal",
    "register_skill",
    "render",
    "run_task",
    "skill_info",
    "validate_files",
]


def __getattr__(name: str) -> Any:
    """Import a public name on first use (and keep it, so the next access is a plain lookup)."""
    module = _LAZY.get(name)
    if module is None:
        from tracer_bt.errors import did_you_mean

        hint = did_you_mean(name, __all__)
        raise AttributeError(
            f"module 'tracer_bt' has no attribute {name!r}" + (f" ({hint})" if hint else "")
        )
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
