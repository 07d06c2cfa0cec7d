"""Verification before execution: simulate the best feasible candidates on a model of the object built
only from what the planner perceived, and execute the first that holds.

The model never sees the true object: its surface is the planner's own voxelised signed distance of
the cloud it saw (pipeline.optimise.CompiledScorer), cut into convex parts (the inside voxels
clustered by k-means, each cluster replaced by its convex hull, and a hull that stands proud of the
perceived surface, as the chord of a curved wall does, split until none does: a cup's cavity and a
handle's hole stay open, its wall as thin as it was seen); a cloud seen from two views only, whose
back is unknown, is closed by its convex hull down to the table. Its mass is the object's nominal
mass where the robot is told it (the judge draws the true one around it), else the volume of the
cloud's convex hull times a nominal density; it must hold at the corners of household objects'
physics that fail grasps (grippy and light, slippery and heavy), standing offset by the robot's
localisation error one way and then the other. The candidate's joint-space plan is executed on it
from the pre-grasp (the path from home does not touch the object), and the judge's rule (lifted,
held by enough fingers) decides.
"""

import atexit
import dataclasses
import os
import pickle
import select
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import trimesh
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from scipy.cluster.vq import kmeans2
from scipy.spatial import cKDTree

from pipeline.judge import Physics
from pipeline.objects import object_sdf
from pipeline.poses import pose_offset
from pipeline.simulate import execute_plan
from pipeline.trajectory import from_pregrasp


@dataclasses.dataclass
class VerifyConfig:
    # Feasible candidates simulated on the perceived model, best first, until one holds; that one is
    # executed (0: none, the first feasible candidate is executed as it is). Measured on the Allegro's
    # YCB trials: 7 of 10 verified grasps lifted, 1 of 9 when none of 3 candidates verified.
    candidates: int = 5
    # Planning rounds more, on the same cloud, when one leaves nothing to execute: no feasible
    # candidate, or (verification on) none that holds on the perceived object. 0: one plan only.
    # Measured on experiment 1 (README): 1 replan lifted 48/63 novel against 41/63 with none
    # (2026-12-17). With the verification's early stop the later rounds cost less, and 3 lifted
    # 54/63 against 53/63 with 1, the Allegro's set 12/18 against 11/18, none lost (2026-12-24):
    # the trials that plan a third and fourth time take about 1.7x as long, the others the same.
    replans: int = 3
    # The perceived object's nominal density (kg/m^3, over its cloud's convex hull; used when its
    # nominal mass is not known: experiment 1 with the nominal mass lifted 46/63 novel, with this
    # density for every object 48/63, README), and the physics
    # it must hold in, [friction, factor on the nominal mass] each: the corners of household objects'
    # range that fail grasps. Low friction with a heavy object lets it slide out; high friction keeps
    # a tall one's base on the table so that the squeeze tips it over (measured: a tablet tube held
    # at 0.5, toppled at 0.95). They are simulated in this order, up to the first a candidate fails
    # in, and where no candidate holds in all of them the one that scores highest (Verifier.score:
    # the physics held in before the first failure, and that one's fraction of the lift) is
    # executed; so the physics most grasps hold in goes first, and a grasp that holds in part of the
    # range is preferred to one that holds nowhere. (Which candidate holds in all, and is executed,
    # does not depend on the order.) Measured on the tablet pinch of the toothpaste tube
    # (experiment 1, seed 1), slippery and heavy first: no candidate of two plans held in both, all
    # ten failed the slippery one, the first of them was executed and slipped; the one that held in
    # the grippy, light physics lifted the true tube.
    density: float = 400.0
    physics: list[list[float]] = dataclasses.field(default_factory=lambda: [[1.0, 0.8], [0.5, 1.25]])
    # Convex parts of the perceived surface: first this many k-means clusters of its inside voxels;
    # then a part that stands more than `bulge` (m) proud of the perceived surface is split in two,
    # again and again, up to max_parts in all. Measured on a tea cup (3 mm wall, 45 mm radius): 24
    # parts alone fill each arc's chord, a wall 7 mm thick at the rim and 1.7x the cup's volume,
    # and its rim grasps held on the model with fingers pressing where the cup has no wall (they
    # closed on nothing on the cup itself).
    parts: int = 24
    bulge: float = 0.0015
    max_parts: int = 128
    # The verification's lift: None, the plan's own (the one the judge executes); or a shorter one,
    # lift_m (m) in lift_s (s). Then the hold (s). A short lift passes grasps that turn in the hand
    # and slide out later in the lift: on the Allegro's YCB set, 4 of 15 grasps verified on a 0.06 m
    # lift in 0.6 s slipped in the judge's lift; the mustard bottle's also fails the whole lift on
    # the perceived object (README, Measured here).
    lift_m: float | None = None
    lift_s: float = 0.6
    hold_s: float = 0.3
    # A grasp holds on the perceived object only if no finger presses the hand's other fingers
    # harder, after the squeeze, than it presses the object and than the judge's grip force: such a
    # finger slid off the perceived surface, and its grip rests on a margin that the true object
    # need not give (measured: a mug-rim grasp of tea cup 2 held on the perceived model with the
    # thumb 9 N on the middle finger and 2.7 N on the model, and was squeezed out of the true cup).
    # False: the lift alone decides.
    self_contact: bool = True
    # The robot's localisation error, [mm, degrees] (its stated accuracy; the protocol's is 2 mm and
    # 2 degrees): in the last physics the perceived object stands offset by that much (a turn about
    # a random axis through its cloud's centre and a shift in a random direction, drawn once per
    # object from the planner's stream), in the one before it by the inverse offset, and so on in
    # turn, so that a grasp that holds only where the object was seen is not executed. (Counted
    # from the last, each default physics keeps the offset it had when the slippery one came
    # first.) Measured on a mug-rim grasp of tea cup 1 that held on the perceived model where it
    # was seen and was squeezed out of the true cup 2 mm and 2 degrees away: on the perceived model
    # at the true pose it was squeezed out too. [0, 0]: the object where it was seen.
    pose_noise: list[float] = dataclasses.field(default_factory=lambda: [2.0, 2.0])
    # Processes that simulate a candidate's other physics while this one simulates its first (each
    # is independent of the others: the score is the same as in turn), up to one per physics more;
    # the ones still running when a physics fails are abandoned. 0: every physics here, in turn
    # (also where the machine has one core). A worker is started once per process and kept.
    workers: int = 1
    # The workers take a candidate only while the machine's 1-minute load average is below its
    # cores plus this: with every core taken (trials side by side) they would compete with them,
    # and an abandoned run costs what it ran. Measured (experiment 1 in three processes on two
    # cores, every trial the same): median trial 55 s with a worker beside each, 43 s without.
    busy_load: float = 0.5


def _hull(points: np.ndarray):
    if len(points) < 4:
        return None
    try:
        hull = trimesh.convex.convex_hull(points)
    except Exception:
        return None
    return hull if hull.volume > 1e-9 else None


def _bulge(hull, tree: cKDTree, p_WO: np.ndarray, n_WO: np.ndarray, reach: float, floor: float) -> float:
    """How far (m) the convex part `hull` stands proud of the perceived surface: the largest height
    of its surface (its faces' centroids and samples) over the tangent plane of the nearest cloud
    point (p_WO, n_WO (m, 3), outward normals; `tree` over p_WO), where a cloud point is within
    `reach` and above `floor` (the table, where the cloud has no points)."""
    samples = np.vstack([hull.triangles_center, trimesh.sample.sample_surface(hull, 64, seed=0)[0]])
    samples = samples[samples[:, 2] >= floor]
    if not len(samples):
        return 0.0
    dist, k = tree.query(samples, distance_upper_bound=reach)
    known = np.isfinite(dist)
    if not known.any():
        return 0.0
    k = k[known]
    return float(np.max(np.einsum("ij,ij->i", samples[known] - p_WO[k], n_WO[k])))


def perceived_parts(
    grid, p_WO: np.ndarray, partial: bool, n_parts: int, rng: np.random.Generator, n_WO: np.ndarray | None = None,
    bulge: float = np.inf, max_parts: int | None = None,
) -> list:  # fmt: skip
    """Convex trimeshes (world frame) of the object as perceived: k-means clusters of the inside
    voxels of its signed-distance grid (pipeline.optimise.SignedDistanceGrid), each by its convex
    hull; with the cloud's outward normals n_WO (m, 3), each hull that stands more than `bulge` (m)
    proud of the perceived surface (a chord across a cup's curved wall) is split in two by k-means,
    until none does or there are max_parts (None: n_parts); for a partial cloud, the
    convex hull of the points and their shadow on the table (z = 0)."""
    if partial:
        floor = p_WO.copy()
        floor[:, 2] = 0.0
        hull = _hull(np.vstack([p_WO, floor]))
        return [hull] if hull is not None else []

    h = grid.h
    centres = grid.inside_centres()
    centres = centres[centres[:, 2] >= 0.5 * h]  # nothing below the table top
    if len(centres) < 8:
        return []
    k = int(min(n_parts, max(1, len(centres) // 20)))
    _, label = kmeans2(centres, k, seed=rng, minit="++")
    # Each part is the hull of its inside voxels' centres and of the cloud's points nearest them:
    # the perceived surface itself (the voxels' corners would stand up to 2 mm proud of it, and a
    # finger would find on the model a contact it misses on the object).
    # Each part reaches one voxel into its neighbours (centres within a voxel's diagonal): adjacent
    # parts overlap rather than leave slits up to a voxel wide between their hulls, which would cut
    # a thin wall through.
    voxels = cKDTree(centres)
    _, nearest = voxels.query(p_WO)
    surface = label[nearest]

    def part(members: np.ndarray, points: np.ndarray):
        grown = np.unique(np.concatenate(voxels.query_ball_point(centres[members], 1.01 * np.sqrt(3) * h)))
        pts = np.vstack([centres[grown], p_WO[points], p_WO[np.isin(nearest, grown)]])
        pts[:, 2] = np.maximum(pts[:, 2], 0.0)
        return _hull(pts)

    groups = [(np.nonzero(label == j)[0], np.nonzero(surface == j)[0]) for j in range(k)]
    max_parts = n_parts if max_parts is None else max_parts
    refine = n_WO is not None and np.isfinite(bulge) and max_parts > len(groups)
    tree = cKDTree(p_WO) if refine else None
    parts, queue = [], [(g, part(*g)) for g in groups]
    while queue:
        (members, points), hull = queue.pop(0)
        if hull is None:
            continue
        split = (
            refine
            and len(parts) + len(queue) + 2 <= max_parts
            and len(members) >= 8
            and _bulge(hull, tree, p_WO, n_WO, grid.reach, h) > bulge
        )
        if not split:
            parts.append(hull)
            continue
        # Two clusters of the part's voxels; each surface point goes with the nearer one.
        _, sub = kmeans2(centres[members], 2, seed=rng, minit="++")
        if sub.min() == sub.max():
            parts.append(hull)
            continue
        _, near = cKDTree(centres[members]).query(p_WO[points])
        for j in (0, 1):
            g = (members[sub == j], points[sub[near] == j])
            queue.append((g, part(*g)))
    return parts


def perceived_object(
    grid,
    p_WO: np.ndarray,
    partial: bool,
    config: VerifyConfig,
    folder: Path,
    rng: np.random.Generator,
    mass_kg: float | None = None,
    n_WO: np.ndarray | None = None,
) -> str | None:
    """Writes the perceived object (its convex parts and an SDF of one free body whose frame is the
    world's, so that it starts where it was perceived) into `folder`; returns the SDF file's path,
    or None when nothing solid was perceived. mass_kg: the object's nominal mass (None: the cloud's
    hull volume times config.density); the inertia is the hull's, scaled to that mass. n_WO: the
    cloud's outward normals (m, 3), with which no part stands more than config.bulge proud of the
    perceived surface (None: config.parts parts as k-means cuts them)."""
    parts = perceived_parts(grid, p_WO, partial, config.parts, rng, n_WO, config.bulge, config.max_parts)
    if not parts:
        return None
    hull = _hull(p_WO)
    if hull is None:
        return None
    # One density over the hull misjudges real objects up to 4x both ways (experiment 1's objects,
    # mass over hull volume: a herring tin 800 kg/m^3, a stapler 934, a cutlery holder 108): the
    # robot's nominal mass does not. (Measured on experiment 1: no gain, 46/63 against 48/63.)
    mass = float(mass_kg) if mass_kg else float(hull.volume * config.density)
    com = np.asarray(hull.center_mass)
    inertia = np.asarray(hull.moment_inertia) * (mass / hull.mass)
    uris = []
    for k, part in enumerate(parts):
        part.export(Path(folder) / f"part_{k:02d}.obj")
        uris.append(f"part_{k:02d}.obj")
    hull.export(Path(folder) / "visual.obj")
    path = Path(folder) / "perceived.sdf"
    path.write_text(object_sdf("perceived", mass, com, inertia, "visual.obj", uris))
    return str(path)


def slid_off(result, grip_force_n: float) -> bool:
    """Whether, after the squeeze, a finger pressed the hand's other fingers harder than it pressed
    the object and than grip_force_n (N): a pipeline.simulate.LiftResult's per-finger forces."""
    on_object = result.finger_forces_n
    return any(f > max(grip_force_n, on_object.get(name, 0.0)) for name, f in result.finger_self_forces_n.items())


class _AbandonedError(Exception):
    """A worker's simulation whose verdict is no longer wanted (a physics before it failed)."""


def _write_message(fd: int, message) -> None:
    """Writes a pickled message, its length first, on a pipe's file descriptor."""
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(len(data).to_bytes(8, "little") + data)
    while view:
        view = view[os.write(fd, view) :]


def _read_message(fd: int):
    """Reads one message _write_message wrote; EOFError at the pipe's end. Unbuffered, so that
    select on the descriptor tells whether another is waiting."""

    def exactly(n: int) -> bytes:
        chunks = []
        while n:
            chunk = os.read(fd, n)
            if not chunk:
                raise EOFError
            chunks.append(chunk)
            n -= len(chunk)
        return b"".join(chunks)

    return pickle.loads(exactly(int.from_bytes(exactly(8), "little")))


def _worker_main() -> None:
    """A verification worker process (python -c "from pipeline.verify import _worker_main;
    _worker_main()"): reads pickled jobs (id, scenario schema, its YAML, SDF, X_WP, plan, physics) on
    standard input and writes (id, LiftResult | "error" | None) on its own pipe; an ("abandon", id)
    read while it simulates that job ends it early, with None."""
    jobs = 0
    # The results go on the standard output's pipe alone: anything printed goes to standard error.
    results = os.dup(1)
    os.dup2(2, 1)
    scenarios, abandoned, inbox = {}, set(), []

    def read_waiting() -> None:
        # Messages that arrived while a job ran: abandonments, and the next jobs, kept in order.
        while select.select([jobs], [], [], 0.0)[0]:
            try:
                message = _read_message(jobs)
            except EOFError:
                # The parent has gone or shut this worker down: no verdict is wanted any more.
                os._exit(0)
            if message[0] == "abandon":
                abandoned.add(message[1])
            else:
                inbox.append(message)

    while True:
        if inbox:
            job = inbox.pop(0)
        else:
            try:
                job = _read_message(jobs)
            except EOFError:
                return
        if job[0] == "abandon":
            abandoned.add(job[1])
            continue
        job_id, schema, scenario_yaml, sdf, X_WP, plan, physics = job
        # Ids only grow: abandonments of earlier jobs (already answered) are of no more use.
        abandoned.difference_update([i for i in abandoned if i < job_id])
        result = None
        if job_id not in abandoned:
            scenario = scenarios.get(scenario_yaml)
            if scenario is None:
                # Only the latest: a long session's scenarios would pile up.
                scenarios = {scenario_yaml: yaml_load_typed(schema=schema, data=scenario_yaml)}
                scenario = scenarios[scenario_yaml]

            def still_wanted(t, plant, context, job_id=job_id):
                read_waiting()
                if job_id in abandoned:
                    raise _AbandonedError

            try:
                run = dict(record=False, physics=physics, on_sample=still_wanted, stop_when_lost=True)
                r = execute_plan(scenario, sdf, X_WP, plan, **run).result
                # What the verdict needs, not the traces.
                result = dataclasses.replace(r, height_trace=[], html=None)
            except _AbandonedError:
                result = None
            except RuntimeError:
                result = "error"
        abandoned.discard(job_id)
        _write_message(results, (job_id, result))


class _Worker:
    """One verification worker process, started on first use and kept for the next verifications of
    this process (it imports Drake once, about 2 s, while the planner plans), ended at exit. A
    subprocess of its own rather than multiprocessing's: spawning would run the user's main script
    again in the child where it has no __main__ guard."""

    def __init__(self):
        self.process, self.next_id = None, 0

    def start(self) -> None:
        """Starts the process unless it is running."""
        if self.process is None or self.process.poll() is not None:
            self.process = subprocess.Popen(
                [sys.executable, "-c", "from pipeline.verify import _worker_main; _worker_main()"],
                stdin=subprocess.PIPE, stdout=subprocess.PIPE, bufsize=0,
            )  # fmt: skip

    def send(self, message) -> bool:
        try:
            _write_message(self.process.stdin.fileno(), message)
            return True
        except (OSError, ValueError):
            self.stop()
            return False

    def submit(self, *job) -> int | None:
        """Queues a job; returns its id (None when the worker could not take it)."""
        self.start()
        self.next_id += 1
        return self.next_id if self.send((self.next_id, *job)) else None

    def result(self, job_id: int):
        """The job's result (LiftResult, "error" or None); None too when the worker died."""
        while True:
            try:
                got_id, result = _read_message(self.process.stdout.fileno())
            except Exception:
                self.stop()
                return None
            if got_id == job_id:
                return result

    def abandon(self, job_id: int) -> None:
        if self.process is not None:
            self.send(("abandon", job_id))

    def stop(self) -> None:
        if self.process is not None:
            try:
                self.process.stdin.close()
            except OSError:
                pass
            try:
                self.process.wait(timeout=5.0)
            except Exception:
                self.process.kill()
            self.process = None


_WORKERS: list[_Worker] = []


def _workers(n: int) -> list[_Worker]:
    while len(_WORKERS) < n:
        _WORKERS.append(_Worker())
    return _WORKERS[:n]


@atexit.register
def _stop_workers() -> None:
    for w in _WORKERS:
        w.stop()


def verification_workers(config: VerifyConfig) -> int:
    """How many worker processes a verification with `config` uses here: config.workers, at most one
    per physics more than the first, none on a one-core machine."""
    return max(0, min(config.workers, len(config.physics) - 1)) if _cores() > 1 else 0


def _cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _cores_free(busy_load: float) -> bool:
    """Whether the machine has a core to spare: its 1-minute load average below its cores plus
    busy_load (True where the system does not tell)."""
    try:
        return os.getloadavg()[0] < _cores() + busy_load
    except (AttributeError, OSError):
        return True


def start_workers(config: VerifyConfig) -> None:
    """Starts the verification's worker processes now (they import Drake while the planner plans),
    where `config` uses any."""
    n = verification_workers(config)
    if n > 0 and config.candidates > 0:
        for w in _workers(n):
            w.start()


class Verifier:
    """The perceived object as a simulation model, and the judge's rule applied to a plan on it."""

    def __init__(
        self, scenario, grid, p_WO: np.ndarray, partial: bool, rng: np.random.Generator, mass_kg: float | None = None,
        n_WO: np.ndarray | None = None,
    ):  # fmt: skip
        """mass_kg: the object's nominal mass, as the robot is told it (None: from the cloud's volume);
        n_WO: the cloud's outward normals (m, 3), for parts that follow a curved wall (perceived_object)."""
        cfg = scenario.planning.verify
        self._tmp = tempfile.TemporaryDirectory(prefix="grasp-transfer-verify-")
        self.sdf = perceived_object(grid, p_WO, partial, cfg, Path(self._tmp.name), rng, mass_kg, n_WO)
        judge = scenario.evaluation
        self.scenario, self.lift = scenario, None
        if cfg.lift_m is not None:
            # Lifted lift_m, it must end as large a fraction of that high as the judge's rule asks.
            height = cfg.lift_m * judge.success_height_m / scenario.motion.lift_m
            evaluation = dataclasses.replace(judge, success_height_m=height)
            self.scenario = dataclasses.replace(scenario, evaluation=evaluation)
            self.lift = (cfg.lift_m / scenario.motion.lift_m, cfg.lift_s)
        self.physics = [Physics(object_friction=mu, mass_scale=m) for mu, m in cfg.physics]
        # Where the perceived object stands in each physics (its SDF's frame is the world's): offset
        # by the localisation error one way, then the other (an offset and its inverse), counted from
        # the last physics (VerifyConfig.pose_noise).
        centre = 0.5 * (p_WO.min(axis=0) + p_WO.max(axis=0))
        X_off = pose_offset(rng, *cfg.pose_noise, centre)
        last = len(self.physics) - 1
        self.X_WP = [X_off if (last - k) % 2 == 0 else np.linalg.inv(X_off) for k in range(len(self.physics))]
        self.hold_s = cfg.hold_s
        self.self_contact = cfg.self_contact
        self.workers = verification_workers(cfg)
        self.busy_load = cfg.busy_load
        self._yaml = yaml_dump_typed(self.scenario) if self.workers else None
        # The last scored plan's largest approach force (N) on the perceived object over the physics
        # simulated (pipeline.simulate.LiftResult.approach_force_n), for the record; None: none.
        self.approach_force_n = None

    def score(self, plan) -> float:
        """How far the JointPlan gets with the perceived object, in [0, len(physics)]: the physics it
        holds in, in turn (the object in each at its offset X_WP), plus the fraction of the success
        height the object reached in the first one it fails in (0 when nothing solid was perceived or
        the simulation fails on a model made from a cloud). It holds when the score is len(physics).
        With workers, the physics after the first are simulated in them while this process
        simulates the first, and abandoned after a failure; the score is the same."""
        self.approach_force_n = None
        if self.sdf is None:
            return 0.0
        short = from_pregrasp(plan, self.hold_s, lift=self.lift)
        height = self.scenario.evaluation.success_height_m
        # Physics k > 0 go to worker k - 1, each job by its id, while a core is free for them.
        pending = {}
        workers = _workers(self.workers) if self.workers and _cores_free(self.busy_load) else []
        for k, worker in enumerate(workers, start=1):
            job_id = worker.submit(type(self.scenario), self._yaml, self.sdf, self.X_WP[k], short, self.physics[k])
            if job_id is not None:
                pending[k] = (worker, job_id)
        try:
            held = 0.0
            for k, (physics, X_WP) in enumerate(zip(self.physics, self.X_WP, strict=True)):
                r = self._result(pending.pop(k, None), short, physics, X_WP)
                if r is None:
                    return held
                self.approach_force_n = max(self.approach_force_n or 0.0, r.approach_force_n)
                if not r.success or (self.self_contact and slid_off(r, self.scenario.evaluation.grip_force_n)):
                    # Below 1: a partial lift never counts as holding in this physics.
                    return held + 0.99 * float(np.clip(r.lift_m / height, 0.0, 1.0))
                held += 1.0
            return held
        finally:
            # The verdicts still running are not wanted any more.
            for worker, job_id in pending.values():
                worker.abandon(job_id)

    def _result(self, job, plan, physics, X_WP):
        """The LiftResult of one physics (from its worker's job, else simulated here), None when
        the simulation failed."""
        if job is not None:
            worker, job_id = job
            r = worker.result(job_id)
            if r is not None:
                return None if isinstance(r, str) else r
            # The worker died (or abandoned it, which it is never asked to for a job waited on):
            # simulated here.
        try:
            return execute_plan(
                self.scenario, self.sdf, X_WP, plan, record=False, physics=physics, stop_when_lost=True
            ).result
        except RuntimeError:
            return None

    def close(self):
        self._tmp.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
