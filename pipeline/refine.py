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
    # Clearance (m) the arm keeps from the object and the table, everywhere.
    clearance: float = 0.003
    # Depth (m) the hand may touch the table by (a pinch of something low grazes it, as the
    # optimiser allows).
    table_penetration: float = 0.003
    # Depth (m) the hand may press into the object at the grasp, where they touch by design, and
    # graze it at the pre-grasp and on the approach (a thumb entering a cup brushes its rim; open
    # fingers slide down beside a thin tube).
    grasp_penetration: float = 0.006
    approach_penetration: float = 0.004
    # Wrist poses checked (and solved) along the approach, pre-grasp and grasp excluded.
    approach_samples: int = 3
    # Joint-space samples checked on the way from home to the pre-grasp.
    path_samples: int = 24
    # Height (m) of the via point above the pre-grasp when the direct path collides.
    via_height: float = 0.15
    # The drives close towards q + squeeze (h_g - h_t): past first contact, so they squeeze.
    squeeze: float = 1.0
    # How open the hand arrives, as fractions of the demonstrated opening h_t - h_g, tried in turn
    # while the open hand collides (wider to clear a thin object at the pre-grasp, narrower to
    # clear the table at the grasp).
    openings: list[float] = dataclasses.field(default_factory=lambda: [1.0, 0.4])
    # Random restarts of each inverse-kinematics solve after the seeded one.
    ik_restarts: int = 2
    # The arm moves at most this fraction of its joint velocity limits between knots.
    velocity_fraction: float = 0.25
    # The lift of the wrist after closing, metres.
    lift_m: float = 0.25


@dataclasses.dataclass
class Refined:
    """The chosen candidate and its joint-space plan, or why none was feasible."""

    # Index into the plan's clusters of the chosen one, None if none.
    cluster: int | None
    plan: object | None  # pipeline.simulate.JointPlan
    X_WH: np.ndarray | None
    # (cluster rank, reason) for every rejected candidate, in order.
    rejected: list
    refine_s: float = 0.0

    @property
    def failure_mode(self) -> str | None:
        """None when a candidate was chosen; otherwise the commonest reason, by the protocol's names."""
        if self.cluster is not None:
            return None
        reasons = [r for _, r in self.rejected]
        if not reasons:
            return "no feasible candidate"
        if all(r == "unreachable" for r in reasons):
            return "IK failure"
        if any(r.startswith("collision") for r in reasons):
            return "collision on approach"
        return "no feasible candidate"


class Workcell:
    """The robot, the table and the object at X_WO in one continuous plant with SceneGraph, for
    collision queries and inverse kinematics with minimum-distance constraints.

    Geometry groups: "arm", "hand", "object", "table". At the grasp the hand and the object touch by
    design, so a second context filters their pairs out of the IK's distance constraint.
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
        # Only the robot against its surroundings counts: not the hand's links among themselves, not
        # the arm against the hand it carries, not the object resting on the table.
        sets = {g: GeometrySet(ids) for g, ids in by_group.items()}
        empty = GeometrySet()
        ignored = (
            CollisionFilterDeclaration()
            .ExcludeWithin(sets.get("hand", empty))
            .ExcludeWithin(sets.get("arm", empty))
            .ExcludeBetween(sets.get("arm", empty), sets.get("hand", empty))
            .ExcludeBetween(sets.get("object", empty), sets.get("table", empty))
        )
        self.contexts = {}
        for kind in ("free", "grasp"):
            context = self.diagram.CreateDefaultContext()
            manager = station.scene_graph.collision_filter_manager(
                station.scene_graph.GetMyMutableContextFromRoot(context)
            )
            manager.Apply(ignored)
            if kind == "grasp":
                manager.Apply(
                    CollisionFilterDeclaration().ExcludeBetween(sets.get("hand", empty), sets.get("object", empty))
                )
            self.contexts[kind] = context
        self.arm_joints = [plant.GetJointByName(n, station.arm_model) for n in station.arm.joints]
        self.arm_index = [j.position_start() for j in self.arm_joints]
        self.hand_joints = {
            n: plant.GetJointByName(n, station.hand_model)
            for n in [*station.hand.actuated_joints, *(c.joint for c in station.hand.coupled_joints)]
        }
        self.H = plant.GetBodyByName(station.hand.base_link, station.hand_model).body_frame()
        self.lower = np.array([j.position_lower_limits()[0] for j in self.arm_joints])
        self.upper = np.array([j.position_upper_limits()[0] for j in self.arm_joints])

    def _plant_context(self, kind: str):
        return self.plant.GetMyMutableContextFromRoot(self.contexts[kind])

    def set_robot(self, q_arm: np.ndarray, q_hand: np.ndarray, kind: str = "free"):
        """Sets the arm (n_arm,) and actuated hand joints (n_actuated,) in a context; returns it."""
        context = self._plant_context(kind)
        q = self.plant.GetPositions(context).copy()
        q[self.arm_index] = q_arm
        for name, value in self.station.hand.joint_values(q_hand).items():
            q[self.hand_joints[name].position_start()] = value
        self.plant.SetPositions(context, q)
        return context

    def distances(self, q_arm: np.ndarray, q_hand: np.ndarray, max_distance: float = 0.02) -> dict:
        """Returns {(group, group): smallest signed distance (m)} of the robot's pairs with anything
        within max_distance (pairs farther apart are absent)."""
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
        clearance from the object and the table; the hand may press into the object by
        grasp_penetration (None: it keeps the clearance too) and into the table by table_penetration."""
        for (a, b), d in self.distances(q_arm, q_hand).items():
            if (a, b) == ("hand", "object"):
                limit = clearance if grasp_penetration is None else -grasp_penetration
            elif (a, b) == ("hand", "table"):
                limit = -table_penetration
            elif "arm" in (a, b):
                limit = clearance
            else:
                continue
            if d < limit - 1e-4:
                return f"collision ({a}-{b})"
        return None

    def solve_ik(
        self,
        X_WH: np.ndarray,
        q_hand: np.ndarray,
        q_seed: np.ndarray,
        clearance: float | None,
        grasp: bool = False,
        restarts: int = 4,
        rng: np.random.Generator | None = None,
    ) -> np.ndarray | None:
        """Returns arm joints (n_arm,) that put the wrist at X_WH (4, 4) with the hand at q_hand, keeping
        `clearance` between the robot and everything (at the grasp, not between hand and object), or
        None. clearance None: reachability alone."""
        plant = self.plant
        kind = "grasp" if grasp else "free"
        context = self.set_robot(q_seed, q_hand, kind)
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


def _motion_for(workcell, cfg: RefineConfig, X_WH, q, X_pre, q_open, q_closed, lift_m, rng):
    """Returns (JointPlan, None) for a candidate's motion, or (None, reason)."""
    from pipeline.simulate import GraspMotion, JointPlan
    from pipeline.trajectory import interpolate_poses, path_violation, segment_time

    home = np.asarray(workcell.station.arm.home, float)
    restarts = cfg.ik_restarts
    # Reachability first, so that an unreachable pose says so (and not "collision").
    q_grasp = workcell.solve_ik(X_WH, q_open, home, None, restarts=restarts, rng=rng)
    if q_grasp is None:
        return None, "unreachable"
    # The hand arrives open; closing is the physics' business. The IK keeps the arm clear; a hand
    # that must graze the table to be there is judged by the check that follows.
    # (The hand's pose is fixed there, so only an arm collision can be solved away.)
    why = workcell.violation(q_grasp, q_open, cfg.clearance, cfg.grasp_penetration, cfg.table_penetration)
    if why is not None and "arm" in why:
        q_clear = workcell.solve_ik(X_WH, q_open, q_grasp, 0.0, grasp=True, restarts=restarts, rng=rng)
        q_grasp = q_grasp if q_clear is None else q_clear
    why = workcell.violation(q_grasp, q_open, cfg.clearance, cfg.grasp_penetration, cfg.table_penetration)
    if why is not None:
        return None, why + " at the grasp"
    q_pre = workcell.solve_ik(X_pre, q_open, q_grasp, None, restarts=restarts, rng=rng)
    if q_pre is None:
        return None, "unreachable"
    why = workcell.violation(q_pre, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
    if why is not None:
        if "arm" not in why:
            return None, "collision at the pre-grasp"
        q_pre = workcell.solve_ik(X_pre, q_open, q_pre, 0.0, restarts=restarts, rng=rng)
        if q_pre is None or workcell.violation(
            q_pre, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration
        ):
            return None, "collision at the pre-grasp"
    # The approach, solved at intermediate wrist poses (no penetration of the object on the way).
    approach = []
    seed = q_pre
    for X in interpolate_poses(X_pre, X_WH, cfg.approach_samples):
        q_k = workcell.solve_ik(X, q_open, seed, 0.0, grasp=True, restarts=restarts, rng=rng)
        if q_k is None:
            q_k = workcell.solve_ik(X, q_open, seed, None, restarts=restarts, rng=rng)
        if q_k is None or workcell.violation(
            q_k, q_open, cfg.clearance, cfg.approach_penetration, cfg.table_penetration
        ):
            return None, "collision on the approach"
        approach.append(q_k)
        seed = q_k
    X_lift = np.array(X_WH, float)
    X_lift[2, 3] += lift_m
    q_lift = workcell.solve_ik(X_lift, q_closed, q_grasp, None, restarts=restarts, rng=rng)
    if q_lift is None:
        return None, "unreachable (lift)"
    # Home -> pre-grasp: direct if clear, else through a via point above the pre-grasp.
    graze = (cfg.path_samples, cfg.clearance, cfg.approach_penetration, cfg.table_penetration)
    way = [home, q_pre]
    if path_violation(workcell, home, q_pre, q_open, *graze) is not None:
        X_via = np.array(X_pre, float)
        X_via[2, 3] += cfg.via_height
        q_via = workcell.solve_ik(X_via, q_open, q_pre, cfg.clearance, restarts=restarts, rng=rng)
        if q_via is None or any(
            path_violation(workcell, a, b, q_open, *graze) is not None for a, b in ((home, q_via), (q_via, q_pre))
        ):
            return None, "collision on the path from home"
        way = [home, q_via, q_pre]
    timing = GraspMotion(X_WH_pre=X_pre, X_WH=X_WH, q_open=q_open, q_closed=q_closed)
    t = timing.settle_s
    knots = [(0.0, home, q_open), (t, home, q_open)]
    for a, b in zip(way[:-1], way[1:], strict=True):
        t += segment_time(workcell, a, b, cfg.velocity_fraction)
        knots.append((t, b, q_open))
    step = timing.approach_s / (len(approach) + 1)
    for q_k in [*approach, q_grasp]:
        t += step
        knots.append((t, q_k, q_open))
    t_close = t
    t += timing.close_s
    knots.append((t, q_grasp, q_closed))
    t_closed = t
    t += max(timing.lift_s, segment_time(workcell, q_grasp, q_lift, cfg.velocity_fraction))
    knots.append((t, q_lift, q_closed))
    t_lifted = t
    t += timing.hold_s
    knots.append((t, q_lift, q_closed))
    return JointPlan(knots=knots, t_close=t_close, t_closed=t_closed, t_lifted=t_lifted), None


def grasp_motion_of(demo, hand, kin, X_WH: np.ndarray, q: np.ndarray, squeeze: float):
    """Returns (X_WH_pre (4, 4), q_open, q_closed) of a candidate grasp (wrist X_WH, joints q at
    contact): the demonstrated approach's pre-grasp h_t relative to h_g, carried to X_WH; the hand
    open by the demonstrated h_t - h_g, and closing past contact by squeeze (h_g - h_t)."""
    from pipeline.demonstration import _pose_matrix

    X_gt = np.linalg.inv(_pose_matrix(demo.point("h_g").X_WH)) @ _pose_matrix(demo.point("h_t").X_WH)
    q_t, q_g = demo.joints("h_t", hand), demo.joints("h_g", hand)
    q_open = kin.clamp((q + (q_t - q_g))[None])[0]
    q_closed = kin.clamp((q + squeeze * (q_g - q_t))[None])[0]
    return np.asarray(X_WH) @ X_gt, q_open, q_closed


def refine(workcell, candidates, demo, kin, cfg: RefineConfig, rng: np.random.Generator) -> Refined:
    """Walks down ranked candidates [(X_WH (4, 4), q (n_actuated,)), ...] and returns the first
    feasible one with its JointPlan (Refined), or every rejection's reason."""
    import time

    t0 = time.perf_counter()
    rejected = []
    for rank, (X_WH, q) in enumerate(candidates[: cfg.max_candidates]):
        X_pre, q_open, q_closed = grasp_motion_of(demo, kin.hand, kin, X_WH, q, cfg.squeeze)
        # A hand opened as wide as the demonstration's may not fit where this grasp is (fingers
        # through the table under a low object): then it arrives less open.
        for opening in cfg.openings:
            q_arrive = kin.clamp((q + opening * (q_open - q))[None])[0]
            plan, why = _motion_for(workcell, cfg, X_WH, q, X_pre, q_arrive, q_closed, cfg.lift_m, rng)
            if plan is not None or not (why.startswith("collision (hand-") or why == "collision at the pre-grasp"):
                break
        if plan is not None:
            return Refined(rank, plan, np.asarray(X_WH), rejected, time.perf_counter() - t0)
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
