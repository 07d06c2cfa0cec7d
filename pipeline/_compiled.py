"""Compiled inner loops (numba) for the transfer's hot path: a density evaluated at many poses.

Kernels are bucketed in a uniform grid of cells as wide as the position cut-off, so a query visits
the 27 cells around it and nothing else; the log-sum-exp is accumulated in one pass.
"""

import numpy as np
from numba import njit, prange


def build_grid(p: np.ndarray, cell: float):
    """Returns (origin (3,), dims (3,) int, start (n_cells + 1,) int, order (L,) int) of a grid of
    kernels at positions p (L, 3) with cells of size `cell`."""
    origin = p.min(axis=0) - 1e-9
    idx = np.floor((p - origin) / cell).astype(np.int64)
    dims = idx.max(axis=0) + 1
    flat = (idx[:, 0] * dims[1] + idx[:, 1]) * dims[2] + idx[:, 2]
    order = np.argsort(flat, kind="stable")
    counts = np.bincount(flat, minlength=int(np.prod(dims)))
    start = np.zeros(len(counts) + 1, np.int64)
    np.cumsum(counts, out=start[1:])
    return origin, dims.astype(np.int64), start, order.astype(np.int64)


@njit(inline="always", cache=True)
def _cell(x, origin, cell):
    """The grid cell (integer indices) of point x (3,)."""
    return (
        int(np.floor((x[0] - origin[0]) / cell)),
        int(np.floor((x[1] - origin[1]) / cell)),
        int(np.floor((x[2] - origin[2]) / cell)),
    )


@njit(parallel=True, fastmath=True, cache=True)
def score_pose_grid(p, q, origin, cell, dims, start, order, kp, kq, log_w, inv_two_var, cut2, kappa, log_const):
    """log sum_j w_j N(p | p_j) Theta(q | q_j) for each query (p (n, 3), q (n, 4)); -inf if none in range."""
    n = p.shape[0]
    out = np.empty(n)
    for i in prange(n):
        cx, cy, cz = _cell(p[i], origin, cell)
        peak = -np.inf
        acc = 0.0
        for ax in range(cx - 1, cx + 2):
            if ax < 0 or ax >= dims[0]:
                continue
            for ay in range(cy - 1, cy + 2):
                if ay < 0 or ay >= dims[1]:
                    continue
                for az in range(cz - 1, cz + 2):
                    if az < 0 or az >= dims[2]:
                        continue
                    c = (ax * dims[1] + ay) * dims[2] + az
                    for s in range(start[c], start[c + 1]):
                        k = order[s]
                        dx = p[i, 0] - kp[k, 0]
                        dy = p[i, 1] - kp[k, 1]
                        dz = p[i, 2] - kp[k, 2]
                        d2 = dx * dx + dy * dy + dz * dz
                        if d2 > cut2:
                            continue
                        t = q[i, 0] * kq[k, 0] + q[i, 1] * kq[k, 1] + q[i, 2] * kq[k, 2] + q[i, 3] * kq[k, 3]
                        a = kappa * abs(t)
                        lk = log_w[k] - d2 * inv_two_var + a + np.log1p(np.exp(-2.0 * a))
                        if lk > peak:
                            acc = acc * np.exp(peak - lk) + 1.0
                            peak = lk
                        else:
                            acc += np.exp(lk - peak)
        out[i] = peak + np.log(acc) + log_const if acc > 0.0 else -np.inf
    return out


@njit(parallel=True, fastmath=True, cache=True)
def probe_depths(c, r, origin, cell, dims, start, order, pts, nrm, margin):
    """Penetration depth of spheres (centres c (m, 3), radii r (m,)) into a cloud with outward
    normals: r minus the signed distance along the nearest point's normal, where that point is
    within r + margin of the centre; 0 otherwise. The grid's cells may be smaller than that reach:
    each sphere visits the cells its reach spans."""
    m = c.shape[0]
    out = np.zeros(m)
    for i in prange(m):
        reach = r[i] + margin
        span = int(np.ceil(reach / cell))
        cx, cy, cz = _cell(c[i], origin, cell)
        best = reach * reach
        best_k = -1
        for ax in range(max(cx - span, 0), min(cx + span + 1, dims[0])):
            for ay in range(max(cy - span, 0), min(cy + span + 1, dims[1])):
                for az in range(max(cz - span, 0), min(cz + span + 1, dims[2])):
                    cc = (ax * dims[1] + ay) * dims[2] + az
                    for s in range(start[cc], start[cc + 1]):
                        k = order[s]
                        dx = c[i, 0] - pts[k, 0]
                        dy = c[i, 1] - pts[k, 1]
                        dz = c[i, 2] - pts[k, 2]
                        d2 = dx * dx + dy * dy + dz * dz
                        if d2 < best:
                            best = d2
                            best_k = k
        if best_k >= 0:
            k = best_k
            signed = (
                (c[i, 0] - pts[k, 0]) * nrm[k, 0]
                + (c[i, 1] - pts[k, 1]) * nrm[k, 1]
                + (c[i, 2] - pts[k, 2]) * nrm[k, 2]
            )
            d = r[i] - signed
            if d > 0.0:
                out[i] = d
    return out
