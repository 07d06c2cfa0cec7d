"""The work cell: directives, the hand on the flange, couplings and controllers in the plant."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlantConfig

from pipeline.errors import UserError
from pipeline.scenario import load_scenario
from pipeline.scene import actuated_order, build_station


@pytest.fixture(scope="module")
def station():
    return build_station(load_scenario(), plant_config=MultibodyPlantConfig(time_step=0.0))


def test_hand_sits_on_the_flange_at_the_mount(station):
    plant = station.plant
    context = plant.CreateDefaultContext()
    parent = plant.GetFrameByName(station.hand.mount.parent_frame, station.arm_model)
    palm = plant.GetBodyByName(station.hand.base_link, station.hand_model).body_frame()
    X = plant.CalcRelativeTransform(context, parent, palm)
    assert np.allclose(X.translation(), station.hand.mount.xyz)


def test_actuators_follow_the_description(station):
    assert actuated_order(station.plant, station.hand_model) == station.hand.actuated_joints
    assert actuated_order(station.plant, station.arm_model) == station.arm.joints


def test_coupling_is_a_constraint_in_a_discrete_plant():
    station = build_station(load_scenario())
    # One coupler constraint per coupled joint (drake:mimic).
    assert station.plant.num_constraints() == len(station.hand.coupled_joints)
    for i in range(station.plant.num_actuators()):
        from pydrake.multibody.tree import JointActuatorIndex

        assert station.plant.get_joint_actuator(JointActuatorIndex(i)).has_controller()


def test_scenario_text_overrides_the_file():
    s = load_scenario(text="{seed: 7, simulation: {object_friction: 0.6}}")
    assert s.seed == 7 and s.simulation.object_friction == 0.6
    assert s.simulation.plant.discrete_contact_approximation == "sap"
    assert s.scripted_grasp.closed["thumb_j1"] == pytest.approx(1.2)  # from the file


def test_scenario_rejects_unknown_keys():
    with pytest.raises(UserError, match="colour"):
        load_scenario(text="{simulation: {colour: red}}")


def test_directives_with_a_missing_model(tmp_path):
    bad = tmp_path / "scene.dmd.yaml"
    bad.write_text("directives:\n- add_model:\n    name: kuka_lwr4\n    file: package://grasp_transfer_sdf/nope.sdf\n")
    with pytest.raises(UserError, match="cannot build the scene"):
        build_station(load_scenario(text=f"{{directives: {bad}}}"))


@pytest.mark.parametrize("hand, arm", [("dlr_hit_2", "kuka_lwr4"), ("dlr_hand_2", "kuka_lwr4"), ("allegro", "iiwa14")])
def test_each_hand_comes_on_the_arm_its_description_names(hand, arm):
    """The arm is data (its description's model and base pose), chosen by the hand unless the
    scenario names one; at the arm's home the whole hand is above the table."""
    from pipeline.kinematics import HandKinematics

    station = build_station(load_scenario(text=f"{{hand: {hand}}}"), plant_config=MultibodyPlantConfig(time_step=0.0))
    plant = station.plant
    assert station.arm.id == arm and plant.GetModelInstanceName(station.arm_model) == arm
    context = plant.CreateDefaultContext()
    X_WB = plant.GetBodyByName(station.arm.base_link, station.arm_model).EvalPoseInWorld(context)
    assert np.allclose(X_WB.translation(), station.arm.base_pose.xyz)
    plant.SetPositions(context, station.arm_model, station.arm.home)
    X_WH = plant.GetBodyByName(station.hand.base_link, station.hand_model).EvalPoseInWorld(context)
    kin = HandKinematics(plant, station.hand_model, station.hand)
    X_WL = kin.forward(X_WH.GetAsMatrix4()[None], station.hand.preshape_vector()[None])[0]
    assert X_WL[:, 2, 3].min() > 0.15


def test_an_arm_without_the_hands_mount_frame_is_one_error():
    with pytest.raises(UserError, match="cannot build the scene"):
        build_station(load_scenario(text="{hand: allegro, arm: kuka_lwr4}"))


def test_the_arm_s_reach_is_its_own_geometry():
    """The LWR's shell from its plant is the arm's own numbers (kuka_lwr4.kinematics.yaml): the
    shoulder 0.3105 m over the base, the stretched arm 0.4 + 0.39 m, and at the elbow's 120-degree
    limit the law of cosines; the DLR-HIT II's wrist centre is its mount's 0.1563 m behind the hand."""
    from pipeline.scene import arm_reach

    reach = arm_reach("dlr_hit_2", "kuka_lwr4")
    assert np.allclose(reach.p_WS, [-0.5, 0.0, 0.3105]) and np.allclose(reach.p_HC, [0.0, 0.0, -0.1563])
    assert reach.r_max == pytest.approx(0.79, abs=1e-4)
    a, b = 0.4, 0.39
    assert reach.r_min == pytest.approx(np.sqrt(a * a + b * b - 2 * a * b * np.cos(np.radians(60))), abs=2e-3)


@pytest.mark.parametrize("hand", ["dlr_hit_2", "allegro"])
def test_every_pose_the_arm_takes_is_inside_its_reach(hand):
    """A necessary condition: wherever the arm's joints (within their limits) put the hand, the shell
    holds it; a wrist moved 5 cm past the stretched arm is 5 cm outside."""
    from pipeline.scene import arm_reach

    station = build_station(load_scenario(text=f"{{hand: {hand}}}"), plant_config=MultibodyPlantConfig(time_step=0.0))
    plant, arm = station.plant, station.arm
    reach = arm_reach(hand, arm.id)
    joints = [plant.GetJointByName(n, station.arm_model) for n in arm.joints]
    lower = np.array([j.position_lower_limits()[0] for j in joints])
    upper = np.array([j.position_upper_limits()[0] for j in joints])
    context = plant.CreateDefaultContext()
    palm = plant.GetBodyByName(station.hand.base_link, station.hand_model)
    rng = np.random.default_rng(7)
    X_WH = []
    for _ in range(300):
        plant.SetPositions(context, station.arm_model, rng.uniform(lower, upper))
        X_WH.append(palm.EvalPoseInWorld(context).GetAsMatrix4())
    X_WH = np.array(X_WH)
    assert reach.outside(X_WH).max() < 1e-12
    # Straight out along the shoulder-to-wrist line, 5 cm past the stretched arm.
    far = np.eye(4)[None].repeat(1, axis=0)
    far[0, :3, 3] = reach.p_WS + np.array([reach.r_max + 0.05, 0.0, 0.0]) - reach.p_HC
    assert reach.outside(far)[0] == pytest.approx(0.05, abs=1e-9)
    assert reach.outside(far, margin=0.02)[0] == pytest.approx(0.07, abs=1e-9)
