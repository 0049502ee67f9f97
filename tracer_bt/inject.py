"""Fault injection: break a run on purpose (``--inject``) and check it ends the way it should.

A fault is ``KIND[=VALUE][@T]``: ``T`` is the tree time [s] it starts at (default 0, from the
start), ``VALUE`` its strength. Each kind has a defined outcome; the arms end braked and the
journal complete (a ``fault_injected`` event when it starts):

================  ==========================================  ===================================
kind              what happens                                 outcome
================  ==========================================  ===================================
egm_loss=P        the ABB driver drops feedback with prob. P   P >= 0.25: fault (loss), FAILURE
egm_latency=S     ABB feedback arrives S s late                below the watchdog (60 ms):
                                                              tolerated; above: fault (missing
                                                              feedback), FAILURE
egm_disconnect    ABB feedback stops                           fault (missing feedback), FAILURE
estop             emergency stop: the arms brake, every        FAILURE "emergency stop ..."
                  later command is refused (kind ``fault``)
grasp_slip        every closed gripper opens (the cloth        the skill's lost-grasp recovery, or
                  slips out)                                   FAILURE (``grasp_lost``)
ik_unreachable    every pose command is refused                FAILURE (kind ``unreachable``)
                  (kind ``unreachable``)
vlm_timeout=S     each VLM query waits S s (default 0), then   the Ask node's FAILURE
                  raises a timeout
vlm_garbage       the VLM answers garbage                      one re-ask, then FAILURE quoting it
perception_empty  the affordance model finds nothing           FAILURE (kind ``no_target``)
================  ==========================================  ===================================

:class:`Injector` wraps the run's robot, VLM and perception (``wrap_*``); time comes from the
robot's ``spin`` (one call per tick). The EGM faults act on the driver's channels (only with the
EGM loop on a thread of this process).
"""

from __future__ import annotations

import collections
import math
import re
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

from tracer_bt.errors import TracerError, VLMError, did_you_mean
from tracer_bt.failures import Failure, FailureKind

__all__ = ["KINDS", "FaultSpec", "Injector", "parse_fault", "parse_faults"]

#: Every kind, and whether it takes a value (None: no value; else the default).
KINDS: Mapping[str, float | None] = {
    "egm_loss": 0.4,
    "egm_latency": 0.2,
    "egm_disconnect": None,
    "estop": None,
    "grasp_slip": None,
    "ik_unreachable": None,
    "vlm_timeout": 0.0,
    "vlm_garbage": None,
    "perception_empty": None,
}
_SPEC = re.compile(r"^\s*([a-z_]+)\s*(?:=\s*([^@\s]+))?\s*(?:@\s*([^\s]+))?\s*$")


class InjectError(TracerError):
    """A fault spec that does not parse (one line, with a did-you-mean)."""


@dataclass(frozen=True)
class FaultSpec:
    """One fault: its kind, value and start time [s of tree time]."""

    kind: str
    value: float | None = None
    at_s: float = 0.0

    def __str__(self) -> str:
        value = "" if self.value is None else f"={self.value:g}"
        return f"{self.kind}{value}@{self.at_s:g}"


def parse_fault(text: str, where: str = "--inject") -> FaultSpec:
    """``KIND[=VALUE][@T]`` -> FaultSpec; InjectError naming ``where`` otherwise."""
    pre = f"{where}: " if where else ""
    m = _SPEC.match(str(text))
    if not m:
        raise InjectError(f"{pre}{text!r} is not KIND[=VALUE][@T], e.g. egm_loss=0.4@2")
    kind, value, at = m.groups()
    if kind not in KINDS:
        hint = did_you_mean(kind, KINDS)
        raise InjectError(
            f"{pre}unknown fault {kind!r}" + (f"; {hint}" if hint else "")
            + f" (kinds: {', '.join(KINDS)})"
        )  # fmt: skip
    default = KINDS[kind]
    if value is not None and default is None:
        raise InjectError(f"{pre}fault {kind!r} takes no value (got {value!r})")
    try:
        number = float(value) if value is not None else default
        start = float(at) if at is not None else 0.0
    except ValueError:
        raise InjectError(f"{pre}{text!r}: the value and the time must be numbers") from None
    if not (start >= 0.0 and math.isfinite(start)) or (
        number is not None and not (0.0 <= number < 1e6)
    ):
        raise InjectError(f"{pre}{text!r}: the value and the time must be finite, >= 0")
    if kind == "egm_loss" and not number < 1.0:  # type: ignore[operator]
        raise InjectError(f"{pre}egm_loss is a probability in [0, 1), got {number:g}")
    return FaultSpec(kind, number, start)


def parse_faults(items: Iterable[str], where: str = "--inject") -> tuple[FaultSpec, ...]:
    """Several specs (each as ``parse_fault``)."""
    return tuple(parse_fault(t, where) for t in items)


class Injector:
    """The faults of one run, applied through wrappers of its robot, VLM and perception.

    Args:
        faults: what to inject.
        journal: where ``fault_injected`` events go (``None``: nowhere).
        seed: seed of the random packet loss.
    """

    def __init__(self, faults: Iterable[FaultSpec], journal: Any = None, seed: int = 0):
        self.faults = tuple(faults)
        self.journal = journal
        self.time_s = 0.0  # tree time, advanced by the wrapped robot's spin
        import numpy as np  # the loader imports this module: keep its import light

        self._rng = np.random.default_rng(seed)
        self._started: set[FaultSpec] = set()
        self.counts: collections.Counter[str] = collections.Counter()  # effects applied

    def active(self, kind: str) -> FaultSpec | None:
        """The fault of ``kind`` that has started, if any (journalled once when it starts)."""
        for f in self.faults:
            if f.kind == kind and self.time_s >= f.at_s - 1e-9:
                if f not in self._started:
                    self._started.add(f)
                    if self.journal is not None:
                        self.journal.event("fault_injected", fault=str(f), kind=f.kind)
                return f
        return None

    # ------------------------------------------------------------------ wrappers
    def wrap_robot(self, robot: Any) -> Any:
        """The robot with the robot faults applied (itself when none are asked for)."""
        if robot is None or not any(f.kind in _ROBOT_KINDS for f in self.faults):
            return robot
        channels = getattr(getattr(robot, "driver", None), "channels", {}).values()
        tamperable = [ch for ch in channels if hasattr(ch, "tamper")]
        egm = [f for f in self.faults if f.kind.startswith("egm_")]
        if egm and not tamperable:
            raise InjectError(
                f"--inject {egm[0]}: EGM faults need --backend abb with the EGM loop on a "
                "thread of this process: add --set egm_process=false"
            )
        for channel in tamperable:
            channel.tamper = _EgmTamper(self)  # one each: a delay line per arm
        return InjectedRobot(robot, self)

    def wrap_vlm(self, vlm: Any) -> Any:
        if vlm is None or not any(f.kind.startswith("vlm_") for f in self.faults):
            return vlm
        return InjectedVLM(vlm, self)

    def wrap_perception(self, model: Any) -> Any:
        if model is None or not any(f.kind == "perception_empty" for f in self.faults):
            return model
        return InjectedPerception(model, self)


_ROBOT_KINDS = {
    "egm_loss",
    "egm_latency",
    "egm_disconnect",
    "estop",
    "grasp_slip",
    "ik_unreachable",
}


class _EgmTamper:
    """Applied by an EGM channel to each decoded feedback: drop, delay or deliver it."""

    def __init__(self, injector: Injector):
        self.injector = injector
        self._held: collections.deque[tuple[float, Any]] = collections.deque()

    def __call__(self, feedback: Any) -> Any:
        inj = self.injector
        if inj.active("egm_disconnect"):
            inj.counts["egm_dropped"] += 1
            return None
        loss = inj.active("egm_loss")
        if loss is not None and inj._rng.random() < float(loss.value or 0.0):
            inj.counts["egm_dropped"] += 1
            return None
        late = inj.active("egm_latency")
        if late is None:
            return feedback
        now = time.perf_counter()
        self._held.append((now, feedback))
        if self._held[0][0] <= now - float(late.value or 0.0):
            inj.counts["egm_delayed"] += 1
            return self._held.popleft()[1]
        return None


class RefusedHandle:
    """A command refused at once by an injected fault (a :class:`MotionHandle`, already done).

    Built here rather than with the backends' handles: the core imports no backend.
    """

    def __init__(self, what: str, failure: Failure):
        self.what, self._failure = what, failure

    @property
    def done(self) -> bool:
        return True

    @property
    def progress(self) -> float:
        return 0.0

    @property
    def error(self) -> str | None:
        return self._failure.message

    @property
    def failure(self) -> Failure | None:
        return self._failure

    def cancel(self, failure: Failure | None = None) -> None:
        """Nothing moves: nothing to brake."""


def failed(what: str, failure: Failure) -> RefusedHandle:
    """The handle of a command that an injected fault refused."""
    return RefusedHandle(what, failure)


class InjectedRobot:
    """A robot whose commands and time go through the injector first."""

    def __init__(self, robot: Any, injector: Injector):
        self._robot, self._inj = robot, injector
        self.arms = robot.arms
        self._estop: str | None = None

    def __getattr__(self, name: str) -> Any:  # everything else: the real robot's
        return getattr(self._robot, name)

    def _refused(self, what: str) -> Any:
        if self._estop is not None:
            return failed(what, Failure(FailureKind.FAULT, self._estop))
        return None

    def move_joints(self, targets: Mapping[str, Any]) -> Any:
        return self._refused("move_joints") or self._robot.move_joints(targets)

    def move_poses(self, targets: Mapping[str, Any], *, linear: bool = False) -> Any:
        refused = self._refused("move_poses")
        if refused is not None:
            return refused
        if self._inj.active("ik_unreachable"):
            self._inj.counts["ik_refused"] += 1
            why = f"no IK solution for {sorted(targets)} (injected ik_unreachable)"
            return failed("move_poses", Failure(FailureKind.UNREACHABLE, why, tuple(targets)))
        return self._robot.move_poses(targets, linear=linear)

    def set_gripper(self, arm: str, close: bool) -> Any:
        return self._refused("set_gripper") or self._robot.set_gripper(arm, close)

    def stop(self) -> Any:
        return self._robot.stop()

    def faults(self) -> tuple[str, ...]:
        own = (self._estop,) if self._estop else ()
        return tuple(self._robot.faults()) + own

    def spin(self, dt: float) -> None:
        self._inj.time_s += dt
        if self._estop is None and self._inj.active("estop"):
            self._estop = f"emergency stop (injected at {self._inj.time_s:.2f} s)"
            self._brake(Failure(FailureKind.FAULT, self._estop))
        if self._inj.active("grasp_slip"):
            self._slip()
        self._robot.spin(dt)

    def _brake(self, failure: Failure) -> None:
        """Brake both arms so that the braked commands end with ``failure`` (not "cancelled")."""
        motion = getattr(self._robot, "motion", None)  # MuJoCo and ABB: the MotionStreamer
        if motion is not None and callable(getattr(motion, "stop", None)):
            motion.refusal = failure.message
            motion.stop(failure)
        else:
            try:
                self._robot.stop(failure)  # the fake takes the failure
            except TypeError:
                self._robot.stop()

    def _slip(self) -> None:
        state = self._robot.state()
        for arm, s in state.arms.items():
            if getattr(s, "holding", False) or (s.gripper_opening < 0.002):
                if self._inj.counts[f"slip_{arm}"] == 0:
                    self._inj.counts[f"slip_{arm}"] += 1
                    self._robot.set_gripper(arm, False)


class InjectedVLM:
    """A VLM that times out or answers garbage."""

    def __init__(self, vlm: Any, injector: Injector):
        self._vlm, self._inj = vlm, injector

    def __getattr__(self, name: str) -> Any:
        return getattr(self._vlm, name)

    def ask(self, query: Any) -> Any:
        from tracer_bt.protocols import VLMAnswer

        timeout = self._inj.active("vlm_timeout")
        if timeout is not None:
            self._inj.counts["vlm_timeouts"] += 1
            time.sleep(float(timeout.value or 0.0))
            raise VLMError(f"VLM timed out after {float(timeout.value or 0):g} s (injected)")
        if self._inj.active("vlm_garbage"):
            self._inj.counts["vlm_garbage"] += 1
            return VLMAnswer("\x00garbage\x00", 1.0, "#%&! (injected garbage)")
        return self._vlm.ask(query)


class InjectedPerception:
    """An affordance model that finds nothing (an all-zero heatmap)."""

    def __init__(self, model: Any, injector: Injector):
        self._model, self._inj = model, injector

    def __getattr__(self, name: str) -> Any:
        return getattr(self._model, name)

    def predict(self, frame: Any, affordance: str, object_name: str | None = None) -> np.ndarray:
        heat: np.ndarray = self._model.predict(frame, affordance, object_name)
        if self._inj.active("perception_empty"):
            self._inj.counts["perception_empty"] += 1
            import numpy as np

            return np.zeros_like(np.asarray(heat, dtype=np.float32))
        return heat
