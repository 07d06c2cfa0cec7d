"""An object on the table: the place frame P and the object's pose X_WO for one of its resting
poses, at a point of the table and turned about the vertical. It knows objects only by what
pipeline.objects.ObjectModel gives (rest_poses, mesh) and nothing of demonstrations or plans."""

import numpy as np

from pipeline.errors import UserError


def place_on_table(model, rest_pose: int, xy, yaw_deg: float, what: str = "") -> tuple[np.ndarray, np.ndarray]:
    """Returns (X_WP, X_WO), (4, 4) each: the place frame P (on the table top at xy, its z up, its x
    turned by yaw_deg from the world's) and the object in resting pose `rest_pose` (an index into
    model.rest_poses) with its footprint's bounding-box centre at P's origin.

    what: who asks, for the error of a resting pose the object does not have."""
    rest = model.rest_poses
    if not 0 <= rest_pose < len(rest):
        prefix = f"{what}: " if what else ""
        raise UserError(f"{prefix}object {model.id} has {len(rest)} resting poses")
    X_PO = rest[rest_pose].copy()
    v = np.asarray(model.mesh.vertices) @ X_PO[:3, :3].T + X_PO[:3, 3]
    X_PO[:2, 3] -= 0.5 * (v[:, :2].min(axis=0) + v[:, :2].max(axis=0))
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    X_WP = np.array([[c, -s, 0, xy[0]], [s, c, 0, xy[1]], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    return X_WP, X_WP @ X_PO
