"""Refinement of grasp candidates with Drake: collision queries and arm inverse kinematics.

The winning candidates of the optimisation are walked down in rank; the first whose pre-grasp,
approach and grasp are collision-free (within a small tolerance at the grasp, where hand and object
touch by design) and reachable by the arm, with a collision-free path from home, is chosen. Each
rejected candidate records why.
"""

import dataclasses

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve


@dataclasses.dataclass
class RefineConfig:
    # Ranked clusters tried, best first, before the search gives up ("no feasible candidate").
    max_candidates: int = 20
    # Clearance (m) the arm keeps from the object, the table, its hand and itself, everywhere; at the
    # grasp it is solved with arm_margin more where it can be.
    clearance: float = 0.003
    arm_margin: float = 0.02
    # Depth (m) the hand may touch the table by (a pinch of something low grazes it, as the
    # optimiser allows).
    table_penetration: float = 0.003
    # Depth (m) the open hand may press into the object at the grasp and graze it at the pre-grasp and
    # on the approach: the fingers close until they touch, so the hand need not arrive in contact.
    # A trade, measured: at 4 mm on the approach a thumb knocked the water glass over; at 1 mm the
    # thin tablet tube's own pinch was refused (its fingers pass a millimetre from it, less than the
    # localisation error); at 2 mm (3 at the grasp) both lift 3/3.
    grasp_penetration: float = 0.003
    approach_penetration: float = 0.002
    # Wrist poses checked (and solved) along the approach, pre-grasp and grasp excluded.
    approach_samples: int = 3
    # Joint-space samples checked on the way from home to the pre-grasp: at least path_samples per
    # segment, and one per path_step (rad) of the joint that moves most (about 8 mm of the hand's
    # travel at the LWR's reach).
    path_samples: int = 24
    path_step: float = 0.01
    # The largest step (rad, any arm joint) between consecutive knots of the approach, which spans a
    # few centimetres of the wrist's travel: more means the IK jumped between the arm's redundant
    # configurations.
    max_knot_step: float = 0.35
    # Height (m) of the via point above the pre-grasp when the direct path collides.
    via_height: float = 0.15
    # How open the hand arrives, as fractions of the demonstrated opening h_t - h_g, tried in turn
    # while the open hand collides, after the candidate's own (the optimiser's choice: no link below
    # the table, clear of the object as its probes see it): wider, then narrower, down to arriving
    # at the contact configuration itself (0).
    openings: list[float] = dataclasses.field(default_factory=lambda: [1.0, 1.5, 2.0, 0.5, 0.0])
    # Random restarts of each inverse-kinematics solve after the seeded one (they cost time only when a
    # solve fails: at 2, lift poses the arm reaches from elsewhere were refused as unreachable).
    ik_restarts: int = 5
    # Wrist poses checked along the lift (the arm carrying the closed hand must not fold into it).
    lift_samples: int = 2
    # Hand configurations checked against the table along the fingers' closing sweep, as fractions
    # of the way from the contact configuration back to the arrival opening (the fingers touch the
    # object on the way by design; a finger that touches the table stops there).
    closing_sweep: list[float] = dataclasses.field(default_factory=lambda: [0.25, 0.5, 0.75])


@dataclasses.dataclass
class Refined:
    """The chosen candidate and its joint-space plan, or why none was feasible."""

    # Index into the plan's clusters of the chosen one, None if none.
    cluster: int | None
    plan: object | None  # pipeline.trajectory.JointPlan
    X_WH: np.ndarray | None
    # (cluster rank, reason) for every rejected candidate, in order.
    rejected: list
    refine_s: float = 0.0
    # The fraction of the demonstrated opening the chosen candidate's hand arrives with.
    opening: float | None = None

    @property
    def failure_mode(self) -> str | None:
        """None when a candidate was chosen; otherwise the commonest reason, by the protocol's names."""
        if self.cluster is not None:
            return None
        reasons = [r for _, r in self.rejected]
        if not reasons:
            return "no feasible candidate"
        if all(r.startswith("unreachable") for r in reasons):
            return "unreachable"
        # The commonest collision names the failure: "collision (hand-table) at the grasp", ...
        collisions = [r for r in reasons if r.startswith("collision")]
        if collisions:
            return max(sorted(set(collisions)), key=collisions.count)
        return "no feasible candidate"


class FreeHand:
    """The hand alone, its base a free body, with the table and the object (at X_WO, or a static
    model), for the collision queries of the hand that do not depend on the arm: at a given wrist
    pose, no inverse kinematics is needed to know whether the open hand hits the object or the table.
    The hand's pairs are those physics collides (its fingers against each other included)."""

    def __init__(self, hand, object_model: str, X_WO: np.ndarray | None):
        from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
        from pydrake.systems.framework import DiagramBuilder

        from pipeline.paths import make_parser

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
        model (an observed cloud's obstacle, pipeline.refine.cloud_obstacle_sdf)."""
        from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
        from pydrake.multibody.plant import MultibodyPlantConfig
        from pydrake.systems.framework import DiagramBuilder

        from pipeline.scene import build_station

        builder = DiagramBuilder()
        station = build_station(
            scenario,
            builder,
            objects={"object": (object_model, None if X_WO is None else RigidTransform(X_WO))},
            plant_config=MultibodyPlantConfig(time_step=0.0),
        )
        self.station = station
        self.plant = plant = station.plant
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
        from everything where that succeeds, else with the clearance alone; None when neither leaves
        the arm `clearance` clear."""
        for room in ([clearance + margin] if margin > 0 else []) + [clearance]:
            q_clear = self.solve_ik(X_WH, q_hand, q_seed, room, restarts=restarts, rng=rng, near=near)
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
        from pipeline.trajectory import interpolate_poses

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
    ) -> np.ndarray | None:
        """Returns arm joints (n_arm,) that put the wrist at X_WH (4, 4) with the hand at q_hand, keeping
        `clearance` between the arm and everything (its hand included), or None. clearance None:
        reachability alone. near: the solution closest to q_seed in joint space (a knot of a path
        must not jump to another of the arm's redundant configurations: the drives cannot follow)."""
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
        rng = rng or np.random.default_rng(0)
        seeds = [np.asarray(q_seed, float)] + [rng.uniform(self.lower, self.upper) for _ in range(restarts)]
        for seed in seeds:
            q0[self.arm_index] = seed
            prog.SetInitialGuess(q, q0)
            try:
                result = Solve(prog)
            except RuntimeError:
                # Drake's distance gradient can fail an assertion for two boxes exactly touching
                # (BoxBoxGradient, e.g. the Allegro's boxes on a box-shaped object); that start
                # is lost, not the trial: the next restart begins elsewhere.
                continue
            if result.is_success():
                return result.GetSolution(q)[self.arm_index]
        return None


def _motion_for(workcell, cfg: RefineConfig, motion, X_WH, q, X_pre, q_open, fingers, rng):
    """Returns (JointPlan, None) for a candidate's motion (wrist X_WH, contact configuration q, the
    hand arriving at q_open), or (None, reason)."""
    from pipeline.trajectory import arm_path, grasp_plan, interpolate_poses, path_violation

    home = np.asarray(workcell.station.arm.home, float)
    restarts = cfg.ik_restarts
    # The hand where it arrives, at the grasp and at the pre-grasp and along the approach, does not
    # depend on the arm: checked first, with no inverse kinematics.
    free = workcell.free_hand
    why = free.violation(X_WH, q_open, cfg.grasp_penetration, cfg.table_penetration)
    if why is not None:
        return None, why + " at the grasp"
    why = free.violation(X_pre, q_open, cfg.approach_penetration, cfg.table_penetration)
    if why is not None:
        return None, why + " at the pre-grasp"
    for X in interpolate_poses(X_pre, X_WH, cfg.approach_samples):
        why = free.violation(X, q_open, cfg.approach_penetration, cfg.table_penetration)
        if why is not None:
            return None, why + " on the approach"
    for f in cfg.closing_sweep:
        why = free.violation(X_WH, q + f * (np.asarray(q_open) - q), np.inf, cfg.table_penetration)
        if why is not None:
            return None, why + " in the closing"
    # Reachability first, so that an unreachable pose says so (and not "collision").
    q_grasp = workcell.solve_ik(X_WH, q_open, home, None, restarts=restarts, rng=rng)
    if q_grasp is None:
        return None, "unreachable"
    # The hand arrives open; closing is the physics' business. The IK keeps the arm clear; a hand
    # that must graze the table to be there is judged by the check that follows.
    # (The hand's pose is fixed there, so only an arm collision can be solved away.)
    # The arm with room to spare around the grasp, so that the approach's poses have clear
    # configurations near it.
    if workcell.arm_violation(q_grasp, q_open, cfg.clearance + cfg.arm_margin) is not None:
        q_clear = workcell.resolve_clear(
            X_WH, q_open, q_grasp, cfg.clearance, cfg.arm_margin, restarts=restarts, rng=rng, near=True
        )
        q_grasp = q_grasp if q_clear is None else q_clear
    why = workcell.violation(q_grasp, q_open, cfg.clearance, cfg.grasp_penetration, cfg.table_penetration)
    if why is not None:
        return None, why + " at the grasp"
    # The closed hand too: the arm must not be in the fingers' way when they close on the object.
    why = workcell.arm_violation(q_grasp, q, cfg.clearance)
    if why is not None:
        return None, why + " at the grasp"
    q_pre = workcell.solve_ik(X_pre, q_open, q_grasp, None, restarts=restarts, rng=rng, near=True)
    if q_pre is None:
        return None, "unreachable"
    why = workcell.violation(q_pre, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
    if why is not None:
        if "arm" not in why:
            return None, why + " at the pre-grasp"
        q_pre = workcell.solve_ik(X_pre, q_open, q_pre, cfg.clearance, restarts=restarts, rng=rng, near=True)
        why = "unreachable" if q_pre is None else workcell.violation(
            q_pre, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration
        )  # fmt: skip
        if why is not None:
            return None, why + " at the pre-grasp" if why != "unreachable" else why
    # The approach, solved at intermediate wrist poses (no penetration of the object on the way),
    # each knot near the joint-space blend of the pre-grasp's and the grasp's, and no two in a row
    # far apart: a knot on another of the arm's redundant configurations makes the spline swing the
    # hand through the object.
    approach, why = workcell.solve_approach(
        X_pre, X_WH, q_pre, q_grasp, q_open, cfg.approach_samples, cfg.max_knot_step, restarts, rng
    )
    if why is not None:
        return None, why
    for q_k in approach:
        why = workcell.violation(q_k, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
        if why is not None:
            return None, why + " on the approach"
    # The lift: the arm carries the closed hand up; it must not fold into it on the way.
    X_lift = np.array(X_WH, float)
    X_lift[2, 3] += motion.lift_m
    q_lift, why = workcell.solve_arm_clear(X_lift, q, q_grasp, cfg.clearance, restarts=restarts, rng=rng, near=True)
    if q_lift is None:
        return None, "unreachable (lift)" if why == "unreachable" else why + " in the lift"
    for t in np.linspace(0.0, 1.0, cfg.lift_samples + 2):
        why = workcell.arm_violation((1 - t) * q_grasp + t * q_lift, q, cfg.clearance)
        if why is not None:
            return None, why + " in the lift"
    # Home -> pre-grasp: direct if clear, else through a via point above the pre-grasp.
    graze = (cfg.path_samples, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
    way = [home, q_pre]
    if path_violation(workcell, home, q_pre, q_open, *graze) is not None:
        X_via = np.array(X_pre, float)
        X_via[2, 3] += cfg.via_height
        q_via = workcell.solve_ik(X_via, q_open, q_pre, cfg.clearance, restarts=restarts, rng=rng, near=True)
        if q_via is None or any(
            path_violation(workcell, a, b, q_open, *graze) is not None for a, b in ((home, q_via), (q_via, q_pre))
        ):
            return None, "collision on the path from home"
        way = [home, q_via, q_pre]
    plan = grasp_plan(
        way, approach, q_grasp, q_lift, q_open, q, fingers, motion, workcell.velocity_limits,
        workcell.station.hand.closing.speed,
    )  # fmt: skip
    # The drives follow a spline through the knots, not straight lines between them: the path that
    # is executed is the one checked, from home to the pre-grasp, densely enough that the hand moves
    # less than a centimetre between checks (sparser, a swipe past a 3 cm tube went unseen), and the
    # hand touching nothing.
    t_pre = plan.knots[plan.i_pre][0]
    travel = sum(float(np.max(np.abs(b - a))) for a, b in zip(way[:-1], way[1:], strict=True))
    samples = max(cfg.path_samples * (len(way) - 1), int(np.ceil(travel / cfg.path_step)))
    for q_arm in arm_path(plan, 0.0, t_pre, samples):
        why = workcell.violation(q_arm, q_open, cfg.clearance, 0.0, 0.0)
        if why is not None:
            return None, why + " on the path from home"
    # And the approach, as executed, with the approach's tolerance.
    for q_arm in arm_path(plan, t_pre, plan.t_close, 4 * (len(approach) + 1)):
        why = workcell.violation(q_arm, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
        if why is not None:
            return None, why + " on the approach"
    return plan, None


def grasp_motion_of(demo, hand, kin, X_WH: np.ndarray, q: np.ndarray):
    """Returns (X_WH_pre (4, 4), q_open (n_actuated,)) of a candidate grasp (wrist X_WH, joints q at
    contact): the demonstrated approach's pre-grasp h_t relative to h_g carried to X_WH, and the
    hand opened by the demonstrated h_t - h_g."""
    from pipeline.demonstration import _pose_matrix

    X_gt = np.linalg.inv(_pose_matrix(demo.point("h_g").X_WH)) @ _pose_matrix(demo.point("h_t").X_WH)
    q_t, q_g = demo.joints("h_t", hand), demo.joints("h_g", hand)
    q_open = kin.clamp((q + (q_t - q_g))[None])[0]
    return np.asarray(X_WH) @ X_gt, q_open


def closing_fingers(demo, hand) -> list[str]:
    """The fingers that close until contact and squeeze: those the demonstration gripped with (all of
    the hand's closing section when it does not say)."""
    named = [f for f in demo.grip_fingers if f in hand.closing.fingers]
    return named or list(hand.closing.fingers)


def refine(
    workcell, candidates, demo, kin, cfg: RefineConfig, motion, rng: np.random.Generator, start: int = 0
) -> Refined:
    """Walks down ranked candidates [(X_WH (4, 4), q (n_actuated,)) or (X_WH, q, opening), ...] from
    index `start` and returns the first feasible one with its JointPlan (Refined), or every
    rejection's reason (call again from its index + 1 for the next one).

    opening: the fraction of the demonstrated opening h_t - h_g the hand arrives with (the
    optimiser's choice, the largest that keeps every link above the table); narrower ones follow
    while the open hand collides. motion: the scenario's MotionConfig."""
    import time

    t0 = time.perf_counter()
    rejected = []
    fingers = closing_fingers(demo, kin.hand)
    for rank in range(start, min(len(candidates), cfg.max_candidates)):
        candidate = candidates[rank]
        X_WH, q = candidate[0], candidate[1]
        first = candidate[2] if len(candidate) > 2 else cfg.openings[0]
        X_pre, q_open = grasp_motion_of(demo, kin.hand, kin, X_WH, q)
        # A hand opened as wide as the demonstration's may not fit where this grasp is (fingers
        # through the table under a low object): then it arrives less open.
        openings = [first, *(o for o in cfg.openings if abs(o - first) > 1e-9)]
        for opening in openings:
            q_arrive = kin.clamp((q + opening * (q_open - q))[None])[0]
            plan, why = _motion_for(workcell, cfg, motion, X_WH, q, X_pre, q_arrive, fingers, rng)
            if plan is not None or not why.startswith("collision (hand-"):
                break
        if plan is not None:
            return Refined(rank, plan, np.asarray(X_WH), rejected, time.perf_counter() - t0, float(opening))
        rejected.append((rank, why))
    return Refined(None, None, None, rejected, time.perf_counter() - t0)


def cloud_obstacle_sdf(points: np.ndarray, spacing: float = 0.01, radius: float = 0.003) -> str:
    """Returns the SDF text of a static model standing for an observed cloud (m, 3) in world: a
    sphere of `radius` (the margin) at one point per `spacing` voxel. The refinement's collision
    queries on a partial model see only what the cameras saw.

    The spacing is a trade: the finger capsules (radius 8.5 mm and up) sink at most about 2.5 mm
    between spheres 10 mm apart, and the refinement's time grows faster than the sphere count
    (measured: a bottle's two views, 1767 spheres at 5 mm, 491 s for 8 candidates; 482 at 10 mm, 10 s,
    the same decisions)."""
    from pipeline.features import voxel_downsample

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
