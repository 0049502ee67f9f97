"""One EGM channel: a UDP socket that trusts one controller and answers only to it.

``abb_robot_client.egm.EGM`` binds every interface and answers whoever sent the last packet, so
a second EGM source on the same port (a stale stub, a misconfigured controller, anything on the
network) takes over the link: it keeps the watchdog fed after the real controller died, and
the real controller's commands go elsewhere. This channel instead

- binds the local address that faces the controller (the one the kernel routes the
  controller's address through: 127.0.0.1 for the stub), never 0.0.0.0;
- accepts a datagram only from the controller's configured ``(host, port)``, counting and
  dropping the rest (``foreign``); with port 0 it latches the first sender from that host;
- sends commands only to that address;
- decodes with :func:`decode_feedback`, which raises ``ValueError`` for anything that is not a
  well-formed ``EgmRobot`` with six joints (counted in ``malformed``, never a crash).
"""

from __future__ import annotations

import ipaddress
import socket
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from tracer_bt.errors import RobotError

__all__ = ["EgmChannel", "EgmFeedback", "decode_feedback", "encode_command", "local_address_for"]

_MAX_DATAGRAM = 65536


@dataclass(frozen=True)
class EgmFeedback:
    """What one ``EgmRobot`` message says (degrees as on the wire; None where absent).

    Attributes:
        seqno: the controller's message counter (gaps are lost packets).
        joints_deg: measured joints (6,).
        planned_deg: the controller's own reference (6,), or None.
        rapid: RAPID data (``dnum``): [0] gripper opening [mm]; the stub also reports its
            cumulative count of clamped commands in [1].
        motors_on: motors on (False: motors off, e.g. an emergency stop).
        mci_state: motion control state name (``MCI_RUNNING``, ``MCI_ERROR``, ...), or None.
        rapid_running: the RAPID program runs (None when not reported).
        collision: the controller's collision detection triggered.
        sent_at: the controller's time stamp of the message (``feedBack.time``, seconds on the
            controller's clock; None where absent). The stub stamps it with this host's wall
            clock just before it sends, so on one host it times the link.
    """

    seqno: int
    joints_deg: np.ndarray
    planned_deg: np.ndarray | None
    rapid: tuple[float, ...]
    motors_on: bool | None
    mci_state: str | None
    rapid_running: bool | None
    collision: bool
    sent_at: float | None = None


def _pb() -> Any:
    from abb_robot_client._egm_protobuf import egm_pb2

    return egm_pb2


def decode_feedback(buf: bytes) -> EgmFeedback:
    """Parse one ``EgmRobot`` datagram; ``ValueError`` for garbage or one without 6 joints."""
    pb = _pb()
    msg = pb.EgmRobot()
    try:
        msg.ParseFromString(bytes(buf))
    except Exception as exc:  # google.protobuf.message.DecodeError and friends
        raise ValueError(f"not an EgmRobot message ({type(exc).__name__}: {exc})") from None
    joints = np.array(msg.feedBack.joints.joints, dtype=float)
    if joints.shape != (6,) or not np.all(np.isfinite(joints)):
        raise ValueError(f"EgmRobot with {joints.size} feedback joints (6 finite expected)")
    planned = np.array(msg.planned.joints.joints, dtype=float)
    planned_ok = planned.shape == (6,) and np.all(np.isfinite(planned))
    mci = None
    if msg.HasField("mciState"):
        mci = pb.EgmMCIState.MCIStateType.Name(msg.mciState.state)
    motors = None
    if msg.HasField("motorState"):
        motors = msg.motorState.state == pb.EgmMotorState.MotorStateType.Value("MOTORS_ON")
    clock = msg.feedBack.time
    rapid_running = None
    if msg.HasField("rapidExecState"):
        running = pb.EgmRapidCtrlExecState.RapidCtrlExecStateType.Value("RAPID_RUNNING")
        rapid_running = msg.rapidExecState.state == running
    return EgmFeedback(
        seqno=int(msg.header.seqno),
        joints_deg=joints,
        planned_deg=planned if planned_ok else None,
        rapid=tuple(float(x) for x in msg.RAPIDfromRobot.dnum),
        motors_on=motors,
        mci_state=mci,
        rapid_running=rapid_running,
        collision=bool(msg.CollisionInfo.collsionTriggered),
        sent_at=clock.sec + clock.usec * 1e-6 if msg.feedBack.HasField("time") else None,
    )


def encode_command(seqno: int, joints_deg: np.ndarray, rapid: tuple[float, ...] = ()) -> bytes:
    """One ``EgmSensor`` joint correction (``EGMRunJoint``) with RAPID data ``dnum``."""
    pb = _pb()
    msg = pb.EgmSensor()
    msg.header.mtype = pb.EgmHeader.MessageType.Value("MSGTYPE_CORRECTION")
    msg.header.seqno = int(seqno) & 0xFFFFFFFF
    msg.planned.joints.joints.extend(float(x) for x in joints_deg)
    msg.RAPIDtoRobot.dnum.extend(float(x) for x in rapid)
    return bytes(msg.SerializeToString())


def local_address_for(host: str) -> str:
    """The local address the kernel would send to ``host`` from (no packet leaves)."""
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.connect((host, 9))
        return str(probe.getsockname()[0])
    except OSError as exc:
        raise RobotError(f"no route to the EGM controller {host!r}: {exc}") from None
    finally:
        probe.close()


class EgmChannel:
    """The sensor side of one arm's EGM link.

    Args:
        port: local UDP port the controller sends to (0 picks a free one).
        controller: the controller's ``(host, port)``; port 0 latches the first sender from
            ``host``.
        bind_host: local address to bind (default: the one facing ``controller``).
    """

    def __init__(self, port: int, controller: tuple[str, int], bind_host: str | None = None):
        host, cport = controller
        try:
            host_ip = socket.gethostbyname(host)
        except OSError as exc:
            raise RobotError(f"cannot resolve the EGM controller {host!r}: {exc}") from None
        bind = bind_host if bind_host is not None else local_address_for(host_ip)
        if not bind or ipaddress.ip_address(socket.gethostbyname(bind)).is_unspecified:
            raise RobotError(
                f"EGM must bind the address facing the controller, not {bind or 'any'!r}: "
                "it would accept motion feedback from every network"
            )
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.sock.bind((bind, int(port)))
        except OSError as exc:
            self.sock.close()
            raise RobotError(f"cannot bind EGM port {bind}:{port}: {exc}") from None
        self.sock.setblocking(False)
        self.address: tuple[str, int] = self.sock.getsockname()
        self.controller: tuple[str, int] = (host_ip, int(cport))
        self.foreign = 0  # datagrams from anyone else, dropped
        self.malformed = 0  # datagrams from the controller that did not decode, dropped
        self.last_foreign: tuple[str, int] | None = None
        self.tamper: Callable[[EgmFeedback], EgmFeedback | None] | None = None  # tracer_bt.inject
        self._seq = 0

    def receive(self) -> EgmFeedback | None:
        """One datagram if it is the controller's and decodes; None otherwise (or none)."""
        try:
            buf, addr = self.sock.recvfrom(_MAX_DATAGRAM)
        except (BlockingIOError, InterruptedError):
            return None
        host, port = addr[0], addr[1]
        if host != self.controller[0] or (self.controller[1] and port != self.controller[1]):
            self.foreign += 1
            self.last_foreign = (host, port)
            return None
        try:
            feedback = decode_feedback(buf)
        except ValueError:
            self.malformed += 1
            return None
        if not self.controller[1]:
            self.controller = (host, port)  # latched: from now on only this sender
        if self.tamper is not None:
            return self.tamper(feedback)
        return feedback

    def send(self, joints_deg: np.ndarray, rapid: tuple[float, ...] = ()) -> bool:
        """Send a command to the controller (False before it is known or on a socket error)."""
        if not self.controller[1]:
            return False
        self._seq += 1
        try:
            self.sock.sendto(encode_command(self._seq, joints_deg, rapid), self.controller)
        except OSError:
            return False
        return True

    def close(self) -> None:
        self.sock.close()
