"""Where skills come from: the ``@register_skill`` decorator and installed plug-ins.

A skill is usable by name in YAML once it is registered. Skills in this repository register by
decorator when their package is imported; third-party packages declare an entry point in the
group ``tracer_bt.skills`` that names either a module (importing it runs its decorators) or a
:class:`~tracer_bt.skill.Skill` subclass (registered under its ``skill_name`` or, when it has
none, under the entry point's name)::

    [project.entry-points."tracer_bt.skills"]
    my_skills = "my_package.skills"              # a module
    wave = "my_package.wave:Wave"                # a class

A plug-in that fails to import (or whose skill takes a name already registered) is reported
once as a warning naming its distribution, and the skills it registered before failing are
removed again: only the trees that use its skills fail, with an "unknown skill" message that
names the broken plug-in, and ``validate`` of every other tree still passes. tracer-bt's own
entry points load first, so a plug-in's clash with a built-in skill blames the plug-in
(:mod:`tracer_bt.plugins`). ``load_plugins(strict=True)`` raises :class:`PluginError` instead.
"""

from __future__ import annotations

import dataclasses
import inspect
import re
import typing
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from tracer_bt import plugins
from tracer_bt import skill as _skill_module
from tracer_bt.errors import SkillError, did_you_mean
from tracer_bt.skill import Skill, register_skill, registered_skills

__all__ = [
    "ENTRY_POINT_GROUP",
    "ParamInfo",
    "PluginError",
    "SkillInfo",
    "available_skills",
    "get_skill",
    "load_plugins",
    "param_docs",
    "skill_info",
]

ENTRY_POINT_GROUP = "tracer_bt.skills"

# (entry point name, value) -> the skills it registered; an entry point is imported once.
_LOADED: dict[tuple[str, str], tuple[str, ...]] = {}
# (entry point name, value) -> why it failed to load (it is then left out).
_FAILED: dict[tuple[str, str], str] = {}
# skill name -> "entry point name (distribution)" it came from, for `tracer-bt skills`.
_SOURCES: dict[str, str] = {}


class PluginError(SkillError):
    """An installed plug-in (entry point) could not be imported or named no skill."""


@dataclass(frozen=True)
class ParamInfo:
    """One parameter of a skill: name, type as written, default (``required`` when none), doc.

    ``doc`` is the parameter's entry in the ``Attributes:`` (or ``Args:``) section of the
    ``Params`` docstring, Google style, as the skills write them ("" when it has none).
    """

    name: str
    type: str
    default: Any = None
    required: bool = False
    doc: str = ""


@dataclass(frozen=True)
class SkillInfo:
    """What ``tracer-bt skills`` shows about one skill."""

    name: str
    cls: str  # "module.QualName"
    doc: str  # first paragraph of the class docstring
    params: tuple[ParamInfo, ...]
    source: str  # "decorator" or "entry point NAME (DISTRIBUTION)"
    params_doc: str = ""  # first paragraph of the Params docstring (often the units and frame)


def _register(ep: metadata.EntryPoint) -> set[str]:
    """Import one entry point and register what it names; returns the skill names added."""
    before = set(registered_skills())
    obj = ep.load()
    if inspect.isclass(obj):
        if not issubclass(obj, Skill):
            raise PluginError(f"names {obj!r}, not a Skill subclass")
        if obj.skill_name not in registered_skills():
            register_skill(obj.skill_name or ep.name)(obj)
        return {obj.skill_name}
    if inspect.ismodule(obj):
        return set(registered_skills()) - before
    raise PluginError(f"names {obj!r}: expected a module or class")


def _load_one(ep: metadata.EntryPoint) -> tuple[str, ...]:
    """Import one entry point; a failure is reported once and leaves none of its skills behind.

    Raises:
        PluginError: it failed (kept in ``_FAILED`` for ``strict`` callers).
    """
    before = set(registered_skills())
    try:
        added = _register(ep)
    except Exception as exc:  # any import-time failure of third-party code
        for name in set(registered_skills()) - before:
            _skill_module._REGISTRY.pop(name, None)
        reason = str(exc) if isinstance(exc, PluginError) else f"{type(exc).__name__}: {exc}"
        plugins.report_broken(ENTRY_POINT_GROUP, ep, reason)
        _FAILED[(ep.name, ep.value)] = f"skill plug-in {plugins.where(ep)} failed to load: {reason}"
        return ()
    for name in added:
        _SOURCES.setdefault(name, plugins.where(ep))
    return tuple(sorted(added))


def load_plugins(*, strict: bool = False) -> dict[str, tuple[str, ...]]:
    """Import every ``tracer_bt.skills`` entry point not imported yet.

    Entry points are re-discovered on each call (a package installed or added to ``sys.path``
    since the last call is seen) but each is imported only once; a broken one is tried once,
    reported once (a warning naming its distribution) and then left out.

    Args:
        strict: raise on a broken plug-in instead of leaving it out.

    Returns:
        ``{entry point name: skill names it registered}`` for every entry point loaded so far
        (``()`` for a broken one).

    Raises:
        PluginError: with ``strict``, a plug-in failed to import or named something that is
            not a skill.
    """
    result: dict[str, tuple[str, ...]] = {}
    for ep in plugins.entry_points(ENTRY_POINT_GROUP):
        key = (ep.name, ep.value)
        if key not in _LOADED:
            _LOADED[key] = _load_one(ep)
        if strict and key in _FAILED:
            raise PluginError(_FAILED[key])
        result[ep.name] = _LOADED[key]
    return result


def available_skills() -> dict[str, type[Skill[Any]]]:
    """Every usable skill by name: decorated ones plus those of installed plug-ins.

    A broken plug-in is left out (and reported once as a warning): see :func:`load_plugins`.
    """
    load_plugins()
    return registered_skills()


def get_skill(name: str) -> type[Skill[Any]]:
    """The skill class registered as ``name``.

    Raises:
        SkillError: no such skill; the message lists the close names and all known ones.
    """
    skills = available_skills()
    if name in skills:
        return skills[name]
    hint = did_you_mean(name, skills)
    known = ", ".join(sorted(skills)) or "(none registered)"
    broken = plugins.broken_hint(ENTRY_POINT_GROUP)
    raise SkillError(
        f"unknown skill {name!r}{'; ' + hint if hint else ''} (known: {known}){broken}"
    )


def _type_name(tp: Any) -> str:
    if isinstance(tp, str):
        return tp
    if typing.get_origin(tp) is typing.Annotated:  # a vocabulary name: "affordance"
        kind = next((getattr(m, "kind", "") for m in tp.__metadata__ if hasattr(m, "kind")), "")
        return kind or _type_name(typing.get_args(tp)[0])
    if isinstance(tp, type):
        return tp.__name__
    return str(tp).replace("typing.", "")


_SECTIONS = ("Attributes:", "Args:", "Parameters:")
_ENTRY = re.compile(r"^    (\w+)(?: \([^)]*\))?: ?(.*)$")  # "    name (type): text"


def param_docs(params_cls: type) -> dict[str, str]:
    """Each documented field of a ``Params`` class: its Google-style ``Attributes:`` entry.

    Continuation lines are joined with spaces; a blank line or an unindented line ends the
    section. Fields without an entry are left out. A field inherited from a base ``Params``
    keeps the entry of the base that documents it (the class's own entry wins).
    """
    out: dict[str, str] = {}
    for base in reversed(params_cls.__mro__[1:]):
        if base is not object and "__doc__" in base.__dict__:
            out.update(_own_param_docs(base))
    out.update(_own_param_docs(params_cls))
    return out


def _own_param_docs(params_cls: type) -> dict[str, str]:
    """The ``Attributes:`` entries of one class's own docstring."""
    out: dict[str, str] = {}
    inside, current = False, None
    for line in inspect.cleandoc(params_cls.__dict__.get("__doc__") or "").splitlines():
        if line.strip() in _SECTIONS:
            inside, current = True, None
        elif not inside:
            continue
        elif not line.startswith(" "):  # a blank line or the next section
            inside, current = False, None
        elif entry := _ENTRY.match(line):
            current = entry.group(1)
            out[current] = entry.group(2).strip()
        elif current is not None and line.startswith("        "):
            out[current] = f"{out[current]} {line.strip()}".strip()
    return out


def skill_info(cls: type[Skill[Any]]) -> SkillInfo:
    """Describe a skill class: its parameters (name, type, default) and docstring.

    Args:
        cls: a registered :class:`Skill` subclass.
    """
    try:
        hints = typing.get_type_hints(cls.Params, include_extras=True)
    except Exception:  # unresolvable forward references: fall back to the annotation text
        hints = {}
    params = []
    docs = param_docs(cls.Params)
    for f in dataclasses.fields(cls.Params):
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = None
        type_name = _type_name(hints.get(f.name, f.type))
        params.append(ParamInfo(f.name, type_name, default, required, docs.get(f.name, "")))
    first = _summary(inspect.getdoc(cls) or "", cls.__name__)
    name = cls.skill_name or cls.__name__
    return SkillInfo(
        name=name,
        cls=f"{cls.__module__}.{cls.__qualname__}",
        doc=first,
        params=tuple(params),
        source=_SOURCES.get(name, "decorator"),
        params_doc=_summary(cls.Params.__dict__.get("__doc__") or "", cls.Params.__name__),
    )


def _summary(doc: str, name: str) -> str:
    """First paragraph of a docstring on one line ("" for a dataclass's generated signature)."""
    if doc.startswith(f"{name}("):  # what @dataclass writes when the class has no docstring
        return ""
    return inspect.cleandoc(doc).split("\n\n", 1)[0].replace("\n", " ").strip()
