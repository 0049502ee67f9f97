"""Small immutable SE(3) values shared by every package (numpy only).

Frames are named in attributes and docstrings: a ``Pose`` is always "the pose of a frame
expressed in a parent frame"; for the robot that parent is the cell's ``world`` frame unless a
name says otherwise. Units are metres; quaternions are ``(w, x, y, z)`` as MuJoCo and ABB EGM use.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Pose", "quat_to_matrix", "matrix_to_quat"]


def quat_to_matrix(quat_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of a unit quaternion ``(w, x, y, z)``."""
    w, x, y, z = np.asarray(quat_wxyz, dtype=float) / np.linalg.norm(quat_wxyz)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)`` with ``w >= 0`` of a rotation matrix (3, 3)."""
    m = np.asarray(rotation, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    quat = np.array(q, dtype=float)
    quat /= np.linalg.norm(quat)
    return -quat if quat[0] < 0 else quat


@dataclass(frozen=True)
class Pose:
    """Pose of a frame in a parent frame: position (3,) in metres, quaternion (w, x, y, z)."""

    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    quaternion: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))

    def __post_init__(self) -> None:
        p = np.asarray(self.position, dtype=float).reshape(3)
        q = np.asarray(self.quaternion, dtype=float).reshape(4)
        norm = np.linalg.norm(q)
        if not np.isfinite(norm) or norm < 1e-9:
            raise ValueError(f"Pose quaternion must be non-zero and finite, got {q.tolist()}")
        p.setflags(write=False)
        q = q / norm
        q.setflags(write=False)
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "quaternion", q)

    @property
    def rotation(self) -> np.ndarray:
        """Rotation matrix (3, 3) of the frame in its parent."""
        return quat_to_matrix(self.quaternion)

    def as_matrix(self) -> np.ndarray:
        """Homogeneous transform (4, 4) parent <- frame."""
        t = np.eye(4)
        t[:3, :3] = self.rotation
        t[:3, 3] = self.position
        return t

    @classmethod
    def from_matrix(cls, transform: np.ndarray) -> Pose:
        """Pose from a homogeneous transform (4, 4)."""
        t = np.asarray(transform, dtype=float)
        return cls(t[:3, 3].copy(), matrix_to_quat(t[:3, :3]))

    def __matmul__(self, other: Pose) -> Pose:
        """Compose: ``(A_in_W @ B_in_A) -> B_in_W``."""
        return Pose.from_matrix(self.as_matrix() @ other.as_matrix())

    def inverse(self) -> Pose:
        """The parent's pose in this frame."""
        return Pose.from_matrix(np.linalg.inv(self.as_matrix()))

    def to_dict(self) -> dict[str, list[float]]:
        """JSON-friendly form for the journal."""
        return {"position": self.position.tolist(), "quaternion": self.quaternion.tolist()}
