"""The work cell as the refinement queries it: the robot, the table and the object in one continuous
plant with SceneGraph (collision queries, inverse kinematics with minimum-distance constraints), the
hand alone as a free body (its queries need no arm), and a static stand-in for an observed cloud.

The pairs checked are the pairs physics collides (pipeline.scene builds both plants): what the
simulation would make touch, the refinement refuses.
"""

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.solvers import SnoptSolver, Solve, SolverOptions
from pydrake.systems.framework import DiagramBuilder

from pipeline.features import voxel_downsample
from pipeline.paths import make_parser
from pipeline.scene import arm_reach, build_station, scenario_arm_id
from pipeline.trajectory import interpolate_poses


class FreeHand:
    """The hand alone, its base a free body, with the table and the object (at X_WO, or a static
    model), for the collision queries of the hand that do not depend on the arm: at a given wrist
    pose, no inverse kinematics is needed to know whether the open hand hits the object or the table.
    The hand's pairs are those physics collides (its fingers against each other included)."""

    def __init__(self, hand, object_model: str, X_WO: np.ndarray | None):
        builder = DiagramBuilder()
        plant, self.scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), builder)
        parser = make_parser(plant)
        (table,) = parser.AddModels(url="package://grasp_transfer_sdf/table.sdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table_top", table))
        (self.model,) = parser.AddModels(url=hand.model_url)
        if object_model.lstrip().startswith("<"):
            (obj,) = parser.AddModelsFromString(object_model, "sdf")
        else:
            (obj,) = parser.AddModels(url=object_model) if "://" in object_model else parser.AddModels(object_model)
        bodies = plant.GetBodyIndices(obj)
        if X_WO is not None:
            plant.WeldFrames(plant.world_frame(), plant.get_body(bodies[0]).body_frame(), RigidTransform(X_WO))
        plant.Finalize()
        self.plant, self.hand = plant, hand
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.base = plant.GetBodyByName(hand.base_link, self.model)
        inspector = self.scene_graph.model_inspector()
        self.group = {}
        for gid in inspector.GetAllGeometryIds():
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            if body is None:
                continue
            self.group[gid] = {self.model: "hand", table: "table", obj: "object"}.get(body.model_instance())
        self.joints = {n: plant.GetJointByName(n, self.model) for n in hand.joint_values(hand.preshape_vector())}
        self.limits = {n: (j.position_lower_limits()[0], j.position_upper_limits()[0]) for n, j in self.joints.items()}

    def distances(self, X_WH: np.ndarray, q_hand: np.ndarray, max_distance: float = 0.01) -> dict:
        """{(group, group): smallest signed distance (m)} of the hand's pairs (with the object, the
        table and itself) within max_distance, the hand's base at X_WH (4, 4), its joints q_hand."""
        context = self.plant.GetMyMutableContextFromRoot(self.context)
        self.plant.SetFreeBodyPose(context, self.base, RigidTransform(np.asarray(X_WH)))
        for name, value in self.hand.joint_values(q_hand).items():
            self.joints[name].set_angle(context, float(np.clip(value, *self.limits[name])))
        query = self.plant.get_geometry_query_input_port().Eval(context)
        out = {}
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(max_distance):
            a, b = self.group.get(pair.id_A), self.group.get(pair.id_B)
            if "hand" not in (a, b) or a is None or b is None:
                continue
            key = tuple(sorted((a, b)))
            out[key] = min(out.get(key, np.inf), pair.distance)
        return out

    def violation(self, X_WH, q_hand, penetration: float, table_penetration: float) -> str | None:
        """None when the hand at X_WH with joints q_hand presses into the object by at most
        `penetration`, into the table by at most table_penetration, its fingers into each other by
        at most `penetration`; else "collision (hand-<group>)"."""
        for (a, b), d in self.distances(X_WH, q_hand).items():
            limit = -table_penetration if "table" in (a, b) else -penetration
            if d < limit - 1e-4:
                return f"collision ({a}-{b})"
        return None


class Workcell:
    """The robot, the table and the object at X_WO in one continuous plant with SceneGraph, for
    collision queries and inverse kinematics with minimum-distance constraints.

    Geometry groups: "arm", "hand", "object", "table". Collision queries see the pairs physics
    collides; the IK's distance constraint sees the arm's pairs only (a second context).
    """

    def __init__(self, scenario, object_model: str, X_WO: np.ndarray | None):
        """object_model: SDF file, URL or text of the object, at X_WO (4, 4); X_WO None for a static
        model (an observed cloud's obstacle, cloud_obstacle_sdf)."""
        builder = DiagramBuilder()
        station = build_station(
            scenario,
            builder,
            objects={"object": (object_model, None if X_WO is None else RigidTransform(X_WO))},
            plant_config=MultibodyPlantConfig(time_step=0.0),
        )
        self.station = station
        self.plant = plant = station.plant
        # Where the arm can put its wrist at all (None for an arm whose wrist is not spherical).
        self.reach = arm_reach(scenario.hand, scenario_arm_id(scenario, station.hand))
        # A solve with a clearance that cannot be cleared from its start stops at the refinement's
        # iteration limits (the clearance's, the optional margin's), not SNOPT's default.
        self.ik_iterations = scenario.refine.ik_iterations
        self.margin_iterations = scenario.refine.margin_iterations
        self.diagram = builder.Build()
        self.free_hand = FreeHand(station.hand, object_model, X_WO)
        inspector = station.scene_graph.model_inspector()
        owner = {station.arm_model: "arm", station.hand_model: "hand", station.objects["object"]: "object"}
        if station.table_model is not None:
            owner[station.table_model] = "table"
        self.group = {}
        by_group = {}
        for gid in inspector.GetAllGeometryIds():
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            if body is None:
                continue
            g = owner.get(body.model_instance())
            if g is not None:
                self.group[gid] = g
                by_group.setdefault(g, []).append(gid)
        # The pairs physics collides are the pairs checked (arm against hand and finger against finger
        # included): the plant's own filters (adjacent bodies, welded ones) and nothing more. Not the
        # object resting on the table, which is not the robot's business. The IK moves only the arm
        # with the wrist held at its pose, so its distance constraint sees only the arm's pairs
        # (against its hand, itself, the table and the object): the hand's own are fixed by the pose.
        sets = {g: GeometrySet(ids) for g, ids in by_group.items()}
        empty = GeometrySet()
        hand = sets.get("hand", empty)
        surroundings = CollisionFilterDeclaration().ExcludeBetween(sets.get("object", empty), sets.get("table", empty))
        arm_only = (
            CollisionFilterDeclaration()
            .ExcludeWithin(hand)
            .ExcludeBetween(hand, sets.get("object", empty))
            .ExcludeBetween(hand, sets.get("table", empty))
        )
        self.contexts = {}
        for kind in ("check", "arm"):
            context = self.diagram.CreateDefaultContext()
            manager = station.scene_graph.collision_filter_manager(
                station.scene_graph.GetMyMutableContextFromRoot(context)
            )
            manager.Apply(surroundings)
            if kind == "arm":
                manager.Apply(arm_only)
            self.contexts[kind] = context
        self.arm_joints = [plant.GetJointByName(n, station.arm_model) for n in station.arm.joints]
        self.arm_index = [j.position_start() for j in self.arm_joints]
        self.hand_joints = {
            n: plant.GetJointByName(n, station.hand_model)
            for n in [*station.hand.actuated_joints, *(c.joint for c in station.hand.coupled_joints)]
        }
        # Joint values measured in simulation may lie a hair outside their limits, which the IK's
        # limits would make infeasible: the hand is set within them.
        self._hand_limits = {
            n: (j.position_lower_limits()[0], j.position_upper_limits()[0]) for n, j in self.hand_joints.items()
        }
        self.H = plant.GetBodyByName(station.hand.base_link, station.hand_model).body_frame()
        self.lower = np.array([j.position_lower_limits()[0] for j in self.arm_joints])
        self.upper = np.array([j.position_upper_limits()[0] for j in self.arm_joints])
        self.velocity_limits = np.array([j.velocity_upper_limits()[0] for j in self.arm_joints])

    def _plant_context(self, kind: str):
        return self.plant.GetMyMutableContextFromRoot(self.contexts[kind])

    def set_robot(self, q_arm: np.ndarray, q_hand: np.ndarray, kind: str = "check"):
        """Sets the arm (n_arm,) and actuated hand joints (n_actuated,) in a context; returns it."""
        context = self._plant_context(kind)
        q = self.plant.GetPositions(context).copy()
        q[self.arm_index] = q_arm
        for name, value in self.station.hand.joint_values(q_hand).items():
            q[self.hand_joints[name].position_start()] = np.clip(value, *self._hand_limits[name])
        self.plant.SetPositions(context, q)
        return context

    def distances(self, q_arm: np.ndarray, q_hand: np.ndarray, max_distance: float = 0.02) -> dict:
        """Returns {(group, group): smallest signed distance (m)} of the robot's pairs with anything
        within max_distance (pairs farther apart are absent), the pairs physics collides."""
        context = self.set_robot(q_arm, q_hand)
        query = self.plant.get_geometry_query_input_port().Eval(context)
        out = {}
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(max_distance):
            a, b = self.group.get(pair.id_A), self.group.get(pair.id_B)
            if a is None or b is None:
                continue
            key = tuple(sorted((a, b)))
            out[key] = min(out.get(key, np.inf), pair.distance)
        return out

    def violation(
        self, q_arm, q_hand, clearance: float, grasp_penetration: float | None, table_penetration: float = 0.0
    ) -> str | None:
        """None when the robot is clear; else "collision (<group>-<group>)". The arm keeps the
        clearance from the object, the table, the hand and itself; the hand may press into the object
        by grasp_penetration (None: it keeps the clearance too), into the table by table_penetration,
        and its fingers into each other by the grasp's tolerance (physics pushes them apart)."""
        for (a, b), d in self.distances(q_arm, q_hand).items():
            if (a, b) == ("hand", "object"):
                limit = clearance if grasp_penetration is None else -grasp_penetration
            elif (a, b) == ("hand", "table"):
                limit = -table_penetration
            elif (a, b) == ("hand", "hand"):
                limit = -(grasp_penetration or 0.0)
            elif "arm" in (a, b):
                limit = clearance
            else:
                continue
            if d < limit - 1e-4:
                return f"collision ({a}-{b})"
        return None

    def arm_violation(self, q_arm, q_hand, clearance: float) -> str | None:
        """The first collision of the arm (with the hand it carries, itself, the table or the object)
        within `clearance` at q_arm with the hand at q_hand, or None. The hand's own contacts are not
        looked at."""
        for (a, b), d in self.distances(q_arm, q_hand).items():
            if "arm" in (a, b) and d < clearance - 1e-4:
                return f"collision ({a}-{b})"
        return None

    def solve_arm_clear(
        self, X_WH, q_hand, q_seed, clearance: float, restarts: int = 4, rng=None, near: bool = False,
        margin: float = 0.0,
    ) -> tuple[np.ndarray | None, str | None]:  # fmt: skip
        """Returns (arm joints, None) that put the wrist at X_WH (4, 4) with the hand at q_hand and keep
        the arm `clearance` from everything (its hand included), or (None, why): "unreachable", or the
        arm's collision. Reachability is solved first, and the minimum-distance constraint only when
        the arm is nearer than clearance + margin to something (it is slower and fails more often
        from a poor start); a solution with the margin is preferred, one with the clearance taken.
        (A grasp solved with only the clearance to spare leaves the poses around it, the pre-grasp
        6 cm away, no configuration near it that is clear.)"""
        q = self.solve_ik(X_WH, q_hand, q_seed, None, restarts=restarts, rng=rng, near=near)
        if q is None:
            return None, "unreachable"
        if self.arm_violation(q, q_hand, clearance + margin) is None:
            return q, None
        why = self.arm_violation(q, q_hand, clearance)
        q_clear = self.resolve_clear(X_WH, q_hand, q, clearance, margin, restarts=restarts, rng=rng, near=near)
        if q_clear is not None:
            return q_clear, None
        return (q, None) if why is None else (None, why)

    def resolve_clear(
        self, X_WH, q_hand, q_seed, clearance: float, margin: float, restarts: int = 4, rng=None, near: bool = False
    ) -> np.ndarray | None:
        """Arm joints from q_seed that keep the wrist at X_WH (4, 4), solved with clearance + margin
        from everything where that succeeds (within the refinement's margin_iterations of SNOPT per
        start), else with the clearance alone; None when neither leaves the arm `clearance` clear."""
        tries = ([(clearance + margin, self.margin_iterations)] if margin > 0 else []) + [(clearance, None)]
        for room, iterations in tries:
            q_clear = self.solve_ik(
                X_WH, q_hand, q_seed, room, restarts=restarts, rng=rng, near=near, iterations=iterations
            )
            if q_clear is not None and self.arm_violation(q_clear, q_hand, clearance) is None:
                return q_clear
        return None

    def solve_approach(
        self, X_pre, X_WH, q_pre, q_grasp, q_hand, samples: int, max_step: float, restarts: int = 4, rng=None
    ) -> tuple[list, str | None]:
        """Returns (arm joints at `samples` wrist poses between X_pre and X_WH (4, 4), None), each knot
        near the joint-space blend of q_pre's and q_grasp's and the arm clear of everything, or
        ([], why). The approach follows the straight line only through its knots: no two in a row may
        lie more than max_step (rad, any joint) apart, or the spline would swing the hand elsewhere
        (a knot on another of the arm's redundant configurations)."""
        approach = []
        poses = interpolate_poses(np.asarray(X_pre), np.asarray(X_WH), samples)
        for k, X in enumerate(poses, start=1):
            blend = q_pre + k / (len(poses) + 1) * (q_grasp - q_pre)
            q_k = self.solve_ik(X, q_hand, blend, None, restarts=restarts, rng=rng, near=True)
            if q_k is not None and self.arm_violation(q_k, q_hand, 0.0) is not None:
                q_k = self.solve_ik(X, q_hand, q_k, 0.0, restarts=restarts, rng=rng, near=True)
            if q_k is None:
                return [], "unreachable"
            approach.append(q_k)
        chain = [q_pre, *approach, q_grasp]
        if max(float(np.max(np.abs(b - a))) for a, b in zip(chain[:-1], chain[1:], strict=True)) > max_step:
            return [], "unreachable (no continuous approach)"
        return approach, None

    def solve_ik(
        self,
        X_WH: np.ndarray,
        q_hand: np.ndarray,
        q_seed: np.ndarray,
        clearance: float | None,
        restarts: int = 4,
        rng: np.random.Generator | None = None,
        near: bool = False,
        iterations: int | None = None,
    ) -> np.ndarray | None:
        """Returns arm joints (n_arm,) that put the wrist at X_WH (4, 4) with the hand at q_hand, keeping
        `clearance` between the arm and everything (its hand included), or None. clearance None:
        reachability alone. near: the solution closest to q_seed in joint space (a knot of a path
        must not jump to another of the arm's redundant configurations: the drives cannot follow).
        iterations: SNOPT's major-iteration limit per start of a solve with a clearance (None: the
        refinement's ik_iterations)."""
        plant = self.plant
        context = self.set_robot(q_seed, q_hand, "arm")
        ik = InverseKinematics(plant, context, with_joint_limits=True)
        q, prog = ik.q(), ik.prog()
        X = RigidTransform(np.asarray(X_WH))
        p = X.translation()
        ik.AddPositionConstraint(self.H, [0, 0, 0], plant.world_frame(), p - 1e-4, p + 1e-4)
        ik.AddOrientationConstraint(plant.world_frame(), X.rotation(), self.H, RotationMatrix(), 1e-3)
        if clearance is not None:
            ik.AddMinimumDistanceLowerBoundConstraint(clearance, 0.01 + clearance)
        q0 = plant.GetPositions(context).copy()
        # Only the arm moves: the hand's joints and the object's free body keep their values.
        held = np.setdiff1d(np.arange(plant.num_positions()), self.arm_index)
        prog.AddBoundingBoxConstraint(q0[held], q0[held], q[held])
        if near:
            target = q0.copy()
            target[self.arm_index] = q_seed
            W = np.zeros((len(q0), len(q0)))
            W[self.arm_index, self.arm_index] = 1.0
            prog.AddQuadraticErrorCost(W, target, q)
        options = None
        if clearance is not None:
            options = SolverOptions()
            options.SetOption(SnoptSolver.id(), "Major iterations limit", iterations or self.ik_iterations)
        rng = rng or np.random.default_rng(0)
        seeds = [np.asarray(q_seed, float)] + [rng.uniform(self.lower, self.upper) for _ in range(restarts)]
        for seed in seeds:
            q0[self.arm_index] = seed
            prog.SetInitialGuess(q, q0)
            try:
                result = Solve(prog, solver_options=options)
            except RuntimeError:
                # Drake's distance gradient can fail an assertion for two boxes exactly touching
                # (BoxBoxGradient, e.g. the Allegro's boxes on a box-shaped object); that start
                # is lost, not the trial: the next restart begins elsewhere.
                continue
            if result.is_success():
                return result.GetSolution(q)[self.arm_index]
        return None


def cloud_obstacle_sdf(points: np.ndarray, spacing: float = 0.01, radius: float = 0.003) -> str:
    """Returns the SDF text of a static model standing for an observed cloud (m, 3) in world: a
    sphere of `radius` (the margin) at one point per `spacing` voxel. The refinement's collision
    queries on a partial model see only what the cameras saw.

    The spacing is a trade: the finger capsules (radius 8.5 mm and up) sink at most about 2.5 mm
    between spheres 10 mm apart, and the refinement's time grows faster than the sphere count
    (measured: a bottle's two views, 1767 spheres at 5 mm, 491 s for 8 candidates; 482 at 10 mm, 10 s,
    the same decisions)."""
    p, _ = voxel_downsample(np.asarray(points, float), np.zeros_like(points), spacing)
    spheres = "".join(
        f'<collision name="c{i}"><pose>{x:.5f} {y:.5f} {z:.5f} 0 0 0</pose>'
        f"<geometry><sphere><radius>{radius}</radius></sphere></geometry></collision>"
        for i, (x, y, z) in enumerate(p)
    )
    return (
        '<?xml version="1.0"?><sdf version="1.9"><model name="observed"><static>true</static>'
        f'<link name="observed">{spheres}</link></model></sdf>'
    )
