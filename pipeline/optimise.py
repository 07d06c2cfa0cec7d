"""Grasp optimisation (Sec. IV-B, Eq. 19): maximise log C(h_j) + sum_i log Q_i(k_i(h_w, h_j)).

All candidates advance together as one batch: forward kinematics, query-density scores and
penalties are computed for every candidate at once, and there is no Python loop per candidate.

Initialisation as the paper's: a random link with a query density, its pose drawn from that
density, a hand configuration drawn from C, and forward kinematics back to the wrist. Then simulated
annealing in a shrinking neighbourhood of each candidate's current best: temperature T from 1 to
0.1, steps of the wrist N(0, step_p T) in position and vMF(kappa_step / T^2) in rotation, joints
N(0, sigma_h T); a worse move is accepted with probability exp(delta / (accept_scale T)).

Each link's log density has a floor, so a link far from every kernel costs a fixed penalty instead
of minus infinity; object points inside a link are penalised, and links below the table top much
more: no candidate returned has a link below it, closed or opened to the pre-shape it arrives with
(arrival_openings chooses, per candidate, how open the hand can arrive).
"""

import dataclasses

import numba
import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation

from pipeline import _compiled


@dataclasses.dataclass
class OptimiseConfig:
    # Candidates annealed to the end (the paper's 1000 restarts).
    candidates: int = 1000
    # Initial samples drawn before the best `candidates` of them are annealed (the framework draws
    # 10,000 to 50,000; fewer leave the best basins unvisited).
    initial_samples: int = 20000
    # Annealing steps.
    steps: int = 200
    # The authors' framework's pruning (golem-algorithm-notes.md, "Pruning": the best 10% annealed
    # for the first 10% of the steps, the best 10% of those for the rest): [[fraction of the steps,
    # fraction of the candidates]] pairs, each keeping that fraction of all the candidates, the best
    # by their best score so far, annealing from that step on. The others stop where they are, at
    # their best, and are returned with the rest (the refinement may still walk down to them).
    # Empty (the default): every candidate anneals every step. Measured with [[0.1, 0.5], [0.5,
    # 0.25]] (README, Measured here): the optimisation 1.6x faster, experiment 1 novel 44/63
    # against 46/63 without (4 trials lost, 2 gained; 47 against 48 verified), training 29/30 both;
    # the best scores of hard pairs lower (a power grasp on a herring tin lying flat).
    prune: list[list[float]] = dataclasses.field(default_factory=list)
    # Temperature schedule, linear from t_start to t_end. The candidates start at the best of many
    # samples, so the schedule starts cool: from 1.0 they wander out of their basins (measured on
    # self-transfer: 16-28 mm from the demonstration instead of 7-10 mm).
    t_start: float = 0.3
    t_end: float = 0.1
    # Wrist step at temperature 1: position (m) and rotation concentration.
    step_p: float = 0.004
    kappa_step: float = 2000.0
    # Joint step at temperature 1, radians.
    step_joints: float = 0.03
    # Acceptance scale of worse moves (log-likelihood units).
    accept_scale: float = 0.5
    # Floor of each link's log density (a link far from every kernel costs this).
    log_floor: float = -20.0
    # Penetration penalty per metre of depth into the object, summed over probes (log-likelihood units).
    penetration_weight: float = 2000.0
    # Penalty per metre of depth below the table top, summed over probes at the links' full size: a
    # millimetre costs as much as a link far from every kernel, so the search leaves the table;
    # candidates left below it are not returned at all.
    table_weight: float = 20000.0
    # The fractions of the demonstrated opening h_t - h_g the hand may arrive with, in order of
    # preference: each candidate gets the first that keeps every link above the table and clear of
    # the object at the pre-grasp and at the grasp. The demonstrated opening first; wider ones for a
    # thin object between the fingers (a 3 cm tube leaves a millimetre at the demonstrated one, less
    # than the localisation error); narrower ones under a low object, down to 0 (the hand arrives at
    # its contact configuration).
    arrival_openings: list[float] = dataclasses.field(
        default_factory=lambda: [1.0, 1.5, 2.0, 0.75, 0.5, 0.25, 0.15, 0.1, 0.05, 0.0]
    )
    # The closing fingers sweep from the arrival opening to the contact configuration along a line in
    # joint space; a fingertip's arc can dip below both ends (measured: a DLR Hand II index, arriving
    # at 1.5 of the opening for a low pinch, touched the table halfway and stopped there, 0 N on the
    # tube). The hand at these fractions of each opening stays above the table too.
    closing_sweep: list[float] = dataclasses.field(default_factory=lambda: [0.25, 0.5, 0.75])
    # Depth (m) two fingers may press into each other, as refine.grasp_penetration lets them: a
    # candidate whose fingers are in each other deeper at its contact configuration (which the
    # closing passes through) is not returned, and it arrives only as open as keeps them apart.
    # Measured on the Allegro's power grasp of the sugar box: 260 of 892 annealed candidates, and 8
    # of the 10 best clusters, had the thumb in the index at their arrival opening; the refinement
    # spent its candidates on them and found none feasible. (The DLR hands' never are.)
    finger_tolerance: float = 0.003
    # Depth (m) a probe may press into the object for free: a demonstrated grip presses its fingers in
    # by about this much (point contact), and the probes approximate the links' shapes to a
    # millimetre or so. (The table has no such tolerance.)
    penetration_tolerance: float = 0.001
    # Height of the table top in world, metres.
    table_z: float = 0.0
    # Points of the features that the object's signed distance (the penetration check, the predicted
    # contacts and the verification's perceived model) is computed from, drawn at random; 0: every
    # point of the cloud the planner saw. A cloud too sparse for a thin wall misplaces its surface:
    # on tea cup 2 (a 3 mm wall; 15,000 points, 9,800 features) the nodes above the wall lie behind
    # the inner wall's tangent planes, and the perceived rim stood 8.5 mm above the cup's from 3000
    # features, 3.5 mm from all of them, 1 mm from the whole cloud (README, Measured here). From the
    # whole cloud the grid and the scorer's tables take 0.16-0.23 s a plan (0.51-0.82 s by scipy's
    # k-d tree; _compiled.grid_nearest).
    collision_points: int = 0
    # Penetration of the hand at the pre-grasp (the wrist moved back along the demonstrated
    # approach, the hand opened by h_t - h_g) counts this many times the grasp's, so that the
    # search prefers grasps the hand can come to (the framework checks its approach path too).
    # Off by default: measured on experiment 1 it did not raise the novel-object rate (8/45 on,
    # 9/45 off), and it moved the handle self-transfer off the demonstration (23 mm instead of 17).
    # (The table at the pre-grasp is arrival_openings' business.)
    approach_weight: float = 0.0
    # Depth (m) the open hand may graze the object by at the pre-grasp, as refine.approach_penetration.
    approach_tolerance: float = 0.002
    # Penalty per metre the wrist centre lies outside the arm's reach (pipeline.scene.ArmReach), the
    # shell narrowed by reach_margin (m) at both sides, for the approach's and the lift's room; above
    # 0 the initial samples are drawn inside it too. Off by default, as measured: without it 77-79% of
    # the annealed candidates of two novel trials of experiment 1 were out of the LWR's reach, and at
    # 2000 the refinement's unreachable rejections over experiment 1 fell 162 -> 34 and trials with
    # no feasible candidate 5 -> 2, but the lifts did not rise (novel 45/63 both, training 30 -> 29 of
    # 30, bench-batch 15 -> 14 of 24), a plan took 0.1-0.6 s longer (the draw's rounds), and the
    # glass rim's self-transfer landed 10.6 mm off at one of 8 seeds (at most 5.5 mm off without).
    reach_weight: float = 0.0
    reach_margin: float = 0.02

    def with_candidates(self, n: int) -> "OptimiseConfig":
        """A copy that anneals n candidates, drawing as many more initial samples as n is more than
        `candidates` (never fewer than now: fewer would leave the best basins unvisited)."""
        samples = max(self.initial_samples, self.initial_samples * n // self.candidates)
        return dataclasses.replace(self, candidates=n, initial_samples=samples)


# The radius of a probe that counts against the table only (a box's corner): never in the object.
TABLE_ONLY = -1.0


class LinkProbes:
    """Spheres inside each link (link frame), for fast penetration checks against a point cloud.

    centres: list of (k_i, 3) arrays, radii: list of (k_i,) arrays; from the link surfaces' shapes. A
    radius of TABLE_ONLY marks a point (a box's corner) that counts against the table alone.
    """

    def __init__(self, surfaces, spacing: float = 0.01):
        self.centres, self.radii = [], []
        for shapes in surfaces.shapes:
            c, r = [], []
            for s in shapes:
                X = s.X_LG
                if s.kind in ("capsule", "cylinder"):
                    radius, h = s.params
                    n = max(2, int(np.ceil(2 * h / spacing)) + 1)
                    z = np.linspace(-h, h, n)
                    pts = np.stack([np.zeros(n), np.zeros(n), z], 1)
                    c.append(pts @ X[:3, :3].T + X[:3, 3])
                    r.append(np.full(n, radius))
                elif s.kind == "sphere":
                    c.append(X[None, :3, 3])
                    r.append(np.array([s.params[0]]))
                elif s.kind == "box":
                    e = np.asarray(s.params)
                    thin = int(np.argmin(e))
                    others = [k for k in range(3) if k != thin]
                    g = [
                        np.linspace(-e[k] + e[thin], e[k] - e[thin], max(1, int(np.ceil(2 * e[k] / spacing))))
                        for k in others
                    ]
                    a, b = np.meshgrid(*g, indexing="ij")
                    pts = np.zeros((a.size, 3))
                    pts[:, others[0]], pts[:, others[1]] = a.ravel(), b.ravel()
                    c.append(pts @ X[:3, :3].T + X[:3, 3])
                    # (These leave a box's edges uncovered by up to e[thin]. Small spheres along
                    # the edges were tried: experiment 1 on the DLR-HIT II fell from 17 to 12 of
                    # 63 transfers, same seeds, so the mid-plane spheres alone stay.)
                    r.append(np.full(a.size, e[thin]))
                    # Against the table a box's lowest point is one of its corners: those count for
                    # the table alone (zero radius there; against the object, never).
                    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * e
                    c.append(corners @ X[:3, :3].T + X[:3, 3])
                    r.append(np.full(8, TABLE_ONLY))
            self.centres.append(np.concatenate(c) if c else np.zeros((0, 3)))
            self.radii.append(np.concatenate(r) if r else np.zeros(0))


@dataclasses.dataclass
class Problem:
    """What the optimiser needs: query densities per link, the hand model, kinematics, the object."""

    kin: object  # HandKinematics
    hand_model: object  # HandConfigurationModel
    query: dict  # link name -> PoseDensity (world)
    probes: LinkProbes  # in the order of kin.hand.links
    p_WO: np.ndarray  # (m, 3) object points for collision
    n_WO: np.ndarray  # (m, 3) their outward normals
    config: OptimiseConfig
    # The demonstrated approach: the pre-grasp wrist in the grasp's wrist frame X_HgHt (4, 4) and
    # the hand's opening h_t - h_g (n_actuated,); None for no approach term.
    approach: tuple | None = None
    # The signed distance of p_WO when already computed (a library's plans on one cloud share it);
    # None builds it.
    grid: object = None
    # Where the arm can put the wrist (pipeline.scene.ArmReach: outside(X_WH, margin) -> (n,) m);
    # None: anywhere.
    reach: object = None

    def __post_init__(self):
        self.links = [name for name in self.kin.hand.links if name in self.query]
        self.link_index = [self.kin.hand.links.index(n) for n in self.links]
        self.p_WO = np.ascontiguousarray(self.p_WO, float)
        self.n_WO = np.ascontiguousarray(self.n_WO, float)
        self.scorer = CompiledScorer(self)


@dataclasses.dataclass
class SignedDistanceGrid:
    """An object's signed distance (m, positive outside) from its cloud, on a voxel grid: values
    (prod(dims),) at origin + h * (i, j, k), flattened with k fastest."""

    origin: np.ndarray
    h: float
    dims: np.ndarray
    values: np.ndarray
    # How far from the cloud the distances are exact (m); beyond it they read +-reach.
    reach: float = np.inf

    @classmethod
    def from_cloud(cls, p_WO: np.ndarray, n_WO: np.ndarray, reach: float, h: float) -> "SignedDistanceGrid":
        """The signed distance of a cloud (m, 3) with outward normals: the distance to the nearest
        point, negative where it lies behind that point's tangent plane, computed within `reach` of
        the cloud; nodes beyond it read +reach if connected to the grid's border without crossing the
        band near the cloud (outside), -reach otherwise (the depths of a solid)."""
        lo = p_WO.min(axis=0) - reach
        dims = np.ceil((p_WO.max(axis=0) + reach - lo) / h).astype(np.int64) + 1
        p_WO = np.ascontiguousarray(p_WO, float)
        # Distances only within the reach.
        dist, nearest = _compiled.grid_nearest(p_WO, lo, float(h), dims, float(reach))
        near = np.isfinite(dist)
        (idx,) = np.nonzero(near)
        ijk = np.stack([idx // (dims[1] * dims[2]), (idx // dims[2]) % dims[1], idx % dims[2]], axis=1)
        k = nearest[idx]
        along = np.einsum("ij,ij->i", lo + h * ijk - p_WO[k], n_WO[k])
        # The distance to the nearest point, inside where that point's normal faces away. A point off
        # to the side of its nearest point's tangent plane (|along| well below the distance) lies
        # beyond a convex edge, such as a glass's rim seen from above: outside, whatever the sign.
        value = dist.copy()
        value[idx] = np.where(along < -0.5 * dist[idx], -dist[idx], dist[idx])
        far = ~near.reshape(dims)
        labels, _ = ndimage.label(far)
        border = np.unique(np.concatenate([
            labels[[0, -1]].ravel(), labels[:, [0, -1]].ravel(), labels[:, :, [0, -1]].ravel()
        ]))  # fmt: skip
        outside = np.isin(labels, border[border > 0]).ravel()
        value[~near] = np.where(outside[~near], reach, -reach)
        return cls(lo, float(h), dims, value, float(reach))

    def block_minima(self, block: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """(minima (prod(coarse dims),), coarse dims (3,)): for each block of block^3 voxels (node
        indices block*c .. block*c + block per axis, the block's cells' corners), the least value
        of its nodes. Every point whose cell lies in a block reads at least that block's minimum
        (the trilinear value is a convex combination of its cell's corners), so a probe whose block
        minimum is at least its radius cannot penetrate and needs no lookup."""
        d = self.dims
        cells = np.maximum(d - 1, 1)
        coarse = -(-cells // block)
        pad = coarse * block + 1
        v = np.full(tuple(pad), np.inf)
        v[: d[0], : d[1], : d[2]] = self.values.reshape(d)
        # The minimum over each block's (block + 1)^3 nodes, one axis at a time.
        for axis in range(3):
            n = coarse[axis]
            starts = [np.take(v, np.arange(n) * block + j, axis=axis) for j in range(block + 1)]
            v = np.minimum.reduce(starts)
        return np.ascontiguousarray(v.ravel()), coarse.astype(np.int64)

    def inside_centres(self) -> np.ndarray:
        """(k, 3) the centres of the voxels inside the surface."""
        idx = np.nonzero(self.values < 0)[0]
        d = self.dims
        ijk = np.stack([idx // (d[1] * d[2]), (idx // d[2]) % d[1], idx % d[2]], axis=1)
        return self.origin + self.h * ijk

    def __call__(self, p: np.ndarray) -> np.ndarray:
        """Trilinear signed distance at points p (..., 3); +inf outside the grid. The vectorised twin
        of pipeline._compiled._sdf_at."""
        shape = p.shape[:-1]
        p = p.reshape(-1, 3)
        f = (p - self.origin) / self.h
        i = np.floor(f).astype(np.int64)
        inside = np.all((i >= 0) & (i < self.dims - 1), axis=1)
        out = np.full(len(p), np.inf)
        if inside.any():
            i, t = i[inside], f[inside] - i[inside]
            ny, nz = self.dims[1], self.dims[2]
            base = (i[:, 0] * ny + i[:, 1]) * nz + i[:, 2]
            acc = np.zeros(len(base))
            for dx in (0, 1):
                wx = t[:, 0] if dx else 1 - t[:, 0]
                for dy in (0, 1):
                    wy = t[:, 1] if dy else 1 - t[:, 1]
                    for dz in (0, 1):
                        wz = t[:, 2] if dz else 1 - t[:, 2]
                        acc += wx * wy * wz * self.values[base + dx * ny * nz + dy * nz + dz]
            out[inside] = acc
        return out.reshape(shape)


class CompiledScorer:
    """The tables the fused compiled score (pipeline._compiled.score_batch) reads, packed once per problem.

    Kinematics from HandKinematics' steps; every link's query-density kernels sorted into a grid of
    columns (_compiled.PackedDensities) so that a pose visits only the cells its cut-off reaches;
    the probes in runs of one link each, with the runs' bounding spheres; the object's signed
    distance (m, positive outside; from its cloud and outward normals: the distance to the nearest
    point, negative where it lies behind that point's tangent plane) on a voxel grid of
    sdf_spacing, reaching a probe radius and two voxels beyond the cloud (the problem's own grid
    when it has one that reaches as far).
    """

    def __init__(self, problem: "Problem", sdf_spacing: float = 0.0025):
        kin = problem.kin
        self.parent, self.column, self.A = kin.tables
        self.link_body = np.asarray(kin.link_indices[problem.link_index], np.int64)
        self.densities = _compiled.PackedDensities([problem.query[n] for n in problem.links])
        # Probes of every link, in body frames, in runs of one link each with their bounding spheres.
        bodies = kin.link_indices
        c, r, b, start, spheres = [], [], [], [0], []
        for i, (pc, pr) in enumerate(zip(problem.probes.centres, problem.probes.radii, strict=True)):
            if len(pc) == 0:
                continue
            c.append(pc)
            r.append(pr)
            b.append(bodies[i])
            start.append(start[-1] + len(pc))
            centre = 0.5 * (pc.min(axis=0) + pc.max(axis=0))
            spheres.append([*centre, np.linalg.norm(pc - centre, axis=1).max() + 1e-9])
        self.probe_c = np.ascontiguousarray(np.concatenate(c))
        self.run_body, self.run_start = np.array(b, np.int64), np.array(start, np.int64)
        self.run_sphere = np.array(spheres).reshape(-1, 4)
        r = np.concatenate(r)
        table_only = r == TABLE_ONLY
        # Finger against finger: the pairs of runs on different fingers (the palm on none), with
        # bounding spheres that hold their probes whole.
        finger_of = {link: f.name for f in kin.hand.fingers for link in f.links}
        run_finger = [finger_of.get(kin.hand.links[i]) for i, pc in enumerate(problem.probes.centres) if len(pc)]
        self.self_r = np.where(table_only, -1.0, r)
        self.self_sphere = self.run_sphere.copy()
        for k in range(len(run_finger)):
            lo, hi = start[k], start[k + 1]
            reach = np.linalg.norm(self.probe_c[lo:hi] - self.run_sphere[k, :3], axis=1)
            self.self_sphere[k, 3] = (reach + np.maximum(self.self_r[lo:hi], 0.0)).max()
        pairs = [
            (a, b)
            for a in range(len(run_finger))
            for b in range(a + 1, len(run_finger))
            if run_finger[a] is not None and run_finger[b] is not None and run_finger[a] != run_finger[b]
        ]
        self.pair_a = np.array([a for a, _ in pairs], np.int64)
        self.pair_b = np.array([b for _, b in pairs], np.int64)
        self.probe_r_table = np.where(table_only, 0.0, r)
        # A table-only probe never reaches into the object (a radius far below any distance).
        self.probe_r = np.where(table_only, -1.0, np.maximum(r - problem.config.penetration_tolerance, 0.0))
        # At the pre-grasp the hand may graze the object as much as the refinement lets it.
        self.probe_r_approach = np.where(table_only, -1.0, np.maximum(r - problem.config.approach_tolerance, 0.0))
        # The object's signed distance on a voxel grid, reaching a probe radius and two voxels beyond
        # the cloud.
        reach = float(self.probe_r.max(initial=0.0)) + 2 * sdf_spacing
        given = problem.grid
        if given is not None and given.h == sdf_spacing and given.reach >= reach:
            self.grid = given
        else:
            self.grid = SignedDistanceGrid.from_cloud(problem.p_WO, problem.n_WO, reach, sdf_spacing)
        self.s_origin, self.s_h, self.s_dims, self.s_val = (
            self.grid.origin,
            self.grid.h,
            self.grid.dims,
            self.grid.values,
        )
        # Most probes lie well clear of the object: their block's least value rules them out with
        # one read from a small table instead of eight from the field.
        self.block = 4
        self.b_val, self.b_dims = self.grid.block_minima(self.block)

    def finger_overlap(self, angles: np.ndarray) -> np.ndarray:
        """Returns (n,) m the deepest overlap of two fingers' probe spheres with every driven joint
        angles (n, F) (-inf where no two fingers come near): the fingers press at least that much
        into each other."""
        if len(self.pair_a) == 0:
            return np.full(len(angles), -np.inf)
        return _compiled.finger_overlap(
            np.ascontiguousarray(angles), self.parent, self.column, self.A, self.probe_c, self.self_r,
            self.run_body, self.run_start, self.self_sphere, self.pair_a, self.pair_b,
        )  # fmt: skip

    def signed_distance(self, p: np.ndarray) -> np.ndarray:
        """Returns the interpolated signed distance (n,) at points p (n, 3); +inf outside the grid."""
        return np.array([_compiled._sdf_at(x, y, z, self.s_origin, self.s_h, self.s_dims, self.s_val) for x, y, z in p])

    def __call__(
        self, X_WH: np.ndarray, angles: np.ndarray, table_z: float, densities: bool = True, table_only: bool = False
    ):
        """Returns (per-link log densities (n, L'), penetration depth into the object (n,) m, depth below
        the table top (n,) m) at X_WH (n, 4, 4) with every driven joint angles (n, F); densities False:
        the penetrations alone (per-link is (n, 0)), with the approach's tolerance; table_only: the
        object's depth is 0."""
        # An empty voxel field reads +inf (outside) everywhere: no object.
        sdf = (self.s_origin, self.s_h, np.zeros(3, np.int64), self.s_val[:0]) if table_only else (
            self.s_origin, self.s_h, self.s_dims, self.s_val)  # fmt: skip
        sdf = (*sdf, self.b_val, self.b_dims, self.block)
        return _compiled.score_batch(
            np.ascontiguousarray(X_WH), np.ascontiguousarray(angles), self.parent, self.column, self.A,
            self.link_body if densities else self.link_body[:0], *self.densities.tables,
            self.probe_c, self.probe_r if densities else self.probe_r_approach, self.run_body, self.run_start,
            self.run_sphere,
            *sdf,
            float(table_z), self.probe_r_table, numba.get_num_threads(),
        )  # fmt: skip


def score(problem: Problem, X_WH: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns (total (n,), per-link log densities (n, L')) of candidates X_WH (n, 4, 4), q (n, D).

    total = log C(q) + sum of floored link log densities - penetration_weight * depth into the object
    - table_weight * depth below the table (one fused compiled pass over the candidates)
    - reach_weight * the wrist centre's distance outside the arm's reach.
    """
    cfg = problem.config
    per_link, depth, below = problem.scorer(X_WH, problem.kin.full_joints(q), cfg.table_z)
    per_link = np.maximum(per_link, cfg.log_floor)
    total = problem.hand_model.score_samples(q) + per_link.sum(axis=1)
    if problem.approach is not None and cfg.approach_weight > 0:
        X_gt, opening = problem.approach
        q_open = problem.kin.clamp(q + opening)
        _, depth_pre, _ = problem.scorer(X_WH @ X_gt, problem.kin.full_joints(q_open), cfg.table_z, densities=False)
        depth = depth + cfg.approach_weight * depth_pre
    total = total - cfg.penetration_weight * depth - cfg.table_weight * below
    if problem.reach is not None and cfg.reach_weight > 0:
        total = total - cfg.reach_weight * problem.reach.outside(X_WH, cfg.reach_margin)
    return total, per_link


def table_depth(problem: Problem, X_WH: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Returns (n,) the links' summed depth (m) below the table top at X_WH (n, 4, 4), q (n, D)."""
    return problem.scorer(X_WH, problem.kin.full_joints(q), problem.config.table_z, densities=False, table_only=True)[2]


def arrival_openings(problem: Problem, X_WH: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns (opening (n,), clear (n,) bool) of candidates X_WH (n, 4, 4), q (n, D): the first of
    config.arrival_openings with which each candidate's hand, opened by that fraction of the
    demonstrated h_t - h_g, keeps every link above the table and out of the object (beyond the
    approach's tolerance) at the pre-grasp and at the grasp wrist pose, and above the table all along
    its closing sweep (config.closing_sweep) at the grasp. Where no opening is clear of the object,
    the first clear of the table and `clear` False; NaN where even the contact configuration q is
    below the table or has two fingers in each other (config.finger_tolerance), and an opening with
    fingers in each other is never chosen."""
    cfg = problem.config
    n = len(q)
    out, clear = np.full(n, np.nan), np.zeros(n, bool)
    above = table_depth(problem, X_WH, q) <= 0.0
    above &= problem.scorer.finger_overlap(problem.kin.full_joints(q)) <= cfg.finger_tolerance
    if problem.approach is None:
        out[above] = 0.0
        return out, above.copy()
    X_gt, opening = problem.approach
    X_pre = X_WH @ X_gt
    for o in cfg.arrival_openings:
        todo = above & ~clear
        if not todo.any():
            break
        idx = np.nonzero(todo)[0]
        full = problem.kin.full_joints(problem.kin.clamp(q[idx] + o * opening))
        ok = problem.scorer.finger_overlap(full) <= cfg.finger_tolerance
        swept = np.ones(len(idx), bool)
        for f in cfg.closing_sweep if o > 0.0 else ():
            mid = problem.kin.full_joints(problem.kin.clamp(q[idx] + f * o * opening))
            swept &= problem.scorer(X_WH[idx], mid, cfg.table_z, densities=False)[2] <= 0.0
        for X in (X_WH[idx], X_pre[idx]):
            _, into, below = problem.scorer(X, full, cfg.table_z, densities=False)
            off_table = (below <= 0.0) & swept
            first = np.isnan(out[idx]) & off_table & ok
            out[idx[first]] = o
            ok &= off_table & (into <= 0.0)
        clear[idx[ok]] = True
        out[idx[ok]] = o
    return out, clear


def penetration(problem: Problem, X_WL: np.ndarray) -> np.ndarray:
    """Returns ((n,) summed penetration depth (m), beyond the tolerance, of the links' probe spheres into
    the object, (n,) their summed depth below the table top at full size), for link poses X_WL (n, L,
    4, 4) in the order of the hand's links. The reference (a loop over links, numpy) for the fused
    compiled score."""
    cfg = problem.config
    depth, table = np.zeros(len(X_WL)), np.zeros(len(X_WL))
    for i, (c, r) in enumerate(zip(problem.probes.centres, problem.probes.radii, strict=True)):
        if len(c) == 0:
            continue
        X = X_WL[:, i]
        p = np.einsum("nij,kj->nki", X[:, :3, :3], c) + X[:, None, :3, 3]  # (n, k, 3)
        sd = problem.scorer.signed_distance(p.reshape(-1, 3)).reshape(p.shape[:2])
        only = r == TABLE_ONLY
        r_obj = np.where(only, -1.0, np.maximum(r - cfg.penetration_tolerance, 0.0))
        depth += np.clip(r_obj - sd, 0.0, None).sum(axis=1)
        table += np.clip(cfg.table_z - (p[..., 2] - np.where(only, 0.0, r)), 0.0, None).sum(axis=1)
    return depth, table


def _wrist_from_link(kin, link_index: np.ndarray, X_WL: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Returns X_WH (n, 4, 4) that puts link link_index[i] at X_WL[i] with joints q[i]."""
    X_HL = kin.link_each(np.tile(np.eye(4), (len(q), 1, 1)), q, link_index)
    return X_WL @ np.linalg.inv(X_HL)


def initialise(problem: Problem, n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Returns (X_WH (n, 4, 4), q (n, D)) by the paper's steps 1-4."""
    kin = problem.kin
    which = rng.integers(0, len(problem.links), n)
    X_WL = np.tile(np.eye(4), (n, 1, 1))
    for k, name in enumerate(problem.links):
        sel = which == k
        if sel.any():
            p, quat, _ = problem.query[name].sample(int(sel.sum()), rng)
            X_WL[sel, :3, :3] = Rotation.from_quat(quat).as_matrix()
            X_WL[sel, :3, 3] = p
    q = kin.clamp(problem.hand_model.sample(n, rng))
    link_index = np.asarray(problem.link_index)[which]
    return _wrist_from_link(kin, link_index, X_WL, q), q


def _initialise_in_reach(problem: Problem, n: int, rng: np.random.Generator, rounds: int = 8):
    """initialise's (X_WH (n, 4, 4), q (n, D)), every wrist inside the arm's reach (the shell narrowed
    by reach_margin) where `rounds` draws of n find that many; the rest the least outside of the
    others. The annealing's steps (millimetres) cannot carry a candidate back into reach from a
    start 10 cm out, and the score's penalty alone leaves the best n of the initial samples out of
    reach where the object's poses are symmetric (a tube, a can: as many far-side grasps)."""
    X, q = initialise(problem, n, rng)
    reach, margin = problem.reach, problem.config.reach_margin
    if reach is None or problem.config.reach_weight <= 0:
        return X, q
    out = reach.outside(X, margin)
    inside_X, inside_q = [X[out == 0]], [q[out == 0]]
    count = len(inside_q[0])
    for _ in range(rounds - 1):
        if count >= n:
            break
        X_k, q_k = initialise(problem, n, rng)
        ok = reach.outside(X_k, margin) == 0
        inside_X.append(X_k[ok])
        inside_q.append(q_k[ok])
        count += int(ok.sum())
    X_in, q_in = np.concatenate(inside_X)[:n], np.concatenate(inside_q)[:n]
    if len(q_in) < n:
        rest = np.argsort(out)[np.sort(out) > 0][: n - len(q_in)]
        X_in, q_in = np.concatenate([X_in, X[rest]]), np.concatenate([q_in, q[rest]])
    return X_in, q_in


def perturb(X_WH, q, T, cfg, kin, rng):
    """Returns (X_WH (n, 4, 4), q (n, D)): one annealing proposal for each of n candidates at
    temperature T, the wrist moved by a normal step of cfg.step_p * T (m) and turned by a vMF draw of
    concentration cfg.kappa_step / T^2 (in the world frame), the joints stepped by cfg.step_joints * T
    (rad) and clamped to their limits (kin: HandKinematics). One compiled pass
    (_compiled.perturb_batch)."""
    return _compiled.perturb_batch(
        np.ascontiguousarray(X_WH, float), np.ascontiguousarray(q, float), cfg.step_p * T, cfg.kappa_step / T**2,
        cfg.step_joints * T, np.asarray(kin.lower, float), np.asarray(kin.upper, float), rng,
    )  # fmt: skip


def anneal(problem: Problem, X_WH, q, rng, steps=None, progress=None):
    """Anneals every candidate together; returns (X_WH, q, score, per-link) of each one's best.
    At each of config.prune's steps only the best (by their best score so far) anneal on.
    progress: called as progress("annealing", step, steps) after each step."""
    cfg = problem.config
    steps = cfg.steps if steps is None else steps
    n = len(q)
    cuts = {int(round(f * steps)): max(1, int(round(keep * n))) for f, keep in cfg.prune}
    cur_X, cur_q = X_WH, q
    cur_s, cur_l = score(problem, cur_X, cur_q)
    best_X, best_q, best_s, best_l = cur_X.copy(), cur_q.copy(), cur_s.copy(), cur_l.copy()
    # The candidates still annealing (indices into the best_ arrays); cur_ hold only theirs.
    active = np.arange(n)
    for k in range(steps):
        if cuts.get(k, n) < len(active):
            top = np.argsort(-best_s[active], kind="stable")[: cuts[k]]
            active = active[top]
            cur_X, cur_q, cur_s, cur_l = cur_X[top], cur_q[top], cur_s[top], cur_l[top]
        T = cfg.t_start + (cfg.t_end - cfg.t_start) * k / max(steps - 1, 1)
        new_X, new_q = perturb(cur_X, cur_q, T, cfg, problem.kin, rng)
        new_s, new_l = score(problem, new_X, new_q)
        gain = np.minimum(new_s - cur_s, 0.0)  # better moves are always taken
        accept = (new_s >= cur_s) | (rng.random(len(new_s)) < np.exp(gain / (cfg.accept_scale * T)))
        cur_X = np.where(accept[:, None, None], new_X, cur_X)
        cur_q = np.where(accept[:, None], new_q, cur_q)
        cur_s = np.where(accept, new_s, cur_s)
        cur_l = np.where(accept[:, None], new_l, cur_l)
        better = cur_s > best_s[active]
        at = active[better]
        best_X[at], best_q[at], best_s[at], best_l[at] = cur_X[better], cur_q[better], cur_s[better], cur_l[better]
        if progress is not None:
            progress("annealing", k + 1, steps)
    return best_X, best_q, best_s, best_l


def optimise(problem: Problem, rng: np.random.Generator, progress=None):
    """Returns (X_WH (c, 4, 4), q (c, D), score (c,), per-link (c, L')) of the annealed candidates,
    best first: initial samples drawn, the best `candidates` kept and annealed."""
    cfg = problem.config
    X, q = _initialise_in_reach(problem, cfg.initial_samples, rng)
    s, _ = score(problem, X, q)
    keep = np.argsort(-s)[: cfg.candidates]
    X, q, s, per_link = anneal(problem, X[keep], q[keep], rng, progress=progress)
    order = np.argsort(-s)
    return X[order], q[order], s[order], per_link[order]


def cluster(X_WH: np.ndarray, q: np.ndarray, scores: np.ndarray, pos_tol=0.02, angle_tol_deg=20.0, joint_tol=0.3):
    """Returns a list of clusters (dicts with 'members' and 'representative' indices), best first.

    Greedy over the candidates sorted by score: a candidate joins the first cluster whose
    representative is within pos_tol (m) and angle_tol_deg in wrist pose and joint_tol (rad, RMS) in
    joints; otherwise it starts a cluster. The representative is each cluster's best member.
    """
    order = np.argsort(-scores)
    reps: list[int] = []
    members: list[list[int]] = []
    quats = Rotation.from_matrix(X_WH[:, :3, :3]).as_quat()
    cos_tol = np.cos(np.radians(angle_tol_deg) / 2)
    for i in order:
        if reps:
            r = np.asarray(reps)
            dp = np.linalg.norm(X_WH[r, :3, 3] - X_WH[i, :3, 3], axis=1)
            dq = np.abs(quats[r] @ quats[i])
            dj = np.sqrt(np.mean((q[r] - q[i]) ** 2, axis=1))
            near = np.nonzero((dp < pos_tol) & (dq > cos_tol) & (dj < joint_tol))[0]
            if len(near):
                members[near[0]].append(int(i))
                continue
        reps.append(int(i))
        members.append([int(i)])
    return [{"representative": r, "members": m} for r, m in zip(reps, members, strict=True)]
