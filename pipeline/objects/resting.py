"""Resting poses: the stable poses of a mesh on the table, each checked in simulation (let go just
above the table, it must stay put) with the simulation settings the caller gives."""

import numpy as np
import trimesh
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from scipy.spatial import ConvexHull

from pipeline.paths import make_parser
from pipeline.scene import SimulationConfig, set_friction


def settle_object(simulation: SimulationConfig, model, X_WO: np.ndarray, duration: float = 1.0) -> np.ndarray:
    """Returns X_WO (4, 4) of the object after `duration` s resting on the table from pose X_WO.

    A plant of the table and the object alone, with the given contact model and friction.
    """
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(simulation.plant, builder)
    parser = make_parser(plant)
    (table,) = parser.AddModels(url="package://grasp_transfer_sdf/table.sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table_top", table))
    (instance,) = parser.AddModels(str(model.sdf_path))
    set_friction(plant, scene_graph, table, simulation.table_friction)
    set_friction(plant, scene_graph, instance, simulation.object_friction)
    plant.Finalize()
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    body = plant.get_body(plant.GetBodyIndices(instance)[0])
    plant.SetFreeBodyPose(context, body, RigidTransform(np.asarray(X_WO)))
    simulator.AdvanceTo(duration)
    return plant.EvalBodyPoseInWorld(context, body).GetAsMatrix4()


def stable_poses(mesh, com=None, max_poses: int = 6, min_margin: float = 0.004) -> np.ndarray:
    """Returns (k, 4, 4) X_WO that rest the mesh on z = 0 in its stable poses, most probable first.

    A pose counts when the centre of mass projects at least `min_margin` inside the support polygon
    (the convex hull's points on the table): a cylinder on its side rests on a line and rolls away
    at a touch, so it is left out unless nothing else is stable.
    """
    com = mesh.center_mass if com is None else com
    transforms, probs = trimesh.poses.compute_stable_poses(mesh, center_mass=com, n_samples=1, threshold=0.0)
    hull = np.asarray(mesh.convex_hull.vertices)
    margins = []
    for X in transforms:
        v = hull @ X[:3, :3].T + X[:3, 3]
        c = X[:3, :3] @ com + X[:3, 3]
        support = v[v[:, 2] < v[:, 2].min() + 5e-4, :2]
        try:
            h = ConvexHull(support)
            # Distance from the COM's projection to the nearest edge (positive inside).
            margin = float(-(h.equations[:, :2] @ c[:2] + h.equations[:, 2]).max())
        except Exception:  # fewer than three support points, or collinear: a line or a point
            margin = 0.0
        margins.append(margin)
    margins = np.array(margins)
    order = [k for k in np.argsort(-probs) if margins[k] >= min_margin] or [int(np.argmax(margins))]
    return np.asarray(transforms)[order[:max_poses]]


def upright_pose(mesh) -> np.ndarray:
    X = np.eye(4)
    X[2, 3] = -mesh.bounds[0, 2]
    return X[None]


def verify_rest_poses(
    model, candidates: np.ndarray, simulation: SimulationConfig, tol_m: float = 0.004, tol_deg: float = 3.0
):
    """Returns (poses (k, 4, 4), report): the candidate X_WO in which the object, let go 0.5 mm above
    the table, stays within tol_m and tol_deg after one second of simulation with the given settings
    (contact model, the table's and the object's friction). model: an ObjectModel."""
    kept, report = [], []
    for X in candidates:
        X0 = X.copy()
        X0[2, 3] += 5e-4
        Y = settle_object(simulation, model, X0, duration=1.0)
        moved = float(np.linalg.norm(Y[:3, 3] - X0[:3, 3]))
        angle = float(np.degrees(np.arccos(np.clip((np.trace(X0[:3, :3].T @ Y[:3, :3]) - 1) / 2, -1, 1))))
        ok = moved < tol_m and angle < tol_deg
        report.append({"moved_m": round(moved, 5), "turned_deg": round(angle, 3), "stable": ok})
        if ok:
            kept.append(X)
    return np.asarray(kept).reshape(-1, 4, 4), report
