"""Meshcat views (Drake's own Meshcat, on localhost only): live scenes and standalone HTML replays."""

from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer, MeshcatVisualizerParams, Role


def start_meshcat(port: int | None = None) -> Meshcat:
    """Returns a Meshcat server bound to 127.0.0.1 (never another interface)."""
    params = MeshcatParams(host="localhost")
    if port is not None:
        params.port = port
    return Meshcat(params)


def add_visualizer(builder, scene_graph, meshcat: Meshcat):
    """Adds illustration and (hidden) collision visualizers; returns the illustration one."""
    vis = MeshcatVisualizer.AddToBuilder(
        builder, scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration, prefix="illustration")
    )
    MeshcatVisualizer.AddToBuilder(
        builder,
        scene_graph,
        meshcat,
        MeshcatVisualizerParams(role=Role.kProximity, prefix="collision", visible_by_default=False),
    )
    return vis


class InteractiveRecorder:
    """Records a demonstration by hand in Meshcat: sliders for the wrist (in the object's place frame)
    and for every actuated joint of the pre-shape, a button that closes the hand in simulation and
    saves the demonstration when the grasp lifts the object.

    The closing target comes from the demonstration's `recording.closed`. Run `run()` for the live
    loop; `step()` updates the drawn hand from the sliders; `close_and_save()` is the button.
    """

    WRIST = (("x", -0.3, 0.3, 0.001), ("y", -0.3, 0.3, 0.001), ("z", 0.0, 0.5, 0.001))
    ANGLES = (("roll", -180.0, 180.0, 1.0), ("pitch", -90.0, 90.0, 1.0), ("yaw", -180.0, 180.0, 1.0))

    def __init__(self, demo, scenario, meshcat, out_path):
        import numpy as np
        from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
        from pydrake.systems.framework import DiagramBuilder

        from pipeline.demonstration import _vector, place_frames
        from pipeline.hand import load_hand
        from pipeline.kinematics import HandKinematics
        from pipeline.objects import load_object
        from pipeline.paths import make_parser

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
        from pydrake.math import RigidTransform

        plant.WeldFrames(
            plant.world_frame(), plant.get_body(plant.GetBodyIndices(obj_model)[0]).body_frame(), RigidTransform(X_WO)
        )
        plant.Finalize()
        self.kin = HandKinematics(plant, self._hand_model, self.hand)
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat)
        self.plant, self.diagram = plant, builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        rec = demo.recording
        q0 = _vector(self.hand, rec.preshape, self.hand.preshape_vector())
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
        from pipeline.scenario import Pose

        m = self.meshcat
        xyz = [m.GetSliderValue(f"wrist {n} (m)") for n, *_ in self.WRIST]
        rpy = [m.GetSliderValue(f"wrist {n} (deg)") for n, *_ in self.ANGLES]
        joints = {n: m.GetSliderValue(n) for n in self.hand.actuated_joints}
        return Pose(xyz=xyz, rpy_deg=rpy), joints

    def step(self) -> None:
        """Draws the hand where the sliders put it (its base a free body: no arm, no physics)."""
        from pydrake.math import RigidTransform

        from pipeline.demonstration import _pose_matrix

        pose, joints = self.values()
        plant_context = self.plant.GetMyMutableContextFromRoot(self.context)
        X_WH = self.X_WP @ _pose_matrix(pose)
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
        import dataclasses

        from pipeline.demonstration import execute_demonstration, record, save_demonstration

        pose, joints = self.values()
        rec = dataclasses.replace(self.demo.recording, X_PH=pose, preshape=joints)
        demo = dataclasses.replace(self.demo, recording=rec)
        recorded, _ = record(demo, self.scenario)
        result = execute_demonstration(recorded, self.scenario).result
        self.last_result = result
        if result.success:
            save_demonstration(recorded, self.out_path)
            print(f"saved {self.out_path}: the object ends {result.lift_m:.3f} m up")
        else:
            print(f"not saved: the object ends {result.lift_m:.3f} m up (fingers: {result.fingers_in_contact})")
        return result

    def run(self, poll_s: float = 0.05) -> None:
        import time

        print(f"open {self.meshcat.web_url()} ; move the sliders, press 'Close and save'; Ctrl-C ends")
        while True:
            self.step()
            time.sleep(poll_s)
