"""The convex decomposition (CoACD) of a watertight mesh, in a child process with a time limit:
what the physics collides with, so a mug's inside or a handle's hole stays open."""

import ctypes
import math
import multiprocessing
import os
import signal
import sys
import time

import numpy as np
import trimesh

from pipeline.errors import UserError
from pipeline.objects.model import Decomposition

# CoACD is native code that can abort the whole process (measured: std::length_error on a textured
# household scan, exit 134) or run for minutes: it runs in a child process with this time limit (s),
# and on a crash or a time-out once more with the coarser, faster FALLBACK settings; when that fails
# too the object is refused with the reason, and the process goes on.
COACD_TIMEOUT_S = 300.0


FALLBACK = Decomposition(threshold=0.08, max_parts=16, preprocess_resolution=30, mcts_iterations=60, mcts_nodes=12)


def _end_with_parent(parent_pid: int, timeout_s: float) -> None:
    """Makes this child end when its parent does, and at the latest a little after the time limit.
    The parent enforces the limit, but a parent that is killed (a Ray worker killed midway, kill -9
    of a batch) enforces nothing: measured, its CoACD child ran on at a full core."""
    if sys.platform.startswith("linux"):
        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        if os.getppid() != parent_pid:  # the parent died before the call above
            os._exit(1)
    if hasattr(signal, "alarm"):
        # SIGALRM's default action ends the process, even inside CoACD's native code.
        signal.alarm(math.ceil(timeout_s) + 10)


def _coacd_child(conn, vertices, faces, s: Decomposition, parent_pid: int, timeout_s: float) -> None:
    _end_with_parent(parent_pid, timeout_s)
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(vertices, faces),
        threshold=s.threshold,
        max_convex_hull=s.max_parts,
        preprocess_resolution=s.preprocess_resolution,
        mcts_iterations=s.mcts_iterations,
        mcts_nodes=s.mcts_nodes,
        mcts_max_depth=s.mcts_max_depth,
        seed=s.seed,
    )
    conn.send([(np.asarray(v, float), np.asarray(f, np.int64)) for v, f in parts])
    conn.close()


def _coacd_isolated(vertices, faces, s: Decomposition, timeout_s: float):
    """(parts [(vertices, faces)], None) from CoACD in a child process, or (None, why it failed)."""

    # "spawn": the parent holds Drake's and BLAS's threads, which a forked child must not inherit.
    ctx = multiprocessing.get_context("spawn")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_coacd_child, args=(send, vertices, faces, s, os.getpid(), timeout_s), daemon=True)
    child.start()
    send.close()
    parts, why = None, None
    try:
        if receive.poll(timeout_s):
            parts = receive.recv()
        else:
            why = f"timed out after {timeout_s:.0f} s"
    except (EOFError, OSError):
        pass
    child.join(5.0)
    if child.is_alive():
        child.kill()
        child.join()
    if parts is None and why is None:
        why = f"crashed (exit code {child.exitcode})"
    return parts, why


def decompose(mesh, settings: Decomposition | None = None, timeout_s: float = COACD_TIMEOUT_S) -> tuple[list, float]:
    """Returns (convex parts as trimeshes, seconds taken) of a watertight mesh, by CoACD in a child
    process (settings, then FALLBACK on a crash or a time-out); UserError when both fail."""
    s = settings or Decomposition()
    t0 = time.perf_counter()
    vertices, faces = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    parts, why = _coacd_isolated(vertices, faces, s, timeout_s)
    if parts is None:
        print(f"convex decomposition: CoACD {why}; trying coarser settings", file=sys.stderr, flush=True)
        parts, why_again = _coacd_isolated(vertices, faces, FALLBACK, timeout_s)
        if parts is None:
            raise UserError(f"convex decomposition failed: CoACD {why}, and with coarser settings {why_again}")
    hulls = []
    for v, f in parts:
        # CoACD can return a sliver of 3 points: no volume, and no hull to take.
        if len(np.unique(np.round(v, 9), axis=0)) < 4:
            continue
        try:
            hull = trimesh.Trimesh(v, f).convex_hull
        except Exception:  # noqa: BLE001 - qhull's error on a flat part
            continue
        if hull.volume > 1e-12:
            hulls.append(hull)
    return hulls, time.perf_counter() - t0
