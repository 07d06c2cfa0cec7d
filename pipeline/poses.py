"""Poses as the YAML files write them and as the maths uses them: the bottom layer, importing no
other module of the pipeline.

A `Pose` is xyz in metres and roll-pitch-yaw in degrees (Drake's RollPitchYaw, extrinsic x-y-z);
a pose matrix is the (4, 4) homogeneous transform X_AB that takes points from frame B to frame A.
"""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from scipy.spatial.transform import Rotation


@dataclasses.dataclass
class Pose:
    # Position, metres.
    xyz: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Roll, pitch, yaw, degrees.
    rpy_deg: list[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])


def pose_to_transform(pose: Pose) -> RigidTransform:
    """Returns the RigidTransform of a Pose (xyz in m, rpy in degrees)."""
    return RigidTransform(RollPitchYaw(np.radians(pose.rpy_deg)), np.asarray(pose.xyz, float))


def pose_matrix(pose: Pose) -> np.ndarray:
    """Returns the (4, 4) matrix of a Pose."""
    return pose_to_transform(pose).GetAsMatrix4()


def pose_dict(X: np.ndarray) -> dict:
    """Returns {"xyz": [m], "rpy_deg": [deg]} of a (4, 4) matrix, rounded as the YAML files keep it
    (1 um, 1e-4 degree)."""
    rpy = RollPitchYaw(RotationMatrix(X[:3, :3])).vector()
    return {"xyz": [round(float(v), 6) for v in X[:3, 3]], "rpy_deg": [round(float(np.degrees(v)), 4) for v in rpy]}


def pose_offset(rng: np.random.Generator, mm: float, deg: float, centre: np.ndarray) -> np.ndarray:
    """A random rigid offset (4, 4), in the frame it is applied in, about the point `centre` (3,) of
    that frame: a turn of deg degrees about a random axis through `centre`, then a translation of mm
    millimetres in a random direction. Draws the axis (when deg > 0), then the direction (when mm > 0)."""
    X = np.eye(4)
    if deg > 0:
        axis = rng.normal(size=3)
        X[:3, :3] = Rotation.from_rotvec(np.radians(deg) * axis / np.linalg.norm(axis)).as_matrix()
    X[:3, 3] = centre - X[:3, :3] @ centre
    if mm > 0:
        d = rng.normal(size=3)
        X[:3, 3] += 1e-3 * mm * d / np.linalg.norm(d)
    return X
