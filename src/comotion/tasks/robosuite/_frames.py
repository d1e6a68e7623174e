"""Rigid frames for the robosuite skills: poses as 4x4 transforms and half screws."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

__all__ = ["frame", "frame_to_pose", "half_screw", "inverse", "pose_to_frame"]


def frame(position: ArrayLike, rotation: ArrayLike) -> NDArray[np.float64]:
    """The 4x4 transform of ``position`` (3,), m, and rotation matrix ``rotation`` (3, 3)."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(rotation, dtype=float).reshape(3, 3)
    T[:3, 3] = np.asarray(position, dtype=float)
    return T


def inverse(T: NDArray[np.float64]) -> NDArray[np.float64]:
    """Inverse of a rigid transform."""
    return frame(-T[:3, :3].T @ T[:3, 3], T[:3, :3].T)


def pose_to_frame(pose: ArrayLike) -> NDArray[np.float64]:
    """A pose (x, y, z, qw, qx, qy, qz), m, as a 4x4 transform."""
    pose = np.asarray(pose, dtype=float)
    return frame(pose[:3], Rotation.from_quat(pose[3:], scalar_first=True).as_matrix())


def frame_to_pose(T: NDArray[np.float64]) -> NDArray[np.float64]:
    """A 4x4 transform as a pose (x, y, z, qw, qx, qy, qz) with qw >= 0."""
    q = Rotation.from_matrix(T[:3, :3]).as_quat(scalar_first=True)
    return np.concatenate([T[:3, 3], q if q[0] >= 0.0 else -q])


def half_screw(E: NDArray[np.float64]) -> NDArray[np.float64]:
    """The rigid transform H with H @ H == E (half the rotation angle about the same axis)."""
    half = Rotation.from_matrix(E[:3, :3]).as_rotvec() / 2.0
    R_half = Rotation.from_rotvec(half).as_matrix()
    return frame(np.linalg.solve(R_half + np.eye(3), E[:3, 3]), R_half)
