"""Skills in tree files: which classes a load sees, and building one ``skill`` node.

The runtime's registry (``tracer_bt.registry``, entry points included) is preferred when it
exists; it is imported lazily, at load time, since entry points import their packages.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Mapping
from typing import Any

from tracer_bt import plugins
from tracer_bt.errors import did_you_mean
from tracer_bt.loader.diagnostics import Collector
from tracer_bt.loader.params import build_params
from tracer_bt.loader.yamlpos import YMap
from tracer_bt.skill import Skill, registered_skills

__all__ = ["build_skill", "default_skills"]


def default_skills() -> dict[str, type[Skill[Any]]]:
    """The runtime registry's skills (entry points included) when it exists, else decorated ones."""
    if importlib.util.find_spec("tracer_bt.registry") is not None:
        from tracer_bt import registry  # noqa: PLC0415 - lazily: entry points load packages

        return dict(registry.available_skills())
    return registered_skills()


def build_skill(
    skill_name: str,
    name: str | None,
    raw_params: Any,
    body: YMap,
    path: str,
    skills: Mapping[str, type[Skill[Any]]],
    out: Collector,
) -> Skill[Any] | None:
    """``cls(name, cls.Params(**typed params))`` for a skill node; ``None`` after reporting."""
    cls = skills.get(skill_name)
    if cls is None:
        hint = did_you_mean(skill_name, skills) or (
            f"registered skills: {', '.join(sorted(skills)) or 'none'}"
        )
        hint += plugins.broken_hint("tracer_bt.skills")  # its skills may be the missing one
        out.error(body.marks["skill"], f"{path}.skill", f"unknown skill {skill_name!r}", hint)
        return None
    params = build_params(skill_name, cls.Params, raw_params, f"{path}.params", out)
    if params is None:
        return None
    try:
        return cls(name or skill_name, params)
    except Exception as exc:  # noqa: BLE001 - the skill's constructor, named to the user
        message = f"skill {skill_name!r} could not be created: {type(exc).__name__}: {exc}"
        out.error(body.mark, path, message)
        return None
