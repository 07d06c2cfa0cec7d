"""Meshcat views (Drake's own Meshcat, on localhost only): live scenes and standalone HTML replays."""

import dataclasses
import time

import numpy as np
from pydrake.geometry import MeshcatVisualizer, Rgba, Role
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.perception import BaseField, Fields, PointCloud
from pydrake.systems.framework import DiagramBuilder
from scipy.spatial.transform import Rotation

from pipeline.demonstration import execute_demonstration, joint_vector, place_frames, record, save_demonstration
from pipeline.errors import UserError
from pipeline.evaluate import run_trial_detailed
from pipeline.features import compute_features
from pipeline.hand import load_hand
from pipeline.kinematics import HandKinematics, hand_geometry
from pipeline.learn import demonstration_cloud, learn
from pipeline.library import AUTO, learn_library
from pipeline.objects import load_object
from pipeline.paths import make_parser
from pipeline.plan import hand_setup
from pipeline.poses import Pose, pose_matrix


class InteractiveRecorder:
    """Records a demonstration by hand in Meshcat: sliders for the wrist (in the object's place frame)
    and for every actuated joint of the pre-shape, a button that closes the hand in simulation and
    saves the demonstration when the grasp lifts the object.

    The fingers named by `recording.grip_fingers` close with the hand's closing controller until
    contact stops them, gently (`recording.closing_speed`). Run `run()` for the live
    loop; `step()` updates the drawn hand from the sliders; `close_and_save()` is the button.
    """

    WRIST = (("x", -0.3, 0.3, 0.001), ("y", -0.3, 0.3, 0.001), ("z", 0.0, 0.5, 0.001))
    ANGLES = (("roll", -180.0, 180.0, 1.0), ("pitch", -90.0, 90.0, 1.0), ("yaw", -180.0, 180.0, 1.0))

    def __init__(self, demo, scenario, meshcat, out_path):
        self.demo, self.scenario, self.meshcat, self.out_path = demo, scenario, meshcat, out_path
        self.hand = load_hand(demo.hand)
        obj = load_object(demo.object.id)
        self.X_WP, X_WO = place_frames(demo, obj)
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), builder)
        parser = make_parser(plant)
        (table,) = parser.AddModels(url="package://grasp_transfer_sdf/table.sdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table_top", table))
        (self._hand_model,) = parser.AddModels(url=self.hand.model_url)
        (obj_model,) = parser.AddModels(str(obj.sdf_path))

        plant.WeldFrames(
            plant.world_frame(), plant.get_body(plant.GetBodyIndices(obj_model)[0]).body_frame(), RigidTransform(X_WO)
        )
        plant.Finalize()
        self.kin = HandKinematics(plant, self._hand_model, self.hand)
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        self.plant, self.diagram = plant, builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        rec = demo.recording
        q0 = joint_vector(self.hand, rec.preshape, self.hand.preshape_vector())
        for (name, lo, hi, step), value in zip(self.WRIST, rec.X_PH.xyz, strict=True):
            meshcat.AddSlider(f"wrist {name} (m)", lo, hi, step, value)
        for (name, lo, hi, step), value in zip(self.ANGLES, rec.X_PH.rpy_deg, strict=True):
            meshcat.AddSlider(f"wrist {name} (deg)", lo, hi, step, value)
        for k, name in enumerate(self.hand.actuated_joints):
            meshcat.AddSlider(name, float(self.kin.lower[k]), float(self.kin.upper[k]), 0.01, float(q0[k]))
        meshcat.AddButton("Close and save")
        self._clicks = 0
        self._np = np
        self.last_result = None

    def values(self):
        """Returns (X_PH Pose, preshape dict) from the sliders."""
        m = self.meshcat
        xyz = [m.GetSliderValue(f"wrist {n} (m)") for n, *_ in self.WRIST]
        rpy = [m.GetSliderValue(f"wrist {n} (deg)") for n, *_ in self.ANGLES]
        joints = {n: m.GetSliderValue(n) for n in self.hand.actuated_joints}
        return Pose(xyz=xyz, rpy_deg=rpy), joints

    def step(self) -> None:
        """Draws the hand where the sliders put it (its base a free body: no arm, no physics)."""
        pose, joints = self.values()
        plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        X_WH = self.X_WP @ pose_matrix(pose)
        base = self.plant.GetBodyByName(self.hand.base_link, self._hand_model)
        self.plant.SetFreeBodyPose(plant_context, base, RigidTransform(X_WH))
        for name, value in self.hand.joint_values([joints[n] for n in self.hand.actuated_joints]).items():
            self.plant.GetJointByName(name, self._hand_model).set_angle(plant_context, value)
        self.diagram.ForcedPublish(self.context)
        if self.meshcat.GetButtonClicks("Close and save") > self._clicks:
            self._clicks = self.meshcat.GetButtonClicks("Close and save")
            self.close_and_save()

    def close_and_save(self):
        """Records the demonstration from the sliders in simulation; saves it if the object lifts.

        Returns the check's LiftResult (also kept as last_result)."""
        pose, joints = self.values()
        rec = dataclasses.replace(self.demo.recording, X_PH=pose, preshape=joints)
        demo = dataclasses.replace(self.demo, recording=rec)
        try:
            recorded, _ = record(demo, self.scenario)
        except UserError as e:
            print(f"not saved: {e}")
            return None
        result = execute_demonstration(recorded, self.scenario).result
        self.last_result = result
        if result.success:
            save_demonstration(recorded, self.out_path)
            print(f"saved {self.out_path}: the object ends {result.lift_m:.3f} m up")
        else:
            print(f"not saved: the object ends {result.lift_m:.3f} m up (fingers: {result.fingers_in_contact})")
        return result

    def run(self, poll_s: float = 0.05) -> None:
        print(f"open {self.meshcat.web_url()} ; move the sliders, press 'Close and save'; Ctrl-C ends")
        while True:
            self.step()
            time.sleep(poll_s)


# ----------------------------------------------------------------------------------------------
# Inspection: the pipeline's stages drawn in one scene (grasp-transfer inspect).

# The layers, by Meshcat path; the scene tree in the browser toggles each.
TRAINING = "/inspect/training"  # the demonstration's object, drawn beside the test object
NOVEL = "/inspect/novel"
CLUSTERS = "/inspect/clusters"


def weight_colours(w) -> np.ndarray:
    """(n, 3) RGB in [0, 1] for weights w (n,): a perceptual ramp (viridis' anchors) over the weights'
    ranks, low dark blue, high yellow. Ranks, not values: kernel weights span many orders of
    magnitude, and scaled by the largest almost every point would be the lowest colour."""
    anchors = np.array(
        [
            [0.267, 0.005, 0.329],
            [0.229, 0.322, 0.546],
            [0.128, 0.567, 0.551],
            [0.369, 0.789, 0.383],
            [0.993, 0.906, 0.144],
        ]
    )
    w = np.asarray(w, float)
    t = np.empty(len(w))
    t[np.argsort(w, kind="stable")] = np.arange(len(w)) / max(len(w) - 1, 1)
    x = t * (len(anchors) - 1)
    i = np.minimum(x.astype(int), len(anchors) - 2)
    f = (x - i)[:, None]
    return anchors[i] * (1 - f) + anchors[i + 1] * f


def draw_cloud(meshcat, path: str, p_W, rgb=None, point_size: float = 0.002, rgba=None) -> None:
    """Draws points p_W (n, 3), coloured per point by rgb (n, 3) in [0, 1] or all in one Rgba."""
    p_W = np.asarray(p_W, float)
    fields = BaseField.kXYZs | (BaseField.kRGBs if rgb is not None else 0)
    cloud = PointCloud(len(p_W), Fields(fields))
    cloud.mutable_xyzs()[:] = p_W.T
    if rgb is not None:
        cloud.mutable_rgbs()[:] = np.clip(np.asarray(rgb) * 255, 0, 255).astype(np.uint8).T
    meshcat.SetObject(path, cloud, point_size, rgba or Rgba(0.6, 0.6, 0.6, 1.0))


def draw_feature_frames(meshcat, path: str, features, n: int = 400, length: float = 0.01, seed: int = 0) -> None:
    """Draws n of the features' frames as line segments: normals blue, first principal direction red,
    second green (paths .../normals, .../k1, .../k2)."""
    rng = np.random.default_rng(seed)
    k = rng.choice(len(features), min(n, len(features)), replace=False)
    p, R = features.p[k], features.R[k]
    axes = ((2, "normals", Rgba(0.1, 0.3, 1, 1)), (0, "k1", Rgba(1, 0.1, 0.1, 1)), (1, "k2", Rgba(0.1, 0.8, 0.1, 1)))
    for axis, name, rgba in axes:
        meshcat.SetLineSegments(f"{path}/{name}", p.T, (p + length * R[:, :, axis]).T, 2.0, rgba)


class HandDrawer:
    """Draws a hand at a wrist pose X_WH and actuated joints q, from its own geometry plant (no arm,
    no physics): each body's geometry as Meshcat objects under a path of one's choosing."""

    def __init__(self, hand):
        self.hand = hand
        geometry = hand_geometry(hand.id)
        self.plant, scene_graph, self.model = geometry.plant, geometry.scene_graph, geometry.model
        inspector = scene_graph.model_inspector()
        self.context = self.plant.CreateDefaultContext()
        self.base = self.plant.GetBodyByName(hand.base_link, self.model)
        self.geometry = []  # (body, [(shape, X_BG)])
        for index in self.plant.GetBodyIndices(self.model):
            body = self.plant.get_body(index)
            frame = self.plant.GetBodyFrameIdOrThrow(index)
            ids = inspector.GetGeometries(frame, Role.kIllustration) or inspector.GetGeometries(frame, Role.kProximity)
            self.geometry.append(
                (body, [(inspector.GetShape(g), inspector.GetPoseInFrame(g)) for g in ids])
            )  # fmt: skip

    def draw(self, meshcat, path: str, X_WH, q, rgba) -> None:
        self.plant.SetFreeBodyPose(self.context, self.base, RigidTransform(X_WH))
        for name, value in self.hand.joint_values(q).items():
            self.plant.GetJointByName(name, self.model).set_angle(self.context, value)
        for body, shapes in self.geometry:
            X_WB = self.plant.EvalBodyPoseInWorld(self.context, body)
            for i, (shape, X_BG) in enumerate(shapes):
                meshcat.SetObject(f"{path}/{body.name()}/{i}", shape, rgba)
                meshcat.SetTransform(f"{path}/{body.name()}/{i}", X_WB @ X_BG)


def contact_points(density, X_WL) -> tuple:
    """(p_W (n, 3), weights (n,)): where a link's kernels put its contact, each kernel being the link's
    pose in a feature frame at a contact point (so that point is the inverse pose's origin)."""
    R_FL = Rotation.from_quat(density.q_).as_matrix()
    p_LC = -np.einsum("nji,nj->ni", R_FL, density.p_)
    return p_LC @ X_WL[:3, :3].T + X_WL[:3, 3], np.exp(density.log_w_ - density.log_w_.max())


def query_points(density, p_LC_mean) -> tuple:
    """(p_W (n, 3), weights (n,)) of a query density: each kernel's link pose moved to the centre of the
    link's demonstrated contact patch, so the cloud lies where the link would touch."""
    R_WL = Rotation.from_quat(density.q_).as_matrix()
    return density.p_ + R_WL @ p_LC_mean, np.exp(density.log_w_ - density.log_w_.max())


@dataclasses.dataclass
class Inspection:
    trial: object  # pipeline.evaluate.Trial
    clusters: int  # hands drawn, one per ranked cluster
    replay_s: float  # the simulated lift's length in the animation (0: nothing was executed)
    step_s: float  # time per cluster in the animation, after the replay


def inspect(
    meshcat,
    demo,
    object_id: str,
    scenario,
    seed: int = 0,
    partial: bool = False,
    train_partial: bool = False,
    top: int = 10,
    step_s: float = 1.0,
    training_offset=(0.0, 0.45, 0.0),
    progress=None,
) -> Inspection:
    """Runs one trial of demonstration `demo` on `object_id` and draws every stage into meshcat
    (demo "auto": the hand's whole library plans, and the demonstration it chose is drawn):

    - /inspect/training (moved by training_offset, beside the test object): the demonstration's
      object cloud, its feature frames (hidden at first), the hand at h_g, and each link's contact
      model as the contact points of its kernels coloured by weight (contact/<link>);
    - /inspect/novel: the test object's cloud as the planner saw it, its feature frames (hidden), and
      each link's query density (query/<link>) drawn where the link would touch, coloured by weight;
    - /inspect/clusters/<rank>: the hand at each of the top ranked clusters' representatives;
    - the robot and the true object, and the chosen grasp's approach, closing and lift as recorded
      by the simulation, then (in the same animation) the clusters one after another, step_s each.
    """
    if demo == AUTO:
        # The hand's whole library plans; the training side shows the demonstration chosen.
        library = learn_library(scenario.hand, scenario, partial=train_partial)
        trial, detail = run_trial_detailed(
            scenario, None, None, object_id, seed, meshcat=meshcat, partial=partial, progress=progress, library=library
        )
        merged = detail["plan"]
        chosen = trial.chosen_demo or (merged.ranking[0].demo if merged.ranking else library[0].demo.name)
        model = next(m for m in library if m.demo.name == chosen)
        demo, learned, result = model.demo, model.learned, merged.results[chosen]
        ranked = [c[:2] for c in merged.candidates()]
    else:
        learned = learn(demo, scenario, partial=train_partial)
        trial, detail = run_trial_detailed(
            scenario, learned, demo, object_id, seed, meshcat=meshcat, partial=partial, progress=progress
        )
        result = detail["plan"]
        ranked = [c[:2] for c in result.candidates()] if result is not None else []
    kin, _ = hand_setup(learned.hand_id)
    drawer = HandDrawer(kin.hand)
    links = list(learned.contact_models)

    # The demonstration.
    p_d, n_d = demonstration_cloud(demo, scenario, train_partial)
    features_d = compute_features(p_d, n_d, scenario.learning.features)
    meshcat.SetTransform(TRAINING, RigidTransform(np.asarray(training_offset, float)))
    draw_cloud(meshcat, f"{TRAINING}/cloud", p_d, rgba=Rgba(0.75, 0.75, 0.75, 1))
    draw_feature_frames(meshcat, f"{TRAINING}/features", features_d)
    meshcat.SetProperty(f"{TRAINING}/features", "visible", False)
    X_WH_g, q_g = pose_matrix(demo.point("h_g").X_WH), demo.joints("h_g", kin.hand)
    drawer.draw(meshcat, f"{TRAINING}/hand", X_WH_g, q_g, Rgba(0.2, 0.3, 0.8, 0.35))
    X_WL = dict(zip(kin.hand.links, kin.links(X_WH_g[None], q_g[None])[0], strict=True))
    patch_centre = {}
    for name in links:
        d = learned.contact_models[name].density_
        p, w = contact_points(d, X_WL[name])
        draw_cloud(meshcat, f"{TRAINING}/contact/{name}", p, weight_colours(w), point_size=0.003)
        patch_centre[name] = np.linalg.inv(X_WL[name])[:3, :3] @ (np.average(p, axis=0, weights=w) - X_WL[name][:3, 3])

    # The test object and what the planner built on it.
    draw_cloud(meshcat, f"{NOVEL}/cloud", detail["points"], rgba=Rgba(0.75, 0.75, 0.75, 1))
    if result is not None:
        draw_feature_frames(meshcat, f"{NOVEL}/features", result.features)
        meshcat.SetProperty(f"{NOVEL}/features", "visible", False)
        for name, d in result.query.items():
            p, w = query_points(d, patch_centre[name])
            draw_cloud(meshcat, f"{NOVEL}/query/{name}", p, weight_colours(w), point_size=0.003)
    shown = []
    for rank, (X_WH, q) in enumerate(ranked[:top], start=1):
        drawer.draw(meshcat, f"{CLUSTERS}/{rank}", X_WH, q, Rgba(0.9, 0.45, 0.1, 0.8))
        shown.append(rank)

    # A view of both objects from the front right, above the table; Meshcat's world axes would
    # cross the scene.
    meshcat.SetProperty("/Axes", "visible", False)
    centre = detail["X_WO"][:3, 3] + 0.5 * np.asarray(training_offset, float)
    meshcat.SetCameraPose(centre + np.array([0.75, -0.55, 0.45]), centre + np.array([0.0, 0.0, 0.05]))

    # One animation: the recorded execution (if any), then the clusters in rank order.
    replay_s = float(detail["execution_s"])
    if replay_s == 0.0:
        meshcat.StartRecording(set_visualizations_while_recording=False)
    animation = meshcat.get_mutable_recording()

    def visible(t, rank, value):
        animation.SetProperty(animation.frame(t), f"{CLUSTERS}/{rank}", "visible", value)

    for rank in shown:
        meshcat.SetProperty(f"{CLUSTERS}/{rank}", "visible", rank == 1)
        visible(0.0, rank, False)
        for j in shown:
            visible(replay_s + (rank - 1) * step_s, j, j == rank)
    if shown:
        visible(replay_s + len(shown) * step_s, shown[-1], True)
    meshcat.PublishRecording()
    return Inspection(trial=trial, clusters=len(shown), replay_s=replay_s, step_s=step_s)


def serve_inspection(meshcat, inspection: Inspection, poll_s: float = 0.05, duration_s: float | None = None) -> None:
    """The live page's controls: a slider that shows one ranked cluster's hand (0: all of them).
    Runs until Ctrl-C (or duration_s)."""
    if inspection.clusters == 0:
        print("no grasp cluster to step through")
    elif "grasp cluster (0: all)" not in meshcat.GetSliderNames():
        meshcat.AddSlider("grasp cluster (0: all)", 0, inspection.clusters, 1, 1)
    shown, t0 = None, time.monotonic()
    while duration_s is None or time.monotonic() - t0 < duration_s:
        if inspection.clusters:
            k = int(round(meshcat.GetSliderValue("grasp cluster (0: all)")))
            if k != shown:
                for rank in range(1, inspection.clusters + 1):
                    meshcat.SetProperty(f"{CLUSTERS}/{rank}", "visible", k in (0, rank))
                shown = k
        time.sleep(poll_s)
