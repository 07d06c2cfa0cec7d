"""Batches on Ray (issue 10): the result store, resuming, and a batch that loses a worker and its driver."""

import ipaddress
import os
import signal
import subprocess
import sys
import time

import psutil
import pytest

from pipeline.batch import COLUMNS, ResultStore, find_objects, object_seed, plan_batch, read_results
from pipeline.errors import UserError
from pipeline.random_objects import KINDS, random_object, write_random_objects

# One worker runs the Ray tests in turn under pytest-xdist (`make test`): one local cluster at a time.
pytestmark = pytest.mark.xdist_group("ray")

SMALL = "{planning: {optimise: {candidates: 60, initial_samples: 600, steps: 40}, query: {n_kernels: 2000}}}"


def _row(obj, **kw):
    return {"object": obj, "demo": "d", "hand": "h", "seed": 1, "success": False, "finished_at": time.time(), **kw}


def test_store_reads_as_one_table_and_a_retry_replaces_the_row(tmp_path):
    store = ResultStore(tmp_path)
    store.write(_row("a", success=True, lift_m=0.25))
    store.write(_row("b", failure_mode="error", error="UserError: empty mesh"))
    store.write(_row("c", failure_mode="slipped in lift"))
    todo, older = plan_batch(["a", "b", "c", "d"], store, retry_errors=False)
    assert todo == ["d"] and older == {}
    todo, older = plan_batch(["a", "b", "c", "d"], store, retry_errors=True)
    assert todo == ["b", "d"] and list(older) == ["b"]
    store.replace(_row("b", success=True, lift_m=0.3), older["b"])
    table = read_results(tmp_path)
    assert table.column("object").to_pylist() == ["a", "b", "c"]
    assert table.column("success").to_pylist() == [True, True, False]
    assert store.read_all().num_rows == 3  # the errored row's file is gone
    assert not list((tmp_path / "results").glob(".*"))  # no temporary file left


def test_latest_row_wins_when_a_crash_left_two(tmp_path):
    store = ResultStore(tmp_path)
    store.write(_row("a", error="RuntimeError: x", finished_at=1.0))
    store.write(_row("a", success=True, finished_at=2.0))
    assert read_results(tmp_path).column("success").to_pylist() == [True]


def test_rows_keep_the_pushes_error_and_rows_from_before_that_column_still_read(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    store = ResultStore(tmp_path)
    store.write(_row("a", success=True, disturbances_survived=2, disturbance_error="RuntimeError: SAP failed"))
    # A row a batch wrote before the column existed: the same table less that column.
    old = [(n, getattr(pa, k)()) for n, k in COLUMNS if n != "disturbance_error"]
    table = pa.Table.from_pylist([_row("b", success=True)], schema=pa.schema(old))
    pq.write_table(table, store.folder / "0-old.parquet")
    rows = {r["object"]: r for r in read_results(tmp_path).to_pylist()}
    assert rows["a"]["disturbance_error"] == "RuntimeError: SAP failed" and rows["a"]["disturbances_survived"] == 2
    assert rows["b"]["success"] and rows["b"]["disturbance_error"] is None
    assert store.read_all().num_rows == 2


def test_objects_from_a_folder_or_a_pattern(tmp_path):
    write_random_objects(tmp_path, 3, seed=4)
    (tmp_path / "notes.txt").write_text("not an object")
    by_folder = find_objects(str(tmp_path))
    assert len(by_folder) == 3 and all(p.endswith(".obj") for p in by_folder)
    assert find_objects(str(tmp_path / "*_0001.obj")) == [by_folder[1]]
    with pytest.raises(UserError, match="no object files"):
        find_objects(str(tmp_path / "*.stl"))
    assert object_seed(0, by_folder[0]) == object_seed(0, by_folder[0]) != object_seed(1, by_folder[0])


def test_random_objects_are_graspable_sizes_and_repeatable():
    import numpy as np

    for kind in KINDS:
        _, params, mesh = random_object(np.random.default_rng(3), kind)
        assert mesh.is_watertight, kind
        assert 0.02 <= min(mesh.extents[:2]) and max(mesh.extents) <= 0.23, (kind, mesh.extents)
        assert abs(mesh.bounds[0, 2]) < 1e-9
    a = random_object(np.random.default_rng(5))
    b = random_object(np.random.default_rng(5))
    assert a[0] == b[0] and a[1] == b[1]


def _batch(out, objects, *extra):
    cmd = [sys.executable, "-m", "pipeline.cli", "batch", "--demo", "power-coke_bottle", "--objects", str(objects)]
    # Without verification or replans: the test is of Ray's recovery, and each object takes a third
    # of the time (on 2 cores, beside another test worker, two results once took over 300 s).
    cmd += ["--out", str(out), "--workers", "2", "--scenario-text", SMALL, "--verify", "0", "--replans", "0", *extra]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def _tree(pid):
    try:
        p = psutil.Process(pid)
        return [p, *p.children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def _loopback(ip: str) -> bool:
    a = ipaddress.ip_address(ip)
    return (a.ipv4_mapped or a).is_loopback if a.version == 6 else a.is_loopback


def _wait_for(predicate, timeout):
    t0 = time.time()
    while time.time() - t0 < timeout:
        found = predicate()
        if found:
            return found
        time.sleep(0.2)
    raise AssertionError(f"not within {timeout} s")


@pytest.mark.slow
def test_batch_loses_a_worker_and_its_driver_and_ends_with_one_result_per_object(tmp_path):
    """A real local Ray: a task's worker is killed midway (Ray reruns the task), a broken mesh is
    recorded as an error, the driver is killed after the first results; the rerun finishes the rest
    and keeps what was written; --retry-errors reruns only the error. Ray listens on 127.0.0.1 only."""
    objects = tmp_path / "objects"
    write_random_objects(objects, 5, seed=11)
    (objects / "broken.obj").write_text("this is not a mesh\n")
    expected = set(find_objects(str(objects)))
    out = tmp_path / "out"

    # 1. Kill one task's worker process as soon as one runs; meanwhile check what Ray listens on.
    proc = _batch(out, objects)
    try:

        def running_task():
            found = []
            for p in _tree(proc.pid):
                try:  # a process may end (or linger as a zombie) while it is looked at
                    if p.is_running() and "ray::run_object" in " ".join(p.cmdline()):
                        found.append(p)
                except psutil.Error:
                    pass
            return found

        (victim, *_) = _wait_for(running_task, 120)
        listening = set()
        for p in _tree(proc.pid):
            try:
                listening |= {c.laddr.ip for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}
            except psutil.Error:
                pass
        assert listening and all(_loopback(ip) for ip in listening), listening
        victim.kill()
        # 2. Kill the driver (and its Ray) once two results are on disk.
        _wait_for(lambda: len(list((out / "results").glob("*.parquet"))) >= 2, 480)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    written = {p.name for p in (out / "results").glob("*.parquet")}
    first = read_results(out).to_pylist()
    assert 2 <= len(first) < len(expected), "the driver was to die midway"

    # 3. Rerun: the finished results are kept as they were, the rest is done.
    rerun = _batch(out, objects)
    stdout, stderr = rerun.communicate(timeout=600)
    assert rerun.returncode == 0, stderr
    assert f"{len(first)} had a result" in stdout, stdout
    assert written <= {p.name for p in (out / "results").glob("*.parquet")}
    rows = read_results(out).to_pylist()
    assert {r["object"] for r in rows} == expected and len(rows) == len(expected)
    assert ResultStore(out).read_all().num_rows == len(expected)  # exactly one row per object
    broken = [r for r in rows if r["object"].endswith("broken.obj")]
    assert broken[0]["error"].startswith("UserError") and not broken[0]["success"]
    for r in rows:
        if r["error"] is None:
            assert r["failure_mode"] is None or r["failure_mode"] != "error"
            assert r["plan_s"] > 0 and r["worker_peak_rss_mb"] > 100

    # 4. --retry-errors reruns the broken mesh alone; one row per object still.
    retry = _batch(out, objects, "--retry-errors")
    stdout, stderr = retry.communicate(timeout=600)
    assert retry.returncode == 0, stderr
    assert f"{len(expected) - 1} had a result, 1 ran" in stdout, stdout
    table = ResultStore(out).read_all()
    assert table.num_rows == len(expected) and sorted(table.column("object").to_pylist()) == sorted(expected)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--objects", "/no/such/folder/*.obj"], "no object files"),
        (["--objects", "{objects}", "--demo", "no_such_demo"], "no_such_demo"),
        (["--objects", "{objects}", "--workers", "0"], "--workers"),
    ],
)
def test_batch_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, needle):
    write_random_objects(tmp_path / "objects", 1)
    args = [a.replace("{objects}", str(tmp_path / "objects")) for a in args]
    if "--demo" not in args:
        args += ["--demo", "power-coke_bottle"]
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, "-m", "pipeline.cli", "batch", *args, "--out", str(out)], capture_output=True, text=True
    )
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], r.stderr
    assert not out.exists()


def test_a_rerun_with_another_definition_is_refused_and_a_changed_file_runs_again(tmp_path):
    from pipeline.batch import check_definition, file_sha256

    first = {"demo": "power-coke_bottle", "hand": "dlr_hit_2", "partial": False, "scenario_sha256": "abc"}
    check_definition(tmp_path, first)
    check_definition(tmp_path, dict(first))  # the same batch resumes
    with pytest.raises(UserError) as e:
        check_definition(tmp_path, dict(first, demo="rim-water_glass", partial=True))
    message = str(e.value)
    assert "\n" not in message and "'power-coke_bottle' there, 'rim-water_glass' here" in message
    assert "partial" in message and "hand" not in message

    mesh = tmp_path / "box.obj"
    mesh.write_text("v 0 0 0\n")
    store = ResultStore(tmp_path)
    store.write(_row(str(mesh), success=True, object_sha256=file_sha256(str(mesh))))
    assert plan_batch([str(mesh)], store, retry_errors=False)[0] == []
    mesh.write_text("v 0 0 1\n")  # the file changed since its row was written
    todo, older = plan_batch([str(mesh)], store, retry_errors=False)
    assert todo == [str(mesh)] and list(older) == [str(mesh)]


def test_an_orphan_on_a_recycled_pid_is_ended_too():
    """psutil caches a Process per PID between process_iter calls and skips a PID it finds reused;
    in a long session (a test run spawns thousands of processes on 32768 PIDs) an orphan can land
    on a recycled PID. Here the cache holds the PID's previous owner."""
    from pipeline.batch import end_orphaned_ray_agents

    if not hasattr(psutil, "_pmap"):
        pytest.skip("this psutil keeps no process cache")
    orphan = subprocess.Popen(["bash", "-c", 'exec -a "ray::DashboardAgent" sleep 300'])
    try:
        _wait_for(lambda: "ray::DashboardAgent" in " ".join(psutil.Process(orphan.pid).cmdline()), 10)
        previous = psutil.Process(orphan.pid)
        previous._create_time = previous.create_time() - 1000.0
        previous._ident = (previous.pid, previous._create_time)
        psutil._pmap[orphan.pid] = previous
        assert end_orphaned_ray_agents() >= 1
        assert orphan.wait(timeout=10) == -signal.SIGKILL
    finally:
        if orphan.poll() is None:
            orphan.kill()


def test_a_new_local_ray_ends_the_agents_a_killed_driver_left():
    """After kill -9 of a driver, Ray's agents outlive it for a minute or two (measured 65-110 s);
    starting a local Ray ends any whose raylet is gone, and only those."""
    from pipeline.batch import end_orphaned_ray_agents

    orphan = subprocess.Popen(["bash", "-c", 'exec -a "ray::DashboardAgent" sleep 300'])
    other = subprocess.Popen(["bash", "-c", 'exec -a "not-ray" sleep 300'])
    try:
        _wait_for(lambda: "ray::DashboardAgent" in " ".join(psutil.Process(orphan.pid).cmdline()), 10)
        assert end_orphaned_ray_agents() >= 1
        assert orphan.wait(timeout=10) == -signal.SIGKILL
        assert other.poll() is None
    finally:
        for p in (orphan, other):
            if p.poll() is None:
                p.kill()
