"""Compiled inner loops (numba) for the transfer's hot path: densities evaluated at many poses, and
the fused score of Eq. 19.

Kernels are bucketed in a uniform grid of cells a fraction of the position cut-off wide, sorted by
cell so that a column of cells is one contiguous run, and a query visits only the cells its cut-off
reaches; the log-sum-exp is accumulated in one pass against a fixed reference.
"""

import numpy as np
from numba import njit, prange


def build_grid(p: np.ndarray, cell):
    """Returns (origin (3,), dims (3,) int, start (n_cells + 1,) int, order (L,) int) of a grid of
    kernels at positions p (L, 3) with cells of size `cell` (a float, or (3,) per axis)."""
    cell = np.broadcast_to(np.asarray(cell, float), (3,))
    origin = p.min(axis=0) - 1e-9
    idx = np.floor((p - origin) / cell).astype(np.int64)
    dims = idx.max(axis=0) + 1
    flat = (idx[:, 0] * dims[1] + idx[:, 1]) * dims[2] + idx[:, 2]
    order = np.argsort(flat, kind="stable")
    counts = np.bincount(flat, minlength=int(np.prod(dims)))
    start = np.zeros(len(counts) + 1, np.int64)
    np.cumsum(counts, out=start[1:])
    return origin, dims.astype(np.int64), start, order.astype(np.int64)


class PackedDensities:
    """Kernels of one or more PoseDensity objects sorted into per-density grids, as the compiled loops
    read them. densities: a list of fitted PoseDensity.

    The cells are columns: as wide as the position cut-off in x and y (so that a pose visits the 3 x 3
    columns around it, each one run of contiguous kernels: long runs are what the vectorised sum is
    fast on) and z_fraction of it tall, so that along each column the run spans just the cells the
    cut-off sphere's chord there reaches."""

    def __init__(self, densities, z_fraction: float = 0.125):
        origins, dims, cells, offsets, starts, kp, kq, klw, consts = [], [], [], [], [], [], [], [], []
        n_kernels = n_starts = 0
        for d in densities:
            cut = d.cutoff * d.sigma_p
            cell = np.array([cut, cut, cut * z_fraction])
            origin, dim, start, order = build_grid(d.p_, cell)
            origins.append(origin)
            dims.append(dim)
            cells.append(cell)
            offsets.append(n_starts)
            starts.append(start + n_kernels)
            kp.append(d.p_[order])
            kq.append(d.q_[order])
            klw.append(d.log_w_[order])
            log_const = d.log_kernel_constant()
            t_min = 1.0 - d.orientation_cutoff if d.orientation_cutoff is not None else 0.0
            consts.append([0.5 / d.sigma_p**2, cut * cut, float(d.kappa), log_const, t_min, d.log_w_.max() + d.kappa])
            n_kernels += len(order)
            n_starts += len(start)
        self.tables = (
            np.array(origins), np.array(dims, np.int64), np.array(cells),
            np.array(offsets, np.int64), np.concatenate(starts).astype(np.int64),
            np.ascontiguousarray(np.concatenate(kp).T), np.ascontiguousarray(np.concatenate(kq).T),
            np.concatenate(klw), np.array(consts),
        )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# The fused score of Eq. 19 for a batch of candidates: forward kinematics, every link's query
# density, the probes' penetration into the object (a voxelised signed distance) and the table,
# in one pass per candidate. The tables are packed by pipeline.optimise.CompiledScorer.


@njit(inline="always", cache=True)
def _quat_of(R):
    """Unit quaternion (x, y, z, w) of a rotation matrix (3x3 view), Shepperd's method."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:
        s = 2.0 * np.sqrt(tr + 1.0)
        return (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s
    if R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        return 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s
    if R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        return (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s
    s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
    return (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s


@njit(cache=True)
def _forward(X_WH, angles, parent, column, A, out):
    """Poses (B, 3, 4) of every body into out: X_WB = X_WP (A0 + sin(q) A1 + (1 - cos(q)) A2)."""
    for r in range(3):
        for c in range(4):
            out[0, r, c] = X_WH[r, c]
    M = np.empty((3, 4))
    for k in range(parent.shape[0]):
        if column[k] < 0:
            s, c1 = 0.0, 0.0
        else:
            s, c1 = np.sin(angles[column[k]]), 1.0 - np.cos(angles[column[k]])
        for r in range(3):
            for c in range(4):
                M[r, c] = A[k, 0, r, c] + s * A[k, 1, r, c] + c1 * A[k, 2, r, c]
        p = parent[k]
        for r in range(3):
            for c in range(4):
                v = out[p, r, 0] * M[0, c] + out[p, r, 1] * M[1, c] + out[p, r, 2] * M[2, c]
                if c == 3:
                    v += out[p, r, 3]
                out[k + 1, r, c] = v


@njit(parallel=True, cache=True)
def forward_batch(X_WH, angles, parent, column, A):
    """Poses (n, B, 4, 4) of every body for wrist poses X_WH (n, 4, 4) and driven joints (n, F)."""
    n = X_WH.shape[0]
    n_bodies = parent.shape[0] + 1
    out = np.zeros((n, n_bodies, 4, 4))
    for i in prange(n):
        X = np.empty((n_bodies, 3, 4))
        _forward(X_WH[i], angles[i], parent, column, A, X)
        for b in range(n_bodies):
            for r in range(3):
                for c in range(4):
                    out[i, b, r, c] = X[b, r, c]
            out[i, b, 3, 3] = 1.0
    return out


@njit(parallel=True, cache=True)
def forward_select(X_WH, angles, parent, column, A, bodies):
    """Poses (n, K, 4, 4) of the bodies bodies[i] (n, K) of each configuration i alone, as forward_batch
    computes them: the others are never written out (20,000 configurations of 21 bodies are 54 MB)."""
    n = X_WH.shape[0]
    n_bodies = parent.shape[0] + 1
    out = np.zeros((n, bodies.shape[1], 4, 4))
    for i in prange(n):
        X = np.empty((n_bodies, 3, 4))
        _forward(X_WH[i], angles[i], parent, column, A, X)
        for k in range(bodies.shape[1]):
            for r in range(3):
                for c in range(4):
                    out[i, k, r, c] = X[bodies[i, k], r, c]
            out[i, k, 3, 3] = 1.0
    return out


@njit(inline="always", cache=True)
def _moved(X, c):
    """(x, y, z) of the point c (first 3 entries) moved by the pose X (3x4 view)."""
    return (
        X[0, 0] * c[0] + X[0, 1] * c[1] + X[0, 2] * c[2] + X[0, 3],
        X[1, 0] * c[0] + X[1, 1] * c[1] + X[1, 2] * c[2] + X[1, 3],
        X[2, 0] * c[0] + X[2, 1] * c[1] + X[2, 2] * c[2] + X[2, 3],
    )


@njit(parallel=True, cache=True)
def finger_overlap(angles, parent, column, A, probe_c, probe_r, run_body, run_start, run_sphere, pair_a, pair_b):
    """Deepest overlap (n,) m of two probe spheres on different fingers, the hand's base at the
    origin (the overlap does not depend on the wrist) with every driven joint angles (n, F); -inf
    where no two runs' bounding spheres meet. pair_a, pair_b (K,): the pairs of probe runs (of one
    link each; run_sphere (R, 4): centre in the body's frame and a radius that holds the run's probes
    whole) on different fingers; a probe of radius <= 0 counts for nothing. The spheres lie inside
    the links: an overlap of d means the links themselves press d or more into each other."""
    n = angles.shape[0]
    n_bodies = parent.shape[0] + 1
    out = np.full(n, -np.inf)
    X_base = np.eye(4)
    for i in prange(n):
        X = np.empty((n_bodies, 3, 4))
        _forward(X_base, angles[i], parent, column, A, X)
        worst = -np.inf
        for k in range(pair_a.shape[0]):
            a, b = pair_a[k], pair_b[k]
            Ra, Rb = X[run_body[a]], X[run_body[b]]
            ca, cb = run_sphere[a], run_sphere[b]
            ax, ay, az = _moved(Ra, ca)
            bx, by, bz = _moved(Rb, cb)
            d2 = (ax - bx) ** 2 + (ay - by) ** 2 + (az - bz) ** 2
            # The runs' bounding spheres hold their probes whole: apart, no pair of probes touches.
            if d2 > (ca[3] + cb[3]) * (ca[3] + cb[3]):
                continue
            for u in range(run_start[a], run_start[a + 1]):
                if probe_r[u] <= 0.0:
                    continue
                ux, uy, uz = _moved(Ra, probe_c[u])
                for v in range(run_start[b], run_start[b + 1]):
                    if probe_r[v] <= 0.0:
                        continue
                    vx, vy, vz = _moved(Rb, probe_c[v])
                    d = probe_r[u] + probe_r[v] - np.sqrt((ux - vx) ** 2 + (uy - vy) ** 2 + (uz - vz) ** 2)
                    if d > worst:
                        worst = d
        out[i] = worst
    return out


@njit(inline="always", fastmath=True, cache=True)
def _exp_above_minus_64(x):
    """exp(x) for x in [-64, 0], to 3e-12 relative: exp(x / 128)^128, the inner by its Taylor series
    to degree 12. Arithmetic only, so that loops over it vectorise (numba's exp does not)."""
    f = x * 0.0078125
    p = 1.0 + f * (
        1.0
        + f
        * (
            0.5
            + f
            * (
                1 / 6
                + f
                * (
                    1 / 24
                    + f
                    * (
                        1 / 120
                        + f
                        * (
                            1 / 720
                            + f
                            * (
                                1 / 5040
                                + f
                                * (
                                    1 / 40320
                                    + f * (1 / 362880 + f * (1 / 3628800 + f * (1 / 39916800 + f / 479001600)))
                                )
                            )
                        )
                    )
                )
            )
        )
    )
    p = p * p
    p = p * p
    p = p * p
    p = p * p
    p = p * p
    p = p * p
    return p * p


@njit(inline="always", fastmath=True, cache=True)
def _run_sum(x, y, z, qx, qy, qz, qw, lo, hi, kp, kq, klw, inv_two_var, cut2, kappa, t_min, ref):
    """sum over kernels lo..hi of exp(log term - ref), for kappa > 84 (see _link_log_density). The loop
    has no branch, so that it vectorises: a kernel beyond a cut-off, or more than e^64 below the
    reference, adds zero. The index is unsigned, which spares numba's negative-index wraparound (that
    alone keeps LLVM from vectorising)."""
    acc = 0.0
    for k in range(np.uint64(lo), np.uint64(hi)):
        dx = x - kp[0, k]
        dy = y - kp[1, k]
        dz = z - kp[2, k]
        d2 = dx * dx + dy * dy + dz * dz
        t = abs(qx * kq[0, k] + qy * kq[1, k] + qz * kq[2, k] + qw * kq[3, k])
        e = klw[k] - d2 * inv_two_var + kappa * t - ref
        keep = (d2 <= cut2) & (t >= t_min) & (e >= -64.0)
        acc += _exp_above_minus_64(max(e, -64.0)) if keep else 0.0
    return acc


@njit(inline="always", cache=True)
def _run_sum_exact(x, y, z, qx, qy, qz, qw, lo, hi, kp, kq, klw, inv_two_var, cut2, kappa, t_min, ref):
    """The same sum with the exact log cosh and exp, for any kappa."""
    acc = 0.0
    for k in range(lo, hi):
        dx = x - kp[0, k]
        dy = y - kp[1, k]
        dz = z - kp[2, k]
        d2 = dx * dx + dy * dy + dz * dz
        t = abs(qx * kq[0, k] + qy * kq[1, k] + qz * kq[2, k] + qw * kq[3, k])
        if d2 <= cut2 and t >= t_min:
            acc += np.exp(klw[k] - d2 * inv_two_var + kappa * t - ref + np.log1p(np.exp(-2.0 * kappa * t)))
    return acc


@njit(inline="always", fastmath=True, cache=True)
def _link_log_density(x, y, z, qx, qy, qz, qw, link, g_origin, g_dims, g_cell, g_off, starts, kp, kq, klw, consts):
    """log of a link's query density at one pose, by the columns around it; -inf when nothing is in range.

    consts[link]: 1 / (2 sigma_p^2), position cut-off squared, kappa, the log normaliser, the smallest
    |q . q_j| evaluated (the orientation cut-off) and the largest log term (log w_j + kappa, the
    sum's fixed reference: every term lies within a few hundred of it, far from underflow)."""
    inv_two_var, cut2, kappa, log_const, t_min, ref = (
        consts[link, 0], consts[link, 1], consts[link, 2], consts[link, 3], consts[link, 4], consts[link, 5],
    )  # fmt: skip
    cx_w, cy_w, cz_w = g_cell[link, 0], g_cell[link, 1], g_cell[link, 2]
    nx, ny, nz = g_dims[link, 0], g_dims[link, 1], g_dims[link, 2]
    rx = x - g_origin[link, 0]
    ry = y - g_origin[link, 1]
    rz = z - g_origin[link, 2]
    cut = np.sqrt(cut2)
    # log cosh(a) = a + log1p(exp(-2a)) - log 2: the middle term is below 1e-17 once a > 20, and
    # terms with kappa t < 20 are below e^-64 of the reference once kappa > 84.
    small_kappa = kappa < 84.0
    acc = 0.0
    for ax in range(max(int(np.floor((rx - cut) / cx_w)), 0), min(int(np.floor((rx + cut) / cx_w)) + 1, nx)):
        gx = max(ax * cx_w - rx, 0.0, rx - (ax + 1) * cx_w)
        for ay in range(max(int(np.floor((ry - cut) / cy_w)), 0), min(int(np.floor((ry + cut) / cy_w)) + 1, ny)):
            gy = max(ay * cy_w - ry, 0.0, ry - (ay + 1) * cy_w)
            # The half chord of the cut-off sphere over this column.
            rest = cut2 - gx * gx - gy * gy
            if rest < 0.0:
                continue
            h = np.sqrt(rest)
            base = g_off[link] + (ax * ny + ay) * nz
            lo = base + max(int(np.floor((rz - h) / cz_w)), 0)
            hi = base + min(int(np.floor((rz + h) / cz_w)), nz - 1) + 1
            if hi <= lo:
                continue
            # Cells along z are contiguous, so one run of kernels per (x, y) column.
            if small_kappa:
                acc += _run_sum_exact(
                    x, y, z, qx, qy, qz, qw, starts[lo], starts[hi], kp, kq, klw, inv_two_var, cut2, kappa, t_min, ref
                )
            else:
                acc += _run_sum(
                    x, y, z, qx, qy, qz, qw, starts[lo], starts[hi], kp, kq, klw, inv_two_var, cut2, kappa, t_min, ref
                )
    if acc > 0.0:
        return ref + np.log(acc) + log_const
    return -np.inf


@njit(inline="always", cache=True)
def _sdf_at(x, y, z, s_origin, s_h, s_dims, s_val):
    """Trilinear signed distance (m, positive outside) of the voxel field at a point; +inf outside it."""
    fx = (x - s_origin[0]) / s_h
    fy = (y - s_origin[1]) / s_h
    fz = (z - s_origin[2]) / s_h
    ix, iy, iz = int(np.floor(fx)), int(np.floor(fy)), int(np.floor(fz))
    if ix < 0 or iy < 0 or iz < 0 or ix >= s_dims[0] - 1 or iy >= s_dims[1] - 1 or iz >= s_dims[2] - 1:
        return np.inf
    tx, ty, tz = fx - ix, fy - iy, fz - iz
    ny, nz = s_dims[1], s_dims[2]
    i000 = (ix * ny + iy) * nz + iz
    i100 = i000 + ny * nz
    c00 = s_val[i000] * (1 - tx) + s_val[i100] * tx
    c01 = s_val[i000 + 1] * (1 - tx) + s_val[i100 + 1] * tx
    c10 = s_val[i000 + nz] * (1 - tx) + s_val[i100 + nz] * tx
    c11 = s_val[i000 + nz + 1] * (1 - tx) + s_val[i100 + nz + 1] * tx
    c0 = c00 * (1 - ty) + c10 * ty
    c1 = c01 * (1 - ty) + c11 * ty
    return c0 * (1 - tz) + c1 * tz


@njit(inline="always", cache=True)
def _depth_into(x, y, z, r, s_origin, s_h, s_dims, s_val, b_val, b_dims, block):
    """How far (m) a sphere of radius r at a point reaches into the voxel field's solid: r less the
    signed distance where positive, else 0. The block minima (SignedDistanceGrid.block_minima)
    spare the field's eight reads wherever the point's block lies at least r out."""
    ix = int(np.floor((x - s_origin[0]) / s_h))
    iy = int(np.floor((y - s_origin[1]) / s_h))
    iz = int(np.floor((z - s_origin[2]) / s_h))
    if ix < 0 or iy < 0 or iz < 0 or ix >= s_dims[0] - 1 or iy >= s_dims[1] - 1 or iz >= s_dims[2] - 1:
        return 0.0
    if b_val[((ix // block) * b_dims[1] + iy // block) * b_dims[2] + iz // block] >= r:
        return 0.0
    return max(r - _sdf_at(x, y, z, s_origin, s_h, s_dims, s_val), 0.0)


@njit(parallel=True, fastmath=True, cache=True)
def score_poses(p, q, link, g_origin, g_dims, g_cell, g_off, starts, kp, kq, klw, consts):
    """log density `link` of the packed tables at poses p (n, 3), q (n, 4) (unit quaternions)."""
    n = p.shape[0]
    out = np.empty(n)
    for i in prange(n):
        out[i] = _link_log_density(
            p[i, 0], p[i, 1], p[i, 2], q[i, 0], q[i, 1], q[i, 2], q[i, 3], link,
            g_origin, g_dims, g_cell, g_off, starts, kp, kq, klw, consts,
        )  # fmt: skip
    return out


@njit(inline="always", cache=True)
def _share_of(j, n, T, per):
    """(share, offset) of item j of a range of n * per items split into T contiguous shares, the
    first n % T of them (n // T + 1) * per long and the rest (n // T) * per, as prange splits it."""
    q, r = n // T, n % T
    first = r * (q + 1) * per
    if j < first:
        return j // ((q + 1) * per), j % ((q + 1) * per)
    return r + (j - first) // (q * per), (j - first) % (q * per)


@njit(inline="always", cache=True)
def _strided(j, n, T):
    """The candidate of item j (of n) in a range split into T shares (_share_of) that each hold
    every T-th candidate: share s holds s, s + T, s + 2T, ..."""
    share, offset = _share_of(j, n, T, 1)
    return share + T * offset


@njit(parallel=True, fastmath=True, cache=True)
def score_batch(
    X_WH, angles, parent, column, A,
    link_body, g_origin, g_dims, g_cell, g_off, starts, kp, kq, klw, consts,
    probe_c, probe_r, run_body, run_start, run_sphere, s_origin, s_h, s_dims, s_val, b_val, b_dims, block, table_z,
    probe_r_table, threads,
):  # fmt: skip
    """Per-link log query densities (n, L), the probes' penetration depth into the object (n,) and
    their depth below the table top (n,), each summed over probes (m).

    X_WH (n, 4, 4) wrist poses; angles (n, F) every driven joint, coupling applied; probe_c (P, 3)
    centres in their bodies' frames, in runs of one body each: run_body (R,), the runs' first probes
    run_start (R + 1,), their bounding spheres run_sphere (R, 4) (centre in the body's frame, radius);
    probe_r the radii against the object, probe_r_table against the table; b_val, b_dims the voxel
    field's minima over blocks of `block` voxels a side (SignedDistanceGrid.block_minima); threads the
    number of shares the candidates are dealt into (numba's thread count; any count gives the same
    values).
    """
    n = X_WH.shape[0]
    # The voxel field's box: a probe outside it reads +inf.
    has_sdf = s_dims[0] >= 2 and s_dims[1] >= 2 and s_dims[2] >= 2
    box_lo = s_origin.copy()
    box_hi = s_origin + s_h * (s_dims - 1.0)
    n_links = link_body.shape[0]
    n_bodies = parent.shape[0] + 1
    # Two passes, each parallel over candidates: the kinematics and probes, then the densities
    # (one pose at a time, which LLVM vectorises better than the whole score in one loop body).
    pose = np.empty((n, n_links, 7))
    depth = np.zeros(n)
    table = np.zeros(n)
    # Each thread's share of a range (prange splits it evenly) holds every T-th candidate (T
    # threads): the candidates come sorted by score, and the best lie nearest the object, where the
    # probes read the voxel field and the links visit the most kernels.
    T = max(min(threads, n), 1)
    for j in prange(n):
        i = _strided(j, n, T)
        X = np.empty((n_bodies, 3, 4))
        _forward(X_WH[i], angles[i], parent, column, A, X)
        for link in range(n_links):
            R = X[link_body[link]]
            pose[i, link, 0], pose[i, link, 1], pose[i, link, 2] = R[0, 3], R[1, 3], R[2, 3]
            pose[i, link, 3], pose[i, link, 4], pose[i, link, 5], pose[i, link, 6] = _quat_of(R)
        d = 0.0
        b = 0.0
        for run in range(run_body.shape[0]):
            R = X[run_body[run]]
            lo, hi = np.uint64(run_start[run]), np.uint64(run_start[run + 1])
            # The table: one branch-free (vectorised) loop over the run's probes.
            for k in range(lo, hi):
                z = R[2, 0] * probe_c[k, 0] + R[2, 1] * probe_c[k, 1] + R[2, 2] * probe_c[k, 2] + R[2, 3]
                b += max(table_z - (z - probe_r_table[k]), 0.0)
            # The object: only where the run's bounding sphere reaches the voxel field (every probe
            # beyond it reads +inf, outside).
            if not has_sdf:
                continue
            c = run_sphere[run]
            gap2 = 0.0
            for a in range(3):
                w = R[a, 0] * c[0] + R[a, 1] * c[1] + R[a, 2] * c[2] + R[a, 3]
                g = max(box_lo[a] - w, 0.0, w - box_hi[a])
                gap2 += g * g
            if gap2 > c[3] * c[3]:
                continue
            for k in range(lo, hi):
                x = R[0, 0] * probe_c[k, 0] + R[0, 1] * probe_c[k, 1] + R[0, 2] * probe_c[k, 2] + R[0, 3]
                y = R[1, 0] * probe_c[k, 0] + R[1, 1] * probe_c[k, 1] + R[1, 2] * probe_c[k, 2] + R[1, 3]
                z = R[2, 0] * probe_c[k, 0] + R[2, 1] * probe_c[k, 1] + R[2, 2] * probe_c[k, 2] + R[2, 3]
                d += _depth_into(x, y, z, probe_r[k], s_origin, s_h, s_dims, s_val, b_val, b_dims, block)
        depth[i] = d
        table[i] = b
    per_link = np.empty((n, n_links))
    # Link-major within each thread's candidates, so that a thread reads one link's kernels (hundreds
    # of kB) for many candidates in a row, while its share holds every link: the links' costs differ
    # tenfold (a palm visits a few kernels, a distal link hundreds).
    for j in prange(n * n_links):
        share, rest = _share_of(j, n, T, n_links)
        width = n // T + (1 if share < n % T else 0)
        link, i = rest // width, share + T * (rest % width)
        per_link[i, link] = _link_log_density(
            pose[i, link, 0], pose[i, link, 1], pose[i, link, 2],
            pose[i, link, 3], pose[i, link, 4], pose[i, link, 5], pose[i, link, 6], link,
            g_origin, g_dims, g_cell, g_off, starts, kp, kq, klw, consts,
        )  # fmt: skip
    return per_link, depth, table


@njit(parallel=True, fastmath=True, cache=True)
def line_density(h, h_g, delta, sigma, gamma, log_w, log_norm, window):
    """log sum_k w_k N(h | h_g + gamma_k delta, sigma) for h (n, D), kernels on a line at sorted gamma (K,).

    Only kernels within `window` bandwidths of the closest point on the line are summed (the rest
    are below exp(-window^2 / 2) of it). Two branch-free passes over them, which vectorise: their
    largest log term, then the sum of exp(term - largest), terms more than e^64 below it dropped
    (the same values to about 1e-13). A small demonstrated opening puts hundreds of
    kernels in the window (a pinch whose fingers barely move: all 1000)."""
    n, dim = h.shape
    K = gamma.shape[0]
    out = np.empty(n)
    C = 0.0
    for j in range(dim):
        C += (delta[j] / sigma[j]) ** 2
    half = window / np.sqrt(C) if C > 0 else 1e300
    for i in prange(n):
        A = 0.0
        B = 0.0
        for j in range(dim):
            a = (h[i, j] - h_g[j]) / sigma[j]
            A += a * a
            B += a * delta[j] / sigma[j]
        g0 = B / C if C > 0 else 0.0
        g0 = min(max(g0, gamma[0]), gamma[K - 1])
        lo = np.searchsorted(gamma, g0 - half)
        hi = np.searchsorted(gamma, g0 + half, side="right")
        lo = max(min(lo, K - 1), 0)
        hi = max(hi, lo + 1)
        peak = -np.inf
        for k in range(np.uint64(lo), np.uint64(hi)):
            g = gamma[k]
            peak = max(peak, log_w[k] - 0.5 * max(A - 2.0 * g * B + g * g * C, 0.0))
        acc = 0.0
        for k in range(np.uint64(lo), np.uint64(hi)):
            g = gamma[k]
            e = log_w[k] - 0.5 * max(A - 2.0 * g * B + g * g * C, 0.0) - peak
            acc += _exp_above_minus_64(max(e, -64.0)) if e >= -64.0 else 0.0
        out[i] = peak + np.log(acc) + log_norm
    return out


@njit(inline="always", cache=True)
def _nearest(x, y, z, p, origin, dims, start, cell, radius):
    """(squared distance, index) of the point p (n, 3) nearest (x, y, z) closer than `radius`
    (radius^2 and n when there is none), the points sorted by the cells of a grid (build_grid with
    cells `cell` >= radius wide, p in its order): the 27 cells around the query hold every point
    within the radius, a run of contiguous points per column."""
    n = p.shape[0]
    best, best_k = radius * radius, n
    nx, ny, nz = dims[0], dims[1], dims[2]
    cx = int(np.floor((x - origin[0]) / cell))
    cy = int(np.floor((y - origin[1]) / cell))
    cz = int(np.floor((z - origin[2]) / cell))
    zlo, zhi = max(cz - 1, 0), min(cz + 1, nz - 1)
    if zhi < zlo:
        return best, best_k
    for ax in range(max(cx - 1, 0), min(cx + 2, nx)):
        for ay in range(max(cy - 1, 0), min(cy + 2, ny)):
            base = (ax * ny + ay) * nz
            for k in range(start[base + zlo], start[base + zhi + 1]):
                dx, dy, dz = p[k, 0] - x, p[k, 1] - y, p[k, 2] - z
                d2 = dx * dx + dy * dy + dz * dz
                if d2 < best:
                    best, best_k = d2, k
    return best, best_k


@njit(parallel=True, cache=True)
def nearest_within(queries, p, origin, dims, start, order, cell, radius):
    """(distance (m,), index (m,)) of each query's nearest point p (n, 3) closer than `radius`
    (inf and n when there is none), by a grid of the points (build_grid's with cells `cell` >=
    radius wide; p[order] sorted by its cells). The same answer as a k-d tree's query with
    distance_upper_bound=radius."""
    m = queries.shape[0]
    n = p.shape[0]
    dist = np.full(m, np.inf)
    index = np.full(m, n, np.int64)
    for i in prange(m):
        best, best_k = _nearest(queries[i, 0], queries[i, 1], queries[i, 2], p, origin, dims, start, cell, radius)
        if best_k < n:
            dist[i] = np.sqrt(best)
            index[i] = order[best_k]
    return dist, index


@njit(cache=True)
def _kd_build(p, leaf):
    """A k-d tree of the points p (n, 3): (order (n,), box_lo (m, 3), box_hi (m, 3), start (m,),
    stop (m,), first_child (m,)) over m tree nodes, node 0 the root. Node t holds the points
    p[order[start[t]:stop[t]]] within the box box_lo[t] .. box_hi[t]; it is a leaf where first_child
    is -1 (at most `leaf` points), else its children are first_child and first_child + 1, the halves
    of its points about the median of its box's longest side."""
    n = p.shape[0]
    order = np.arange(n)
    cap = 4 * (n // max(leaf, 1) + 1) + 8
    box_lo, box_hi = np.empty((cap, 3)), np.empty((cap, 3))
    start, stop = np.zeros(cap, np.int64), np.zeros(cap, np.int64)
    child = np.full(cap, -1, np.int64)
    pending = np.empty(cap, np.int64)
    stop[0], pending[0], top, count = n, 0, 1, 1
    while top > 0:
        top -= 1
        t = pending[top]
        a, b = start[t], stop[t]
        for d in range(3):
            box_lo[t, d], box_hi[t, d] = np.inf, -np.inf
        for m in range(a, b):
            for d in range(3):
                v = p[order[m], d]
                box_lo[t, d] = min(box_lo[t, d], v)
                box_hi[t, d] = max(box_hi[t, d], v)
        if b - a <= leaf:
            continue
        extent = box_hi[t] - box_lo[t]
        axis = int(np.argmax(extent))
        members = order[a:b].copy()
        order[a:b] = members[np.argsort(p[members, axis], kind="mergesort")]
        mid = (a + b) // 2
        child[t] = count
        start[count], stop[count], start[count + 1], stop[count + 1] = a, mid, mid, b
        pending[top], pending[top + 1] = count, count + 1
        top += 2
        count += 2
    used = slice(0, count)
    return order, box_lo[used].copy(), box_hi[used].copy(), start[used].copy(), stop[used].copy(), child[used].copy()


@njit(inline="always", cache=True)
def _box_distance2(x, y, z, box_lo, box_hi, t):
    """The squared distance from (x, y, z) to tree node t's box (0 inside it)."""
    d2 = 0.0
    for d, v in ((0, x), (1, y), (2, z)):
        below, above = box_lo[t, d] - v, v - box_hi[t, d]
        if below > 0.0:
            d2 += below * below
        elif above > 0.0:
            d2 += above * above
    return d2


@njit(inline="always", cache=True)
def _kd_nearest(x, y, z, pp, box_lo, box_hi, start, stop, child, best, best_k, pending):
    """(squared distance, index into pp) of the point of pp (the tree's points in its order) nearest
    (x, y, z), given a bound: a point best_k at squared distance `best` (or best_k = n and best the
    squared radius beyond which nothing counts). Boxes farther than the bound are never opened, so
    a tight bound (the nearest point of the node next to this one) leaves little to visit. Of equally
    near points the lowest index stays, whatever the bound, so the answer is a function of the query
    alone."""
    top = 1
    pending[0] = 0
    while top > 0:
        top -= 1
        t = pending[top]
        if _box_distance2(x, y, z, box_lo, box_hi, t) > best:
            continue
        c = child[t]
        if c < 0:
            for m in range(start[t], stop[t]):
                dx, dy, dz = pp[m, 0] - x, pp[m, 1] - y, pp[m, 2] - z
                d2 = dx * dx + dy * dy + dz * dz
                if d2 < best or (d2 == best and m < best_k):
                    best, best_k = d2, m
        else:
            # The nearer child on top, so that it is searched first and tightens the bound.
            if _box_distance2(x, y, z, box_lo, box_hi, c) <= _box_distance2(x, y, z, box_lo, box_hi, c + 1):
                pending[top], pending[top + 1] = c + 1, c
            else:
                pending[top], pending[top + 1] = c, c + 1
            top += 2
    return best, best_k


@njit(parallel=True, cache=True)
def grid_nearest(p, origin, h, dims, reach, leaf=16):
    """(distance (prod(dims),), index (prod(dims),)) of the point of p (n, 3) nearest each node
    origin + h * (i, j, k) of a grid of `dims` nodes (flattened with k fastest), closer than `reach`
    (inf and n where there is none): a k-d tree's query of every node with
    distance_upper_bound=reach, 3-4x faster than scipy's because the nodes are searched along each
    line of k, every node's search bounded by the nearest point of the node before it. Of equally
    near points, the one that comes first in the tree's order."""
    order, box_lo, box_hi, start, stop, child = _kd_build(p, leaf)
    pp = p[order]
    n = p.shape[0]
    size = dims[0] * dims[1] * dims[2]
    dist = np.full(size, np.inf)
    index = np.full(size, n, np.int64)
    r2 = reach * reach
    for line in prange(dims[0] * dims[1]):
        x, y = origin[0] + h * (line // dims[1]), origin[1] + h * (line % dims[1])
        pending = np.empty(2 * int(np.log2(n + 1)) + 64, np.int64)
        previous = n
        for k in range(dims[2]):
            z = origin[2] + h * k
            best, best_k = r2, n
            if previous < n:
                dx, dy, dz = pp[previous, 0] - x, pp[previous, 1] - y, pp[previous, 2] - z
                d2 = dx * dx + dy * dy + dz * dz
                if d2 < r2:
                    best, best_k = d2, previous
            best, best_k = _kd_nearest(x, y, z, pp, box_lo, box_hi, start, stop, child, best, best_k, pending)
            previous = n
            if best_k < n and best < r2:
                dist[line * dims[2] + k] = np.sqrt(best)
                index[line * dims[2] + k] = order[best_k]
                previous = best_k
    return dist, index


@njit(parallel=True, cache=True)
def patch_agreement(p_WL, R_WL, p_LC, n_L, p, n_p, origin, dims, start, cell, radius, tolerance):
    """(K,) the mean cost of a contact patch moved to each of K link poses p_WL (K, 3), R_WL (K, 3, 3):
    the patch's points p_LC (m, 3) and outward normals n_L (m, 3) (link frame) each find the
    object's point p (n, 3) nearest them within `radius` (a grid as in nearest_within); a point
    costs (1 - n . n') / (2 tolerance) where that point's normal n' (n_p) is within the tolerance
    (1 - n . n' <= tolerance), 1 otherwise."""
    K = p_WL.shape[0]
    m = p_LC.shape[0]
    n = p.shape[0]
    out = np.empty(K)
    for i in prange(K):
        R = R_WL[i]
        acc = 0.0
        for a in range(m):
            x = R[0, 0] * p_LC[a, 0] + R[0, 1] * p_LC[a, 1] + R[0, 2] * p_LC[a, 2] + p_WL[i, 0]
            y = R[1, 0] * p_LC[a, 0] + R[1, 1] * p_LC[a, 1] + R[1, 2] * p_LC[a, 2] + p_WL[i, 1]
            z = R[2, 0] * p_LC[a, 0] + R[2, 1] * p_LC[a, 1] + R[2, 2] * p_LC[a, 2] + p_WL[i, 2]
            _, k = _nearest(x, y, z, p, origin, dims, start, cell, radius)
            cost = 1.0
            if k < n:
                mismatch = 1.0
                for c in range(3):
                    mismatch -= (R[c, 0] * n_L[a, 0] + R[c, 1] * n_L[a, 1] + R[c, 2] * n_L[a, 2]) * n_p[k, c]
                if mismatch <= tolerance:
                    cost = mismatch / (2.0 * tolerance)
            acc += cost
        out[i] = acc / m
    return out


@njit(parallel=True, cache=True)
def curvature_draw(r_f, r_model, sigma_r, log_w, cut2, u):
    """For each feature's curvatures r_f (n, 2): (the model kernel drawn (n,) int, the log of the sum
    (n,)) of the terms log_w_j - |(r_f - r_j) / sigma_r|^2 / 2 over model kernels r_model (J, 2)
    within the cut-off (|.|^2 <= cut2), a kernel j drawn with probability proportional to its term
    by inverse transform of the uniform u (n,). Each feature needs at least one kernel in range."""
    n = r_f.shape[0]
    J = r_model.shape[0]
    D = r_model.shape[1]
    chosen = np.empty(n, np.int64)
    log_total = np.empty(n)
    for i in prange(n):
        logk = np.empty(J)
        peak = -np.inf
        for j in range(J):
            d2 = 0.0
            for k in range(D):
                z = (r_f[i, k] - r_model[j, k]) / sigma_r[k]
                d2 += z * z
            v = log_w[j] - 0.5 * d2 if d2 <= cut2 else -np.inf
            logk[j] = v
            if v > peak:
                peak = v
        total = 0.0
        for j in range(J):
            logk[j] = np.exp(logk[j] - peak)
            total += logk[j]
        # The first kernel whose cumulative share reaches u (the last one at worst).
        acc = 0.0
        pick = J - 1
        for j in range(J):
            acc += logk[j]
            if acc / total >= u[i]:
                pick = j
                break
        chosen[i] = pick
        log_total[i] = peak + np.log(total)
    return chosen, log_total


@njit(cache=True)
def vmf_draw(mu, kappa, rng):
    """(n, 4) one von Mises-Fisher draw on S^3 about each row of mu (n, 4) (kappa > 0), by Wood's
    (1994) rejection sampler, then the sign flipped at random: the draws of pipeline.density's
    numpy sampler, in its order (every pending row's beta, then their uniforms, per round; then the
    normals, then the signs), so that a Generator gives the same samples."""
    n, p = mu.shape
    b = (-2.0 * kappa + np.sqrt(4.0 * kappa * kappa + (p - 1.0) ** 2)) / (p - 1.0)
    x0 = (1.0 - b) / (1.0 + b)
    c = kappa * x0 + (p - 1.0) * np.log(1.0 - x0 * x0)
    w = np.empty(n)
    todo = np.arange(n)
    while todo.shape[0] > 0:
        m = todo.shape[0]
        z = np.empty(m)
        for i in range(m):
            z[i] = rng.beta((p - 1.0) / 2.0, (p - 1.0) / 2.0)
        u = np.empty(m)
        for i in range(m):
            u[i] = rng.random()
        left = 0
        for i in range(m):
            ww = (1.0 - (1.0 + b) * z[i]) / (1.0 - (1.0 - b) * z[i])
            if kappa * ww + (p - 1.0) * np.log(1.0 - x0 * ww) - c >= np.log(u[i]):
                w[todo[i]] = ww
            else:
                todo[left] = todo[i]
                left += 1
        todo = todo[:left].copy()
    v = np.empty((n, p))
    for i in range(n):
        for j in range(p):
            v[i, j] = rng.standard_normal()
    out = np.empty((n, p))
    for i in range(n):
        dot = 0.0
        for j in range(p):
            dot += v[i, j] * mu[i, j]
        norm = 0.0
        for j in range(p):
            v[i, j] -= dot * mu[i, j]
            norm += v[i, j] * v[i, j]
        norm = np.sqrt(norm)
        s = np.sqrt(max(1.0 - w[i] * w[i], 0.0))
        for j in range(p):
            out[i, j] = w[i] * mu[i, j] + s * v[i, j] / norm
    for i in range(n):
        if not rng.random() < 0.5:
            for j in range(p):
                out[i, j] = -out[i, j]
    return out


@njit(cache=True)
def perturb_batch(X_WH, q, step_p, kappa, step_joints, lower, upper, rng):
    """(X_WH (n, 4, 4), q (n, D)): one annealing proposal per candidate, the wrist moved by step_p
    times a standard normal (m), turned in the world frame by a vMF(kappa) draw about the identity,
    the joints moved by step_joints times a standard normal and clipped to [lower, upper]. The draws
    in pipeline.optimise.perturb's order (positions, the turn's, joints), from the Generator rng."""
    n, D = q.shape
    dp = np.empty((n, 3))
    for i in range(n):
        for a in range(3):
            dp[i, a] = rng.standard_normal()
    identity = np.zeros((n, 4))
    identity[:, 3] = 1.0
    dq = vmf_draw(identity, kappa, rng)
    X = X_WH.copy()
    q_new = np.empty((n, D))
    for i in range(n):
        x, y, z, w = dq[i, 0], dq[i, 1], dq[i, 2], dq[i, 3]
        R = np.empty((3, 3))
        R[0, 0] = 1 - 2 * (y * y + z * z)
        R[0, 1] = 2 * (x * y - z * w)
        R[0, 2] = 2 * (x * z + y * w)
        R[1, 0] = 2 * (x * y + z * w)
        R[1, 1] = 1 - 2 * (x * x + z * z)
        R[1, 2] = 2 * (y * z - x * w)
        R[2, 0] = 2 * (x * z - y * w)
        R[2, 1] = 2 * (y * z + x * w)
        R[2, 2] = 1 - 2 * (x * x + y * y)
        for r in range(3):
            for c in range(3):
                X[i, r, c] = R[r, 0] * X_WH[i, 0, c] + R[r, 1] * X_WH[i, 1, c] + R[r, 2] * X_WH[i, 2, c]
            X[i, r, 3] = X_WH[i, r, 3] + step_p * dp[i, r]
    for i in range(n):
        for j in range(D):
            q_new[i, j] = min(max(q[i, j] + step_joints * rng.standard_normal(), lower[j]), upper[j])
    return X, q_new
