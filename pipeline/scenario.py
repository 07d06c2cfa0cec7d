"""The typed scenario: one YAML file describes a run, and a string of YAML may be laid over it.

Loaded with Drake's yaml_load_typed, which rejects unknown keys, as Drake's own tools do
(examples/hardware_sim). Every parameter of a run lives here, not in code.
"""

import dataclasses
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed

from pipeline.contact_model import ContactModelConfig
from pipeline.errors import UserError
from pipeline.features import FeatureConfig
from pipeline.hand_model import HandModelConfig
from pipeline.judge import EvaluationConfig
from pipeline.objects import UserMeshConfig
from pipeline.paths import models_dir
from pipeline.plan import PlanConfig
from pipeline.poses import Pose
from pipeline.refine import RefineConfig
from pipeline.scene import SimulationConfig
from pipeline.sensing import DepthCameraConfig
from pipeline.trajectory import MotionConfig


@dataclasses.dataclass
class ScriptedGraspConfig:
    # The test object: an upright cylinder of this radius, height (m) and mass (kg).
    object_radius: float = 0.0325
    object_height: float = 0.12
    object_mass: float = 0.2
    # Where the cylinder's axis stands on the table, world x, y (m).
    object_xy: list[float] = dataclasses.field(default_factory=lambda: [0.1, 0.0])
    # Wrist (hand-base frame H) pose in the world at the grasp.
    X_WH: Pose = dataclasses.field(default_factory=Pose)
    # Hand-chosen joint values (rad) the fingers close through before their closing controller
    # closes them on until contact; unlisted actuated joints keep their pre-shape value.
    closed: dict[str, float] = dataclasses.field(default_factory=dict)
    # The timings, the lift and the hold are the scenario's motion (it starts at the grasp: no
    # approach).


@dataclasses.dataclass
class LearningConfig:
    # Spacing of the dense cloud sampled from a full object model, metres.
    cloud_spacing: float = 0.0015
    # Surface features (Sec. III-B).
    features: FeatureConfig = dataclasses.field(default_factory=FeatureConfig)
    # Contact models (Sec. III-C).
    contact_model: ContactModelConfig = dataclasses.field(default_factory=ContactModelConfig)
    # Hand configuration model (Sec. III-D).
    hand_model: HandModelConfig = dataclasses.field(default_factory=HandModelConfig)


@dataclasses.dataclass
class Scenario:
    # Hand description id (models/hands/<id>.yaml), path or package:// URL.
    hand: str = "dlr_hit_2"
    # Arm description id (models/arms/<id>.yaml), path or package:// URL; empty: the arm the hand
    # description names.
    arm: str = ""
    # Model directives of the fixed scene (the table; the robot comes from its descriptions), as a
    # package:// URL.
    directives: str = "package://grasp_transfer_models/scenes/workcell.dmd.yaml"
    # Seed of every random choice in a run.
    seed: int = 0
    # Physics.
    simulation: SimulationConfig = dataclasses.field(default_factory=SimulationConfig)
    # The two simulated depth cameras of a partial observation (pipeline.sensing).
    sensing: DepthCameraConfig = dataclasses.field(default_factory=DepthCameraConfig)
    # Learning from a demonstration.
    learning: LearningConfig = dataclasses.field(default_factory=LearningConfig)
    # Planning on a novel object.
    planning: PlanConfig = dataclasses.field(default_factory=PlanConfig)
    # Refinement of the ranked candidates (collision queries, IK).
    refine: RefineConfig = dataclasses.field(default_factory=RefineConfig)
    # The robot's motion: timings of the approach, closing, squeeze, lift and hold.
    motion: MotionConfig = dataclasses.field(default_factory=MotionConfig)
    # Trials and their judge: the planner's localisation error, the physics drawn per trial, the
    # success rule, the failure modes' thresholds and the disturbance test.
    evaluation: EvaluationConfig = dataclasses.field(default_factory=EvaluationConfig)
    # The scripted grasp that proves the models (make demo, tests).
    scripted_grasp: ScriptedGraspConfig = dataclasses.field(default_factory=ScriptedGraspConfig)
    # How a user's mesh file becomes an object: its units, its mass or density (--scale, --mass,
    # --density).
    user_mesh: UserMeshConfig = dataclasses.field(default_factory=UserMeshConfig)


DEFAULT_SCENARIO = "default.yaml"


def load_scenario(filename: str | Path | None = None, text: str | None = None) -> Scenario:
    """Returns the scenario of a YAML file (default: models/scenarios/default.yaml) with `text` laid over it.

    Raises UserError on a missing file, unknown keys or a malformed YAML.
    """
    path = Path(filename) if filename else models_dir() / "scenarios" / DEFAULT_SCENARIO
    if not path.is_file():
        raise UserError(f"scenario file not found: {path}")
    try:
        scenario = yaml_load_typed(schema=Scenario, filename=str(path))
        if text:
            scenario = yaml_load_typed(schema=Scenario, data=text, defaults=scenario)
    except Exception as e:
        where = "--scenario-text" if text and str(path) not in str(e) else str(path)
        raise UserError(f"malformed scenario ({where}): {e}") from None
    return scenario
