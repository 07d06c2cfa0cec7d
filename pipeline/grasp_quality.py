"""Whether a planned grasp can hold, judged from what the planner perceived: the contacts its
fingers would make closing on the object's surface, and the disturbance those contacts can resist.

The densities of Eq. 19 say how much a grasp looks like the demonstration, not whether it holds: a
tea cup's thumb can match the glass's rim grasp at the cup's bottom. So the planner predicts, for
each candidate, where the hand's closing controller (pipeline.closing) would stop each finger: it
moves the finger along its closing path (through its planned joints, then along its flexion
direction) until the finger's probe spheres reach the perceived surface (the voxelised signed
distance of the cloud the optimiser uses). Each contact pushes along the surface's inward normal
with a bounded force (the finger's grip torque over its lever; the palm, pushed by the arm, a fixed
bound), with friction cones of half the nominal friction, as the grasp-synthesis benchmarks judge
grasps. The grasp's capacity along a direction is the largest force those contacts can balance (a
linear programme over the cones' edges); it holds when it resists gravity plus the disturbance
test's push in each of +-x, +-y, +-z. Forces only: a finger touches along a patch, whose moments a
handful of predicted points does not resolve (measured: a rim pinch of a tea cup that holds in
physics has no capacity at all when the torque about the object's centre must balance too).
"""

import dataclasses

import numpy as np
from scipy import sparse
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, cKDTree

DIRECTIONS = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0], [0, 0, 1.0], [0, 0, -1.0]])


@dataclasses.dataclass
class HoldConfig:
    # Rank the candidates the refinement walks down by whether they can hold (those that can first,
    # each group by its score); off: by score alone (each is still assessed, for the record).
    rank: bool = True
    # Cluster representatives assessed, best scored first (the rest follow in score order).
    candidates: int = 30
    # When none of those is predicted to hold and arrive clear, the rest are assessed too, up to this
    # many in all (candidates or fewer: the first `candidates` only). On a grasp type that does not
    # suit the object's pose (a power grasp on a sugar box lying flat) none of the best-scored 30
    # clusters holds where some lower ones do: 38 of that plan's 520 clusters. Such a plan costs
    # seconds more (the first 30 about 0.25 s, 300 about 2.3 s); most plans stop at the first 30.
    max_candidates: int = 1000
    # The planner's nominal friction of the object; the wrench space uses half of it.
    friction: float = 0.6
    # Nominal density (kg/m^3) that gives the object a mass from its cloud's convex hull.
    density: float = 400.0
    # The push the grasp must resist beyond gravity, m/s^2 times the nominal mass, along +-x, +-y,
    # +-z: the disturbance test's (pipeline.judge).
    disturbance_accel: float = 10.0
    # Step (rad) along a finger's closing path, beyond the contact configuration, when predicting
    # where contact stops it; and configurations on the way there from the arrival opening.
    step: float = 0.02
    sweep_steps: int = 8
    # The palm counts as a contact within this distance (m) of the surface at the grasp, pressing
    # with at most palm_force (N).
    palm_reach: float = 0.003
    palm_force: float = 20.0
    # A finger's least lever (m) from its first joint to a contact, for its force bound.
    min_lever: float = 0.02
    # A finger touches along a patch: every probe within this distance (m) of the surface where it
    # first touches is a contact point of that finger (their forces share its bound).
    patch: float = 0.002
    # Contact points of one patch closer than this (m) count once.
    patch_spacing: float = 0.004
    # Edges of each linearised friction cone.
    cone_edges: int = 8


@dataclasses.dataclass
class Holdability:
    """Per candidate (n of them): the predicted contacts, which closing fingers reached the surface,
    the force (N) the contacts can resist at the object's centre along each of DIRECTIONS (n, 6), the
    force needed there (N), and whether it holds."""

    contacts: list  # per candidate: [(finger or "palm", p_W (k, 3), n_W (k, 3) outward normals, bound N)]
    reached: list  # per candidate: names of the closing fingers that reach the surface
    capacity: np.ndarray  # (n, 6)
    needed: float
    holds: np.ndarray  # (n,) bool

    @property
    def margin(self) -> np.ndarray:
        """(n,) the weakest direction's capacity over the force needed."""
        return self.capacity.min(axis=1) / self.needed


def perceived_mass(p_WO: np.ndarray, density: float) -> float:
    """The object's nominal mass (kg): the volume of its cloud's convex hull times `density`."""
    try:
        return float(ConvexHull(p_WO).volume * density)
    except Exception:  # a flat or degenerate cloud
        return 0.0


def _cone_forces(n_out, mu, edges):
    """(3, k * edges) the edges of the friction cones of contacts pushing along -n_out (k, 3) with
    friction mu, each edge of unit normal component; contact by contact, each one's edges in turn."""
    normal = -n_out / np.linalg.norm(n_out, axis=1, keepdims=True)
    a = np.where((np.abs(normal[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    t1 = np.cross(normal, a)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(normal, t1)
    th = 2 * np.pi * np.arange(edges) / edges
    c, s = np.cos(th)[None, :, None], np.sin(th)[None, :, None]
    cols = normal[:, None, :] + mu * (c * t1[:, None, :] + s * t2[:, None, :])
    return cols.reshape(-1, 3).T


def capacity(contacts, mu, edges=8) -> np.ndarray:
    """(6,) the largest force (N) along each of DIRECTIONS that the contact patches [(name, p (k, 3),
    n (k, 3) outward normals, bound)] can balance, each patch pressing with at most its bound (N) of
    normal force in all, friction mu."""
    return capacities([contacts], mu, edges)[0]


def capacities(contact_sets: list, mu, edges=8) -> np.ndarray:
    """(n, 6) capacity() of each of n candidates' contact patches, as one linear programme: a block
    per candidate and direction, none sharing a variable, so that the optimum of their sum is each
    block's own optimum (one solve instead of 6 n: the solver's set-up, not the solving, was most
    of the time)."""
    out = np.zeros((len(contact_sets), len(DIRECTIONS)))
    rows_ub, cols_ub, rows_eq, cols_eq, vals_eq, b_ub, s_col = [], [], [], [], [], [], []
    n_var = n_ub = n_eq = 0
    which = []
    for i, contacts in enumerate(contact_sets):
        if len(contacts) < 1:
            continue
        G = _cone_forces(np.concatenate([c[2] for c in contacts]), mu, edges)  # (3, m)
        m = G.shape[1]
        sizes = [len(c[2]) * edges for c in contacts]
        patch = np.repeat(np.arange(len(contacts)), sizes)
        which.append(i)
        for d in DIRECTIONS:
            # Maximise s such that G lambda + s d = 0: the contacts balance a force s d on the
            # object; each patch's normal force (the sum of its points' edge multipliers) bounded.
            rows_ub.append(n_ub + patch)
            cols_ub.append(n_var + np.arange(m))
            b_ub.append([c[3] for c in contacts])
            block = np.hstack([G, d[:, None]])  # (3, m + 1)
            r, c = np.nonzero(block)
            rows_eq.append(n_eq + r)
            cols_eq.append(n_var + c)
            vals_eq.append(block[r, c])
            s_col.append(n_var + m)
            n_var, n_ub, n_eq = n_var + m + 1, n_ub + len(contacts), n_eq + 3
    if not which:
        return out
    rows_ub, cols_ub = np.concatenate(rows_ub), np.concatenate(cols_ub)
    A_ub = sparse.csr_array((np.ones(len(rows_ub)), (rows_ub, cols_ub)), shape=(n_ub, n_var))
    A_eq = sparse.csr_array(
        (np.concatenate(vals_eq), (np.concatenate(rows_eq), np.concatenate(cols_eq))), shape=(n_eq, n_var)
    )
    s_col = np.asarray(s_col)
    cost = np.zeros(n_var)
    cost[s_col] = -1.0
    res = linprog(
        cost, A_ub=A_ub, b_ub=np.concatenate(b_ub), A_eq=A_eq, b_eq=np.zeros(n_eq), bounds=(0, None), method="highs"
    )
    if res.status != 0:
        # Every block is feasible (all forces 0) and bounded (by its patches' bounds), so this is the
        # solver's trouble, not the programme's: one candidate at a time then, so that it costs one.
        if len(which) == 1:
            return out
        return np.concatenate([capacities([c], mu, edges) for c in contact_sets])
    # Blocks were laid out candidate by candidate, each candidate's in DIRECTIONS order.
    out[which] = res.x[s_col].reshape(len(which), len(DIRECTIONS))
    return out


def _patch(tree, p_WO, n_WO, points, spacing):
    """The cloud points (k, 3) and normals nearest to probe points (m, 3), one per `spacing` cell."""
    _, k = tree.query(points)
    k = np.unique(k)
    cell = np.floor(p_WO[k] / spacing).astype(np.int64)
    _, first = np.unique(cell, axis=0, return_index=True)
    k = k[np.sort(first)]
    return p_WO[k], n_WO[k]


def assess(
    problem, X_WH: np.ndarray, q: np.ndarray, fingers: list[str], config: HoldConfig, openings: np.ndarray | None = None
) -> Holdability:
    """Returns the Holdability of candidates X_WH (n, 4, 4), q (n, D) of an optimisation problem
    (pipeline.optimise.Problem: its kinematics, probes and the perceived surface): the closing
    fingers `fingers` close as the hand's controller closes them, from the arrival opening (openings
    (n,), fractions of the demonstrated opening; None: from q) to q and on along their flexion
    directions, until they reach the surface; a finger that reaches the table top first stops there
    and holds nothing."""
    kin, scorer = problem.kin, problem.scorer
    hand = kin.hand
    n = len(q)
    tree = cKDTree(problem.p_WO)
    mass = perceived_mass(problem.p_WO, config.density)
    needed = mass * (9.81 + config.disturbance_accel)
    mu = 0.5 * config.friction
    closing = hand.closing
    link_index = {name: i for i, name in enumerate(hand.links)}
    # Probes per link (link frame) and which finger each link belongs to.
    probes = problem.probes
    finger_links = {f.name: [link_index[name] for name in f.links] for f in hand.fingers}
    steps = np.arange(0.0, closing.max_travel + 1e-9, config.step)
    # The way from the arrival opening to q: fractions of the opening still to close.
    left = np.linspace(1.0, 0.0, config.sweep_steps, endpoint=False)
    o = np.zeros(n) if openings is None or problem.approach is None else np.nan_to_num(np.asarray(openings, float))
    to_open = np.zeros(q.shape[1]) if problem.approach is None else np.asarray(problem.approach[1], float)
    sweep = q[:, None, :] + (o[:, None, None] * left[None, :, None]) * to_open  # (n, sweep_steps, D)
    table_z = problem.config.table_z
    contacts = [[] for _ in range(n)]
    reached = [[] for _ in range(n)]

    for finger in fingers:
        if finger not in closing.fingers:
            continue
        d = hand.flexion_vector(finger)
        links = [li for li in finger_links[finger] if len(probes.centres[li])]
        if not links:
            continue
        # (n, S, D): each candidate's configurations along this finger's closing path.
        path = kin.clamp(np.concatenate([sweep, q[:, None, :] + steps[None, :, None] * d], axis=1))
        S = path.shape[1]
        X = kin.links(np.repeat(X_WH, S, axis=0), path.reshape(-1, q.shape[1]))
        X = X.reshape(n, S, len(hand.links), 4, 4)
        pts, gaps, lows = [], [], []
        for li in links:
            R, t = X[:, :, li, :3, :3], X[:, :, li, :3, 3]
            pl = np.einsum("nsij,kj->nski", R, probes.centres[li]) + t[:, :, None, :]  # (n, S, k, 3)
            r = probes.radii[li]
            pts.append(pl)
            gaps.append(scorer.grid(pl) - r)
            # A box corner's probe (radius TABLE_ONLY, negative) is a point for the table.
            lows.append(pl[..., 2] - np.maximum(r, 0.0))
        pts, gaps = np.concatenate(pts, axis=2), np.concatenate(gaps, axis=2)  # (n, S, K, 3), (n, S, K)
        touch = gaps.min(axis=2) <= 0.0
        on_table = np.concatenate(lows, axis=2).min(axis=2) < table_z
        root = X[:, 0, links[0], :3, 3]
        for i in np.nonzero(touch.any(axis=1))[0]:
            s_i = int(np.argmax(touch[i]))
            if on_table[i, :s_i].any():
                continue  # the table stops the finger before it reaches the object
            near = gaps[i, s_i] <= config.patch
            p_c, n_c = _patch(tree, problem.p_WO, problem.n_WO, pts[i, s_i][near], config.patch_spacing)
            lever = max(config.min_lever, float(np.linalg.norm(p_c.mean(axis=0) - root[i])))
            contacts[i].append((finger, p_c, n_c, closing.fingers[finger].grip_torque / lever))
            reached[i].append(finger)
    # The palm, where it lies against the surface at the grasp.
    palm = link_index.get(hand.base_link)
    if palm is not None and len(probes.centres[palm]):
        X = kin.links(X_WH, q)[:, palm]
        pts = np.einsum("nij,kj->nki", X[:, :3, :3], probes.centres[palm]) + X[:, None, :3, 3]
        g = scorer.grid(pts) - probes.radii[palm]
        for i in np.nonzero(g.min(axis=1) <= config.palm_reach)[0]:
            p_c, n_c = _patch(tree, problem.p_WO, problem.n_WO, pts[i][g[i] <= config.palm_reach], config.patch_spacing)
            contacts[i].append(("palm", p_c, n_c, config.palm_force))
    cap = capacities(contacts, mu, config.cone_edges)
    holds = cap.min(axis=1) >= needed
    return Holdability(contacts, reached, cap, needed, holds)


def tiers(holdability: Holdability, reach_needed: int, clear: np.ndarray | None = None) -> np.ndarray:
    """(n,) the rank tier of each assessed candidate: 0 holds (at least reach_needed of its closing
    fingers reaching the surface) and arrives clear of the object, 1 holds, 2 arrives clear, 3 the
    rest."""
    holds = holdability.holds & np.array([len(r) >= reach_needed for r in holdability.reached], bool)
    clear = np.ones(len(holds), bool) if clear is None else np.asarray(clear, bool)
    return np.where(holds & clear, 0, np.where(holds, 1, np.where(clear, 2, 3)))


def rank(scores: np.ndarray, holdability: Holdability, reach_needed: int, clear: np.ndarray | None = None):
    """Indices of the assessed candidates: first those that hold (and whose closing fingers reach the
    surface, at least reach_needed of them) and whose hand arrives clear of the object, then those
    that hold, then those that arrive clear, then the rest (tiers); each group best score first."""
    return np.lexsort((-scores, tiers(holdability, reach_needed, clear)))
