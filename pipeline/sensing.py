"""Partial object models: what simulated depth cameras see of an object on the table (Sec. V, the
paper's Type 2 models from two views).

Drake's RgbdSensor renders depth through RenderEngineVtk (headless); each image is back-projected to
a cloud in world, with a stated noise model (a consumer depth camera's: Gaussian noise growing with
the square of the depth, and random dropout), the table and everything outside a workspace box
removed, normals by PCA turned towards the camera that saw each point, and the views merged.
"""

import dataclasses
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import (
    ClippingRange,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from pipeline.errors import UserError
from pipeline.features import pca_normals
from pipeline.objects import object_cloud
from pipeline.paths import make_parser


@dataclasses.dataclass
class DepthCameraConfig:
    # Image size (pixels) and vertical field of view (degrees).
    width: int = 640
    height: int = 480
    fov_y_deg: float = 45.0
    # Depth range (m); returns outside it are dropped.
    min_depth: float = 0.1
    max_depth: float = 2.0
    # Noise: standard deviation sigma(z) = noise_a + noise_b (z - noise_z0)^2 (m), the Kinect-like
    # model of Nguyen, Izadi and Lovell (2012); and the share of pixels that return nothing.
    noise_a: float = 0.0012
    noise_b: float = 0.0019
    noise_z0: float = 0.4
    dropout: float = 0.02
    # Camera positions relative to the object's centre (m), each looking at it: the default two
    # views from the front-left and front-right, above the table (as the paper's two views).
    views: list[list[float]] = dataclasses.field(default_factory=lambda: [[-0.35, -0.35, 0.35], [-0.35, 0.35, 0.35]])
    # Points within this height (m) of the table top are the table (a few noise sigmas at 0.6 m);
    # points farther than this from the object's bounding box are outside the workspace.
    table_margin: float = 0.008
    workspace_margin: float = 0.05
    # Radius (m) of the PCA normal estimation.
    normal_radius: float = 0.015


def look_at(p_WC: np.ndarray, p_WT: np.ndarray) -> np.ndarray:
    """Returns X_WC (4, 4) of a camera at p_WC looking at p_WT (Drake's camera frame: +z along the
    optical axis, +x right, +y down in the image), with the image's up towards world +z."""
    z = np.asarray(p_WT, float) - p_WC
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-9:
        x = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    X = np.eye(4)
    X[:3, :3] = np.stack([x, y, z], axis=1)
    X[:3, 3] = p_WC
    return X


def render_depth(object_sdf: str, X_WO: np.ndarray, cameras: list[np.ndarray], config: DepthCameraConfig):
    """Returns [(depth (h, w) float32 metres, inf where nothing returns), ...], one per camera pose
    X_WC (4, 4), of the object at X_WO on the table, rendered by RenderEngineVtk."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams()))
    parser = make_parser(plant)
    (table,) = parser.AddModels(url="package://grasp_transfer_sdf/table.sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table_top", table))
    (instance,) = parser.AddModels(object_sdf)
    body = plant.get_body(plant.GetBodyIndices(instance)[0])
    plant.WeldFrames(plant.world_frame(), body.body_frame(), RigidTransform(np.asarray(X_WO)))
    plant.Finalize()
    info = CameraInfo(config.width, config.height, np.radians(config.fov_y_deg))
    core = RenderCameraCore("vtk", info, ClippingRange(0.01, 5.0), RigidTransform())
    camera = DepthRenderCamera(core, DepthRange(config.min_depth, config.max_depth))
    sensors = []
    for X_WC in cameras:
        sensor = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), RigidTransform(np.asarray(X_WC)), camera))
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        sensors.append(sensor)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    out = []
    for sensor in sensors:
        image = sensor.depth_image_32F_output_port().Eval(sensor.GetMyContextFromRoot(context))
        depth = np.array(image.data, dtype=np.float32).reshape(config.height, config.width)
        depth[(depth <= config.min_depth) | (depth >= config.max_depth) | ~np.isfinite(depth)] = np.inf
        out.append(depth)
    return out, info


def back_project(depth: np.ndarray, info, X_WC: np.ndarray) -> np.ndarray:
    """Returns the (m, 3) world points of a depth image's finite pixels (pinhole model of `info`)."""
    v, u = np.nonzero(np.isfinite(depth))
    z = depth[v, u].astype(float)
    x = (u - info.center_x()) * z / info.focal_x()
    y = (v - info.center_y()) * z / info.focal_y()
    p_C = np.stack([x, y, z], axis=1)
    return p_C @ X_WC[:3, :3].T + X_WC[:3, 3]


def observe(model, X_WO: np.ndarray, rng: np.random.Generator, config: DepthCameraConfig | None = None, table_z=0.0):
    """Returns (p_W (m, 3), n_W (m, 3), info dict): the merged, noisy, cropped cloud of the object at
    X_WO as the configured depth cameras see it, normals towards the camera that saw each point.

    info: {"render_s": seconds for all views, "points_per_view": [...], "cameras": [X_WC, ...]}.
    """
    cfg = config or DepthCameraConfig()
    v = np.asarray(model.mesh.vertices) @ X_WO[:3, :3].T + X_WO[:3, 3]
    lo, hi = v.min(axis=0), v.max(axis=0)
    centre = 0.5 * (lo + hi)
    cameras = [look_at(centre + np.asarray(d, float), centre) for d in cfg.views]
    t0 = time.perf_counter()
    depths, cam_info = render_depth(str(model.sdf_path), X_WO, cameras, cfg)
    render_s = time.perf_counter() - t0
    points, seen_from, counts = [], [], []
    for depth, X_WC in zip(depths, cameras, strict=True):
        d = depth.copy()
        finite = np.isfinite(d)
        sigma = cfg.noise_a + cfg.noise_b * (d[finite] - cfg.noise_z0) ** 2
        d[finite] += (sigma * rng.normal(size=sigma.shape)).astype(np.float32)
        d[rng.random(d.shape) < cfg.dropout] = np.inf
        p = back_project(d, cam_info, X_WC)
        keep = (p[:, 2] > table_z + cfg.table_margin) & np.all(
            (p >= lo - cfg.workspace_margin) & (p <= hi + cfg.workspace_margin), axis=1
        )
        p = p[keep]
        counts.append(len(p))
        points.append(p)
        seen_from.append(np.broadcast_to(X_WC[:3, 3], p.shape))
    p = np.concatenate(points)
    if len(p) < 100:
        raise UserError(f"the depth cameras see only {len(p)} points of the object")
    n = pca_normals(p, np.concatenate(seen_from), radius=cfg.normal_radius)
    return p, n, {"render_s": render_s, "points_per_view": counts, "cameras": cameras}


def perceive(
    model, X_WO: np.ndarray, rng: np.random.Generator, partial: bool, config: DepthCameraConfig, spacing: float
) -> tuple[np.ndarray, np.ndarray]:
    """Returns (p_WC (m, 3), n_W (m, 3)): what the robot perceives of an object (ObjectModel) at X_WO
    (4, 4), in world: the two depth views' cloud (partial) with its estimated normals, else a dense
    cloud of the full model (about one point per spacing^2 of surface, the mesh's normals) without
    the face resting on the table. The planner's and the learner's one way to observe an object."""
    if partial:
        p, n, _ = observe(model, X_WO, rng, config)
        return p, n
    return object_cloud(model, X_WO, rng, spacing=spacing)


CLOUD_SUFFIXES = (".npy", ".ply", ".pcd")


_PLY_SIZES = {
    "char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2, "uint16": 2,
    "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8,
}  # fmt: skip


def _check_ply_length(path) -> None:
    """UserError when a PLY file holds fewer vertices than its header says (a truncated download or
    copy: readers then return uninitialised memory as points)."""
    with open(path, "rb") as f:
        head = f.read(65536)
    end = head.find(b"end_header")
    if not head.startswith(b"ply") or end < 0:
        raise UserError(f"cloud {path}: not a PLY file (no 'ply' ... 'end_header' header)")
    body_start = head.index(b"\n", end) + 1
    lines = head[:end].decode("ascii", "replace").splitlines()
    fmt = next((ln.split()[1] for ln in lines if ln.startswith("format")), "ascii")
    elements, current = [], None
    for ln in lines:
        words = ln.split()
        if words[:1] == ["element"] and len(words) == 3:
            current = [words[1], int(words[2]), 0, False]
            elements.append(current)
        elif words[:1] == ["property"] and current is not None:
            if words[1] == "list":
                current[3] = True
            else:
                current[2] += _PLY_SIZES.get(words[1], 0)
    if not elements or elements[0][0] != "vertex":
        return
    _, n_vertices, row_bytes, has_list = elements[0]
    with open(path, "rb") as f:
        f.seek(body_start)
        body = f.read()
    if fmt == "ascii":
        held = sum(1 for ln in body.splitlines() if ln.strip())
        if sum(e[1] for e in elements) > held and held < n_vertices:
            raise UserError(f"cloud {path}: truncated: its header says {n_vertices} points, the file holds {held}")
    elif not has_list and row_bytes:
        held = len(body) // row_bytes
        if held < n_vertices:
            raise UserError(f"cloud {path}: truncated: its header says {n_vertices} points, the file holds {held}")


def load_cloud(path, min_points: int = 100, table_z: float = 0.0, table_margin: float = 0.003):
    """Returns (p_W (m, 3), n_W (m, 3)) of a user's cloud file in world, metres: .npy ((m, 3) points or
    (m, 6) points and normals), .ply or .pcd (with or without normals). Points at the table top are
    dropped; missing normals come from PCA, turned away from the cloud's centroid. UserError (one
    line) for a missing or unreadable file, too few points, NaNs or a size that looks like millimetres."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"cloud file not found: {path}")
    if path.suffix.lower() not in CLOUD_SUFFIXES:
        raise UserError(f"cloud {path}: unsupported format (use {', '.join(CLOUD_SUFFIXES)})")
    try:
        if path.suffix.lower() == ".npy":
            data = np.load(path, allow_pickle=False)
            data = np.asarray(data, float)
            if data.ndim != 2 or data.shape[1] not in (3, 6):
                raise UserError(f"cloud {path}: expected an (m, 3) or (m, 6) array, got {data.shape}")
            p, n = data[:, :3], (data[:, 3:] if data.shape[1] == 6 else None)
        else:
            import open3d as o3d

            if path.suffix.lower() == ".ply":
                _check_ply_length(path)
            # Open3D reports a failed read as a warning on stdout: silenced, the checks here say it.
            with o3d.utility.VerbosityContextManager(o3d.utility.VerbosityLevel.Error):
                pc = o3d.io.read_point_cloud(str(path))
            p = np.asarray(pc.points, float)
            n = np.asarray(pc.normals, float) if pc.has_normals() else None
    except UserError:
        raise
    except Exception as e:
        raise UserError(
            f"cloud {path}: cannot read it ({str(e).splitlines()[0] if str(e) else type(e).__name__})"
        ) from None
    if len(p) < min_points:
        raise UserError(f"cloud {path}: {len(p)} points, at least {min_points} needed")
    if not np.all(np.isfinite(p)) or (n is not None and not np.all(np.isfinite(n))):
        raise UserError(f"cloud {path}: contains NaN or infinite values")
    spread = np.sort(np.ptp((p - p.mean(axis=0)) @ np.linalg.svd(p - p.mean(axis=0), full_matrices=False)[2].T, axis=0))
    if spread[1] < 0.002:
        raise UserError(
            f"cloud {path}: its points lie on a line or at one point ({100 * spread[2]:.1f} cm long, "
            f"{1000 * spread[1]:.1f} mm across); a surface is needed"
        )
    extent = float(np.max(np.ptp(p, axis=0)))
    if extent > 2.0:
        raise UserError(
            f"cloud {path}: {extent:.0f} units across; it looks like millimetres (the cloud must be in metres)"
        )
    keep = p[:, 2] > table_z + table_margin
    p = p[keep]
    n = None if n is None else n[keep]
    if len(p) < min_points:
        raise UserError(f"cloud {path}: {len(p)} points above the table, at least {min_points} needed")
    if n is None:
        centre = p.mean(axis=0)
        n = pca_normals(p, 2 * p - centre)  # viewpoints beyond each point, away from the centroid
    else:
        n = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    return p, n
