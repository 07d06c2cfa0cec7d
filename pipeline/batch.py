"""Planning and evaluation across many objects on Ray: one task per object, results that survive crashes.

A batch learns the demonstration once (in the driver) and runs one Ray task per object: load it,
compute its features and query densities, optimise, refine (collision queries, IK) and simulate:
pipeline.evaluate.run_trial's transfer trial. Without an address Ray is started here, on this
machine, with every server bound to 127.0.0.1; with --address the tasks go to that cluster.

Results: each finished task's row is written by the driver, as it arrives, to its own Parquet file
under OUT/results/ (written to a temporary name, then renamed: a file is whole or absent). The
folder reads as one table (pyarrow.dataset, or read_results for one row per object, the latest).
A crash of the driver or of a worker loses only what had not finished; rerunning the command skips
every object with a result; retry_errors reruns those whose result is an error, and the new row
replaces the old one. An object that raises, or whose worker dies twice, becomes a row with its error.
"""

import glob
import hashlib
import importlib
import json
import os
import resource
import socket
import tempfile
import time
import uuid
import zlib
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from pipeline.demonstration import load_demonstration
from pipeline.errors import UserError
from pipeline.evaluate import run_trial
from pipeline.files import write_text_atomically
from pipeline.learn import learn
from pipeline.library import AUTO, learn_library
from pipeline.random_objects import write_random_objects
from pipeline.scenario import load_scenario

# Files a batch takes from a folder: the mesh and model formats load_object reads.
OBJECT_SUFFIXES = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf", ".sdf")

# The columns of a result row, with their pyarrow types (made lazily: pyarrow is imported late).
COLUMNS = (
    ("object", "string"),
    ("demo", "string"),
    ("hand", "string"),
    ("seed", "int64"),
    ("success", "bool_"),
    ("failure_mode", "string"),
    ("lift_m", "float64"),
    ("plan_s", "float64"),
    ("refine_s", "float64"),
    ("sim_s", "float64"),
    ("error", "string"),
    ("rest_pose", "int64"),
    ("yaw_deg", "float64"),
    ("fingers", "string"),
    ("partial", "bool_"),
    # The judge's physics of the trial, the verification's time and verdict, and the disturbance
    # pushes (of 6) the lifted object survived.
    ("object_friction", "float64"),
    ("mass_scale", "float64"),
    ("verify_s", "float64"),
    ("verified", "bool_"),
    ("verify_score", "float64"),
    # Planning rounds run (1, and one more each time the checks left nothing to execute).
    ("plans", "int64"),
    ("disturbances_survived", "int64"),
    # The first line of the simulation's error when it failed during the pushes (the lift's verdict
    # stands, the pushes from that one on count as lost); null when it did not.
    ("disturbance_error", "string"),
    # With --demo auto (the hand's whole library): the demonstration whose grasp was executed.
    ("chosen_demo", "string"),
    ("worker_pid", "int64"),
    ("worker_node", "string"),
    # The worker process's peak resident memory so far, MiB (getrusage's ru_maxrss).
    ("worker_peak_rss_mb", "float64"),
    ("task_s", "float64"),
    # Unix time (s) when the driver wrote the row: the latest row of an object is its result.
    ("finished_at", "float64"),
    # SHA-256 of the object file when it ran: a file changed since is run again.
    ("object_sha256", "string"),
)

# What makes a batch's results that batch's (OUT/batch.json): a rerun into the same OUT with any of
# these different is refused, naming the difference, instead of reporting the old run's results.
DEFINITION_KEYS = ("demo", "hand", "partial", "scenario_sha256")


def _require(module: str):
    """Imports an optional dependency of batches, or says how to install it (UserError)."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise UserError(f"batches need {module.split('.')[0]}: pip install 'grasp-transfer[batch]'") from None


def _schema():
    pa = _require("pyarrow")

    return pa.schema([(name, getattr(pa, kind)()) for name, kind in COLUMNS])


def find_objects(spec: str) -> list[str]:
    """Returns the object files of a folder (its OBJECT_SUFFIXES files, sorted) or of a glob
    pattern (sorted), as absolute paths. Raises UserError when there are none."""
    path = Path(spec)
    if path.is_dir():
        files = sorted(p for p in path.iterdir() if p.is_file() and p.suffix.lower() in OBJECT_SUFFIXES)
    else:
        files = sorted(Path(p) for p in glob.glob(spec, recursive=True) if Path(p).is_file())
    if not files:
        kind = "folder" if path.is_dir() else "pattern"
        raise UserError(f"--objects {spec}: no object files in that {kind} ({', '.join(OBJECT_SUFFIXES)})")
    return [str(p.resolve()) for p in files]


def object_seed(scenario_seed: int, object_id: str) -> int:
    """The trial seed of an object: fixed by the scenario's seed and the object's name, so that a
    rerun (or another worker) gives the object the same resting pose, turn and planner draws."""
    return (int(scenario_seed) * 1_000_003 + zlib.crc32(object_id.encode())) % 2**31


class ResultStore:
    """OUT/results/: one Parquet file per written row, appended, never edited in place."""

    def __init__(self, out: Path):
        self.folder = Path(out) / "results"
        self.folder.mkdir(parents=True, exist_ok=True)

    def files(self) -> list[Path]:
        return sorted(self.folder.glob("*.parquet"))

    def write(self, row: dict) -> Path:
        """Writes one row (COLUMNS; missing ones null) as a new file; returns its path."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        row = {name: row.get(name) for name, _ in COLUMNS}
        table = pa.Table.from_pylist([row], schema=_schema())
        name = f"{time.time_ns():020d}-{os.getpid()}-{uuid.uuid4().hex[:8]}.parquet"
        tmp = self.folder / f".{name}.tmp"
        try:
            pq.write_table(table, tmp)
            with open(tmp, "rb") as f:
                os.fsync(f.fileno())
            os.replace(tmp, self.folder / name)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        return self.folder / name

    def read_all(self):
        """Every row ever written (older rows of a retried object included), as a pyarrow Table."""
        import pyarrow.dataset as ds

        if not self.files():
            return _schema().empty_table()
        return ds.dataset(str(self.folder), format="parquet", schema=_schema()).to_table()

    def latest(self) -> dict:
        """{object: (its latest row as a dict, [every file holding a row of it])}."""
        import pyarrow.parquet as pq

        rows = {}
        for path in self.files():
            for row in pq.read_table(path, schema=_schema()).to_pylist():
                rows.setdefault(row["object"], []).append((row["finished_at"], str(path), row))
        out = {}
        for obj, entries in rows.items():
            entries.sort(key=lambda e: (e[0], e[1]))
            out[obj] = (entries[-1][2], [Path(e[1]) for e in entries])
        return out

    def replace(self, row: dict, older: list[Path]) -> None:
        """Writes a retried object's new row, then removes the files of its older rows (a crash in
        between leaves both; read_results keeps the latest)."""
        self.write(row)
        for path in older:
            path.unlink(missing_ok=True)


def read_results(out: Path):
    """The batch's results as one pyarrow Table: one row per object, its latest, in object order."""
    import pyarrow as pa

    latest = ResultStore(out).latest()
    rows = [latest[k][0] for k in sorted(latest)]
    return pa.Table.from_pylist(rows, schema=_schema())


def _one_line(e: BaseException) -> str:
    text = str(e).strip()
    return f"{type(e).__name__}: {text.splitlines()[0] if text else ''}".rstrip(": ")


def run_object(scenario_yaml: str, learned, demo, object_id: str, seed: int, partial: bool) -> dict:
    """One object's transfer trial (the body of a Ray task): a result row. learned: a LearnedModel,
    or a library's [LibraryModel] (demo None). An exception of the pipeline is caught into the row's
    `error`; only the death of the process escapes."""
    t0 = time.perf_counter()
    library = learned if demo is None else None
    row = {"object": object_id, "demo": _demo_name(demo), "hand": _hand_of(learned), "seed": seed, "partial": partial}
    try:
        scenario = load_scenario(text=scenario_yaml)
        # Ray already runs a trial on each core: a verification worker beside each would only
        # compete with them (pipeline.verify, VerifyConfig.workers).
        scenario.planning.verify.workers = 0
        t = run_trial(
            scenario, None if library else learned, demo, object_id, seed, "transfer", partial=partial, library=library
        )
        row.update(
            success=bool(t.success),
            failure_mode=t.failure_mode,
            lift_m=float(t.lift_m),
            plan_s=float(t.plan_s),
            refine_s=float(t.refine_s),
            sim_s=float(t.sim_s),
            rest_pose=int(t.rest_pose),
            yaw_deg=float(t.yaw_deg),
            fingers=",".join(t.fingers),
            object_friction=float(t.object_friction),
            mass_scale=float(t.mass_scale),
            verify_s=float(t.verify_s),
            verified=t.verified,
            verify_score=t.verify_score,
            plans=int(t.plans),
            disturbances_survived=t.disturbances_survived,
            disturbance_error=t.disturbance_error,
            chosen_demo=t.chosen_demo,
        )
    except Exception as e:  # noqa: BLE001 - a batch records every failure of an object and goes on
        row.update(success=False, failure_mode="error", error=_one_line(e))
    row.update(
        worker_pid=os.getpid(),
        worker_node=socket.gethostname(),
        worker_peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        task_s=time.perf_counter() - t0,
    )
    return row


def _demo_name(demo) -> str:
    return AUTO if demo is None else demo.name


def _hand_of(learned) -> str:
    return learned[0].learned.hand_id if isinstance(learned, list) else learned.hand_id


# Process titles of the agents a local Ray starts beside its raylet. When the driver is killed
# (kill -9) they outlive it, re-parented to init, until they notice the raylet is gone (measured:
# 65-110 s); the next local start ends them at once.
_RAY_AGENTS = ("ray::DashboardAgent", "ray::RuntimeEnvAgent")


def end_orphaned_ray_agents() -> int:
    """Kills this user's Ray agents whose raylet is gone (their parent, init or a subreaper, is not
    a raylet); a running Ray's agents, children of its raylet, are left alone. Returns how many."""
    import psutil

    # psutil caches the Process of each PID between calls, and skips (without yielding) a PID that
    # was reused since: in a long-lived process (a test session that spawns thousands of processes
    # on a 32768-PID system) a new orphan can sit on a recycled PID and go unseen.
    psutil.process_iter.cache_clear()
    ended = 0
    for proc in psutil.process_iter(["name", "cmdline", "uids"]):
        try:
            title = " ".join(proc.info["cmdline"] or [proc.info["name"] or ""])
            if proc.info["uids"].real != os.getuid() or not title.startswith(_RAY_AGENTS):
                continue
            parent = proc.parent()
            if parent is None or "raylet" not in " ".join(parent.cmdline() or [parent.name()]):
                proc.kill()
                ended += 1
        except (psutil.Error, AttributeError):
            continue
    return ended


def start_ray(address: str | None, workers: int | None):
    """Connects to the cluster at `address`, or starts a local Ray of `workers` CPUs (default: all)
    whose servers listen on 127.0.0.1 only, without the dashboard. Returns the ray module."""
    if address is None:
        # Ray binds its servers to the node's address; off-cluster mode (this variable, read when
        # ray is imported) makes that address 127.0.0.1, so nothing listens on another interface.
        os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    ray = _require("ray")

    # Each task is one CPU: the compiled scorer runs one thread per task, not one per core per task.
    runtime_env = {"env_vars": {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}}
    for name in ("DRAKE_MODELS_DIR", "GRASP_TRANSFER_CACHE"):
        if os.environ.get(name):
            runtime_env["env_vars"][name] = os.environ[name]
    if address is None:
        end_orphaned_ray_agents()
    try:
        if address is None:
            ray.init(
                num_cpus=workers or os.cpu_count(),
                include_dashboard=False,
                dashboard_host="127.0.0.1",
                _node_ip_address="127.0.0.1",
                object_store_memory=256 * 1024**2,
                log_to_driver=False,
                runtime_env=runtime_env,
                configure_logging=False,
            )
        else:
            ray.init(address=address, runtime_env=runtime_env, log_to_driver=False, configure_logging=False)
    except (ConnectionError, ValueError, RuntimeError) as e:
        raise UserError(f"cannot start or reach Ray{' at ' + address if address else ''}: {e}") from None
    if address is None:
        # (The variable above is read when ray is first imported; if something imported ray before
        # us, the node could have taken another address: then stop rather than listen on it.)
        gcs = ray.get_runtime_context().gcs_address
        if not gcs.startswith("127.0.0.1:"):
            ray.shutdown()
            raise UserError(f"the local Ray took the address {gcs}, not 127.0.0.1; start the batch in a fresh process")
    return ray


def file_sha256(path: str) -> str | None:
    """The SHA-256 of an object file's content (None for a bundled id or a URL)."""
    p = Path(path)
    return hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None


def plan_batch(objects: list[str], store: ResultStore, retry_errors: bool) -> tuple[list[str], dict]:
    """(the objects to run, {rerun object: the files of its older rows, removed once its new row is
    written}). An object with a result is skipped, unless its file changed since (its content hash),
    or retry_errors and its result is an error."""
    latest = store.latest()
    todo, older = [], {}
    for obj in objects:
        if obj not in latest:
            todo.append(obj)
            continue
        row = latest[obj][0]
        changed = row.get("object_sha256") != file_sha256(obj)
        if changed or (retry_errors and row["error"] is not None):
            todo.append(obj)
            older[obj] = latest[obj][1]
    return todo, older


def check_definition(out: Path, definition: dict) -> None:
    """Writes OUT/batch.json (the batch's definition) on a first run; on a rerun, raises UserError
    (one line) when this run's definition differs from the one OUT holds."""
    path = Path(out) / "batch.json"
    if path.is_file():
        held = json.loads(path.read_text())
        diff = [k for k in DEFINITION_KEYS if held.get(k) != definition.get(k)]
        if diff:
            said = "; ".join(f"{k} {held.get(k)!r} there, {definition.get(k)!r} here" for k in diff)
            raise UserError(f"{out} holds another batch's results ({said}): give another --out")
        return
    if any(Path(out, "results").glob("*.parquet")):
        raise UserError(f"{out} holds results of a batch with no batch.json (an older version): give another --out")
    write_text_atomically(path, json.dumps(definition, indent=1) + "\n")


def run_batch(
    scenario,
    demo_name: str,
    objects: list[str],
    out: Path,
    address: str | None = None,
    workers: int | None = None,
    partial: bool = False,
    retry_errors: bool = False,
    progress=None,
    max_in_flight: int | None = None,
    stage=None,
) -> dict:
    """Runs the objects' transfer trials on Ray; returns a summary {objects, skipped, ran, succeeded,
    failed, errors, startup_s (learning and starting Ray), seconds (the trials, from the first
    submitted to the last finished), total_s, objects_per_min (over `seconds`),
    peak_rss_mb_per_worker}.

    scenario.hand is the hand. progress: called with (done, total, successes, failures, per_min)
    when the trials start and after each result. stage: called with a line as each stage before the
    trials begins (learning, starting Ray). max_in_flight: tasks submitted at once (default: 2 per CPU), so that a
    dataset of thousands never floods the scheduler.
    """
    t_start = time.perf_counter()
    say = stage or (lambda line: None)

    scenario_yaml = yaml_dump_typed(scenario)
    check_definition(
        out,
        {
            "demo": demo_name,
            "hand": scenario.hand,
            "partial": bool(partial),
            "scenario_sha256": hashlib.sha256(scenario_yaml.encode()).hexdigest(),
        },
    )
    store = ResultStore(out)
    todo, older = plan_batch(objects, store, retry_errors)
    summary = {"objects": len(objects), "skipped": len(objects) - len(todo), "ran": 0, "succeeded": 0}
    summary.update(failed=0, errors=0, startup_s=0.0, seconds=0.0, total_s=0.0, objects_per_min=0.0)
    summary["peak_rss_mb_per_worker"] = {}
    if not todo:
        return summary
    say(f"batch: learning {demo_name} ({len(todo)} of {len(objects)} objects to run)")
    if demo_name == AUTO:
        demo, learned = None, learn_library(scenario.hand, scenario)
    else:
        demo = load_demonstration(demo_name, scenario.hand)
        learned = learn(demo, scenario, partial=False)
    say("batch: starting Ray" if address is None else f"batch: connecting to Ray at {address}")
    t_ray = time.perf_counter()
    ray = start_ray(address, workers)
    cpus = int(ray.cluster_resources().get("CPU", 1))
    say(f"batch: Ray up in {time.perf_counter() - t_ray:.0f} s ({cpus} CPUs); running the trials")
    try:
        task = ray.remote(num_cpus=1, max_retries=1)(run_object)
        learned_ref, demo_ref = ray.put(learned), ray.put(demo)
        limit = max_in_flight or 2 * cpus
        queue = list(todo)
        pending = {}
        t0 = time.perf_counter()
        summary["startup_s"] = t0 - t_start
        if progress is not None:
            progress(summary["skipped"], len(objects), 0, 0, 0.0)

        def submit():
            while queue and len(pending) < limit:
                obj = queue.pop(0)
                seed = object_seed(scenario.seed, obj)
                # The file's hash as it was submitted: the row says what ran.
                ref = task.remote(scenario_yaml, learned_ref, demo_ref, obj, seed, partial)
                pending[ref] = (obj, seed, file_sha256(obj))

        submit()
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                obj, seed, sha = pending.pop(ref)
                try:
                    row = ray.get(ref)
                except Exception as e:  # noqa: BLE001 - the worker died (twice) or Ray failed the task
                    row = {"object": obj, "demo": _demo_name(demo), "hand": _hand_of(learned), "seed": seed}
                    row.update(success=False, failure_mode="error", error=_one_line(e))
                    row.update(partial=partial)
                row["finished_at"] = time.time()
                row["object_sha256"] = sha
                if obj in older:
                    store.replace(row, older.pop(obj))
                else:
                    store.write(row)
                summary["ran"] += 1
                if row.get("success"):
                    summary["succeeded"] += 1
                elif row.get("error"):
                    summary["errors"] += 1
                else:
                    summary["failed"] += 1
                if row.get("worker_pid") is not None:
                    key = f"{row.get('worker_node')}:{row['worker_pid']}"
                    peak = summary["peak_rss_mb_per_worker"]
                    peak[key] = max(peak.get(key, 0.0), float(row["worker_peak_rss_mb"]))
                elapsed = time.perf_counter() - t0
                summary["seconds"] = elapsed
                summary["total_s"] = time.perf_counter() - t_start
                summary["objects_per_min"] = 60.0 * summary["ran"] / max(elapsed, 1e-9)
                if progress is not None:
                    done = summary["skipped"] + summary["ran"]
                    bad = summary["failed"] + summary["errors"]
                    progress(done, len(objects), summary["succeeded"], bad, summary["objects_per_min"])
            submit()
    finally:
        ray.shutdown()
    return summary


def benchmark(scenario, demo_name: str, count: int = 24, workers=(1, 2), seed: int = 0, folder: Path | None = None):
    """Throughput of the same batch with each number of local workers, side by side in one run:
    `count` random objects (pipeline.random_objects, `seed`), a fresh results folder and a cold
    object cache per run (so that no run reuses another's decompositions). Returns
    [{workers, objects, seconds, objects_per_min, succeeded, errors, peak_rss_mb_per_worker}, ...]."""
    root = Path(folder or tempfile.mkdtemp(prefix="grasp-transfer-bench-batch-"))
    objects = [str(p.resolve()) for p in write_random_objects(root / "objects", count, seed)]
    cache = os.environ.get("GRASP_TRANSFER_CACHE")
    rows = []
    try:
        for n in workers:
            os.environ["GRASP_TRANSFER_CACHE"] = str(root / f"cache-{n}")
            t0 = time.perf_counter()
            s = run_batch(scenario, demo_name, objects, root / f"out-{n}", workers=n)
            wall = time.perf_counter() - t0
            rows.append(
                {
                    "workers": n,
                    "objects": s["ran"],
                    "seconds": wall,
                    "objects_per_min": 60.0 * s["ran"] / wall,
                    "succeeded": s["succeeded"],
                    "errors": s["errors"],
                    "peak_rss_mb_per_worker": s["peak_rss_mb_per_worker"],
                }
            )
    finally:
        if cache is None:
            os.environ.pop("GRASP_TRANSFER_CACHE", None)
        else:
            os.environ["GRASP_TRANSFER_CACHE"] = cache
    return rows
