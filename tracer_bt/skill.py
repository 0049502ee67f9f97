"""The skill contract: a py_trees behaviour with typed parameters and a non-blocking body.

A skill is usable by name in YAML once registered::

    @register_skill("wave")
    class Wave(Skill["Wave.Params"]):
        \"\"\"Wave one arm.\"\"\"

        @dataclass
        class Params:
            arm: Literal["left", "right"] = "left"
            times: int = 2

        def start(self) -> None:          # kick off work; must not block
            self.handle = self.context.robot.move_joints(...)

        def poll(self) -> py_trees.common.Status:   # called every tick while RUNNING
            return self.finished(self.handle)

``Skill["Wave.Params"]`` tells a type checker what ``self.params`` holds, so
``self.params.arm`` type-checks (a bare ``Skill`` leaves it ``Any``); at run time the nested
``Params`` class alone decides what the loader builds. ``Params`` is checked when the tree
loads (names, types, required values), not when the leaf ticks. ``halt()`` is called when the
leaf is interrupted (halt, timeout, Ctrl-C); it must cancel whatever ``start()`` began. (The
hook is not called ``stop``: ``stop(new_status)`` is py_trees' own life-cycle method, and
overriding it breaks every composite above the leaf.)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, ClassVar, Generic, TypeVar, cast

import py_trees

from tracer_bt.context import RunContext
from tracer_bt.errors import SkillError
from tracer_bt.failures import Failure, FailureKind
from tracer_bt.node_kinds import NodeKind

__all__ = ["Skill", "register_skill", "registered_skills"]

Status = py_trees.common.Status

#: What ``self.params`` holds: the skill's own ``Params`` dataclass.
P = TypeVar("P")

# One shared placeholder until the runner's setup(context=...): building a RunContext (and its
# random generator) per skill showed up in load profiles of 1000-node trees.
_UNSET_CONTEXT = RunContext()


class Skill(py_trees.behaviour.Behaviour, Generic[P]):
    """Base class of every skill. Override ``start`` and ``poll``; ``halt`` when it moves things.

    ``P`` is the type of ``self.params``: subclass ``Skill["MySkill.Params"]`` (the nested class,
    named as a string because the class body is not defined yet).
    """

    skill_name: ClassVar[str] = ""
    node_kind: ClassVar[NodeKind] = NodeKind.SKILL  # how renderers and the runner see it
    #: Context providers the skill uses (``tracer_bt.providers.needed``); a run opens only those
    #: a tree needs. ``()`` for a skill that uses no affordance model.
    providers: ClassVar[tuple[str, ...]] = ("perception",)

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "stop" in cls.__dict__:
            raise SkillError(
                f"{cls.__qualname__} overrides stop(): that is py_trees' life-cycle method "
                "(stop(new_status)); override halt() to cancel what start() began"
            )

    @dataclasses.dataclass
    class Params:
        """No parameters."""

    params: P  # the loader builds it from the tree's ``params:`` (an instance of ``Params``)

    def __init__(self, name: str, params: P | None = None):
        super().__init__(name=name)
        # Params() is the subclass's own dataclass, which P names; the base's type can't say so.
        self.params = params if params is not None else cast(P, self.Params())
        self.context: RunContext = _UNSET_CONTEXT  # replaced by setup(context=...)
        self.reason: str = ""  # why the last run failed, for the journal and the status tree
        self.failure: Failure | None = None  # the same with its kind (None: no kind given)
        self._in_progress = False  # start() was called and terminate() not since

    @property
    def in_progress(self) -> bool:
        """``start()`` was called and the leaf was not terminated since.

        True also for a leaf interrupted inside ``start()`` (a blocking start aborted by the stop
        path): py_trees never set it RUNNING, so stopping the tree skips it, and the stop path
        halts such leaves itself (:class:`tracer_bt.halt.StopPath`).
        """
        return self._in_progress

    # -- py_trees life cycle (not overridden by skills) -------------------------------------
    def setup(self, **kwargs: Any) -> None:
        context = kwargs.get("context")
        if context is not None:
            self.context = context

    def initialise(self) -> None:
        self.reason = ""
        self.failure = None
        self._in_progress = True
        self.start()

    def update(self) -> Status:
        if self.reason:  # start() already failed
            return Status.FAILURE
        return self.poll()

    def terminate(self, new_status: Status) -> None:
        self._in_progress = False
        if new_status == Status.INVALID:
            self.halt()

    # -- the contract -----------------------------------------------------------------------
    def start(self) -> None:
        """Begin the work (non-blocking). Call ``self.fail(reason)`` if it cannot start."""

    def poll(self) -> Status:
        """Report progress: RUNNING, SUCCESS or ``self.fail(reason)``."""
        return Status.SUCCESS

    def halt(self) -> None:
        """Cancel what ``start`` began (the leaf was interrupted); must not block."""

    # -- helpers ----------------------------------------------------------------------------
    def fail(self, reason: str | Failure, kind: FailureKind | None = None) -> Status:
        """Record why the skill failed and return FAILURE.

        Args:
            reason: the failure (kind and message), or just its message.
            kind: the kind of a failure given as a message (``None``: none given); the journal's
                ``skill_failure`` event carries it beside the reason.
        """
        if isinstance(reason, Failure):
            self.failure = reason
        else:
            self.failure = Failure(kind, reason) if kind is not None else None
        message = str(reason)
        self.reason = message
        self.feedback_message = message
        self.context.record(
            "skill_failure",
            node=self.name,
            skill=self.skill_name,
            reason=message,
            kind=self.failure.kind.value if self.failure is not None else None,
        )
        return Status.FAILURE


_REGISTRY: dict[str, type[Skill[Any]]] = {}

S = TypeVar("S", bound=type[Skill[Any]])


def register_skill(name: str) -> Callable[[S], S]:
    """Class decorator: make a :class:`Skill` subclass usable as ``skill: <name>`` in YAML.

    Raises:
        SkillError: not a Skill subclass, ``Params`` not a dataclass, no docstring of its
            own, or ``name`` taken by another class.
    """

    def wrap(cls: S) -> S:
        if not (isinstance(cls, type) and issubclass(cls, Skill)):
            raise SkillError(
                f"@register_skill({name!r}) must decorate a Skill subclass, got {cls!r}"
            )
        if not dataclasses.is_dataclass(cls.Params):
            raise SkillError(f"skill {name!r}: {cls.__name__}.Params must be a dataclass")
        if not (cls.__dict__.get("__doc__") or "").strip():  # an inherited one would mislead
            raise SkillError(
                f"skill {name!r}: {cls.__name__} needs a docstring (its first line is what "
                "`tracer-bt skills` shows: say what the skill does)"
            )
        existing = _REGISTRY.get(name)
        if existing is not None and existing is not cls:
            where = f"{existing.__module__}.{existing.__qualname__}"
            raise SkillError(f"skill name {name!r} is already registered by {where}")
        cls.skill_name = name
        _REGISTRY[name] = cls
        return cls

    return wrap


def registered_skills() -> dict[str, type[Skill[Any]]]:
    """Skills registered so far (by decorator). Entry points are loaded by the registry module."""
    return dict(_REGISTRY)
