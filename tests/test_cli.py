"""The command line as a new user meets it: README commands that must run, output paths refused
before any work starts (one line on stderr, exit code 2)."""

import json

import pytest

from pipeline.cli import main


def test_bench_fk_runs_without_naming_a_hand(capsys):
    # The README's `make bench-fk` runs it bare: the scenario's hand.
    assert main(["bench-fk", "--n", "20", "--n-drake", "5", "--repeats", "1", "--json", "-"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["hand"] == "dlr_hit_2" and r["max_abs_error"] < 1e-9


@pytest.mark.parametrize("case", ["under a file", "a folder", "replace and out"])
def test_record_refuses_an_output_it_cannot_write_before_it_simulates(case, tmp_path, capsys, monkeypatch):
    import pipeline.demonstration as demonstration

    def no_simulation(*a, **k):
        raise AssertionError("recorded before the output path was checked")

    monkeypatch.setattr(demonstration, "record", no_simulation)
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    args = {
        "under a file": ["--out", str(blocker / "new.yaml")],
        "a folder": ["--out", str(tmp_path)],
        "replace and out": ["--out", str(tmp_path / "new.yaml"), "--replace"],
    }[case]
    assert main(["record", "--demo", "rim-water_glass", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


@pytest.mark.slow
def test_record_writes_into_the_working_directory_by_default(tmp_path, monkeypatch, capsys):
    """Without --out a recording is a new file here; the library's own file is left as it was."""
    from pipeline.demonstration import demo_path, load_demonstration

    library = demo_path("rim-water_glass", "dlr_hit_2")
    before = library.read_bytes()
    monkeypatch.chdir(tmp_path)
    assert main(["record", "--demo", "rim-water_glass"]) == 0
    out = tmp_path / "rim-water_glass.yaml"
    assert str(out.name) in capsys.readouterr().out
    assert load_demonstration(str(out), "dlr_hit_2").name == "rim-water_glass"
    assert library.read_bytes() == before


@pytest.mark.parametrize(
    "argv",
    [
        ["evaluate", "--seeds", "0"],
        ["evaluate", "--seeds", "-2"],
        ["evaluate", "--verify", "-1"],
        ["plan", "--demo", "rim-water_glass", "--object", "tea_cup_1", "--out", "p.json", "--candidates", "0"],
        ["plan", "--demo", "rim-water_glass", "--object", "tea_cup_1", "--out", "p.json", "--candidates", "-5"],
        ["demo", "--seed", "-1"],
        ["inspect", "--demo", "rim-water_glass", "--object", "tea_cup_1", "--port", "70000"],
        ["evaluate", "--seeds", "three"],
    ],
)
def test_counts_that_make_no_sense_are_refused_in_one_line(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and argv[-2] in err, err
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(
    "hand_args, says",
    [
        (["--demo", "rim-water_glass", "--hand", "nohand"], "unknown hand 'nohand'"),
        (["--demo", "rim-water_glass", "--hand", "models/hands/dlr_hit_2.yaml"], "installed hand's id"),
        (
            ["--demo", "models/demonstrations/dlr_hit_2/rim-water_glass.yaml", "--hand", "allegro"],
            "is of hand dlr_hit_2",
        ),
    ],
)
def test_a_hand_that_is_not_the_demonstrations_is_refused_before_any_work(hand_args, says, tmp_path, capsys):
    from pipeline.paths import models_dir

    args = [a.replace("models/", f"{models_dir()}/") for a in hand_args]
    assert main(["learn", *args, "--out", str(tmp_path / "model")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and says in err, err
    assert not any(tmp_path.iterdir())


def test_a_demonstration_file_brings_its_own_hand(tmp_path, capsys):
    from pipeline.paths import models_dir

    demo = models_dir() / "demonstrations" / "allegro" / "power-coke_bottle.yaml"
    assert main(["learn", "--demo", str(demo), "--out", str(tmp_path / "model")]) == 0
    assert json.loads((tmp_path / "model" / "model.json").read_text())["hand"] == "allegro"


def _ply(path, points, header_count=None):
    n = len(points) if header_count is None else header_count
    props = "".join(f"property float {axis}\n" for axis in "xyz")
    head = f"ply\nformat ascii 1.0\nelement vertex {n}\n{props}end_header\n"
    path.write_text(head + "".join(f"{x} {y} {z}\n" for x, y, z in points))
    return path


@pytest.mark.parametrize("case", ["identical points", "a line", "truncated"])
def test_a_cloud_with_no_surface_or_a_truncated_file_is_refused_in_one_line(case, tmp_path, capsys):
    import numpy as np

    t = np.linspace(0.0, 0.1, 300)[:, None]
    cloud = {
        "identical points": lambda p: _ply(p, np.tile([[0.5, 0.0, 0.05]], (500, 1))),
        "a line": lambda p: _ply(p, np.hstack([0.5 + t, 0 * t, 0.05 + 0 * t])),
        "truncated": lambda p: _ply(p, np.random.default_rng(0).normal(0.0, 0.03, (5, 3)) + [0.5, 0, 0.05], 200),
    }[case](tmp_path / "cloud.ply")
    out = tmp_path / "plan.json"
    assert main(["plan", "--demo", "rim-water_glass", "--cloud", str(cloud), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert len(err.splitlines()) == 1, err
    assert ("truncated: its header says 200 points, the file holds 5" in err) == (case == "truncated"), err
    assert "Open3D" not in captured.out
    assert not out.exists()


@pytest.mark.parametrize("faces", ["collinear", "a flat square"])
def test_a_mesh_without_thickness_is_refused_in_one_line(faces, tmp_path, capsys):
    v = {"collinear": "v 0 0 0\nv 0.05 0 0\nv 0.1 0 0\nv 0.15 0 0\nf 1 2 3\nf 2 3 4\n",
         "a flat square": "v 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0\nf 1 2 3\nf 1 3 4\n"}[faces]  # fmt: skip
    mesh = tmp_path / f"{faces.replace(' ', '_')}.obj"
    mesh.write_text(v)
    assert main(["object", str(mesh)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "flat or a line" in err, err


def test_demos_lists_each_hands_library(capsys):
    from pipeline.demonstration import available_demos

    assert main(["demos", "--json", "-"]) == 0
    rows = json.loads(capsys.readouterr().out)
    for hand in ("dlr_hit_2", "dlr_hand_2", "allegro"):
        names = [r["name"] for r in rows if r["hand"] == hand]
        assert names == available_demos(hand) and names
    # One default per grasp type and hand.
    defaults = [(r["hand"], r["grasp_type"]) for r in rows if r["default_for_type"]]
    assert len(defaults) == len(set(defaults)) and ("dlr_hit_2", "rim") in defaults


@pytest.mark.parametrize(
    "argv",
    [
        ["evaluate", "--demo", "rim-water_glass", "--object", "tea_cup_1", "--json", "{file}/out.json"],
        ["evaluate", "--demo", "rim-water_glass", "--object", "tea_cup_1", "--json", "{folder}"],
        ["plan", "--demo", "rim-water_glass", "--object", "tea_cup_1", "--out", "{file}/plan.json"],
        ["learn", "--demo", "rim-water_glass", "--out", "{file}"],
        ["demo", "--out", "{file}/results"],
        ["inspect", "--demo", "rim-water_glass", "--object", "tea_cup_1", "--html", "{folder}"],
        ["bench", "--json", "{file}/bench.json"],
    ],
)
def test_an_output_path_that_cannot_be_written_is_refused_before_the_work(argv, tmp_path, capsys, monkeypatch):
    import pipeline.evaluate as evaluate

    monkeypatch.setattr(evaluate, "run_trial_detailed", lambda *a, **k: pytest.fail("ran before checking the path"))
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    folder = tmp_path / "a_folder"
    folder.mkdir()
    args = [a.format(file=blocker, folder=folder) for a in argv]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "grasp-transfer: error:" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file", "a_folder"] and not any(folder.iterdir())


@pytest.mark.slow
def test_evaluate_writes_each_trial_as_it_finishes(tmp_path, monkeypatch):
    """An evaluation stopped after its first trial (Ctrl-C) keeps that trial in its --json file."""
    import pipeline.cli as cli

    real = cli._print_progress

    def stop_after_one(quiet):
        report = real(quiet)

        def progress(done, total, t):
            report(done, total, t)
            raise KeyboardInterrupt

        return progress

    monkeypatch.setattr(cli, "_print_progress", stop_after_one)
    out = tmp_path / "trials.json"
    argv = ["evaluate", "--demo", "rim-water_glass", "--object", "water_glass", "--seeds", "2", "--method", "baseline"]
    assert main([*argv, "--json", str(out)]) == 130
    doc = json.loads(out.read_text())
    assert doc["complete"] is False and len(doc["trials"]) == 1 and doc["summary"]["trials"] == 1


def test_json_is_a_file_or_standard_output_everywhere_and_the_bare_flag_is_deprecated(tmp_path, capsys):
    out = tmp_path / "hands.json"
    assert main(["hands", "--json", str(out)]) == 0
    written = json.loads(out.read_text())
    assert {h["id"] for h in written} >= {"dlr_hit_2", "dlr_hand_2", "allegro"}
    capsys.readouterr()
    assert main(["hands", "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out) == written
    assert main(["hands", "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out) == written and "deprecated" in captured.err


def test_a_millimetre_mesh_takes_scale_and_mass_or_density_on_every_command(tmp_path, capsys, monkeypatch):
    import trimesh

    monkeypatch.setenv("GRASP_TRANSFER_CACHE", str(tmp_path / "cache"))
    mesh = tmp_path / "box_mm.obj"
    trimesh.creation.box([60.0, 45.0, 30.0]).export(mesh)
    assert main(["object", str(mesh), "--scale", "0.001", "--mass", "0.3", "--json", "-"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["mass_kg"] == pytest.approx(0.3) and max(row["extents_m"]) == pytest.approx(0.06)
    assert row["user_mesh"] == {"scale": 0.001, "mass_kg": 0.3, "density": 500.0}
    assert main(["object", str(mesh), "--scale", "0.001", "--density", "1000", "--json", "-"]) == 0
    assert json.loads(capsys.readouterr().out)["mass_kg"] == pytest.approx(0.081, rel=1e-3)
    from pipeline.cli import build_parser

    for command in (["evaluate", "--demo", "x", "--object", str(mesh)], ["inspect", "--demo", "x", "--object", "y"],
                    ["batch", "--demo", "x", "--objects", "y", "--out", "z"], ["plan", "--demo", "x", "--object", "y",
                    "--out", "p.json"]):  # fmt: skip
        args = build_parser().parse_args([*command, "--scale", "0.001", "--mass", "0.2"])
        assert (args.scale, args.mass) == (0.001, 0.2)


def test_the_bundled_protocols_are_data_with_demonstrations_and_objects_that_exist():
    from pipeline.demonstration import available_demos
    from pipeline.evaluate import available_protocols, load_protocol
    from pipeline.objects import bundled_ids, ycb_urls

    assert available_protocols() == ["demo", "experiment1", "experiment2", "experiment3"]
    known = set(bundled_ids()) | set(ycb_urls())
    for name in available_protocols():
        protocol = load_protocol(name)
        assert protocol.rows and protocol.description
        for demo, objects, hand in protocol.pairs:
            assert demo in available_demos(hand), (name, hand, demo)
            assert objects and set(objects) <= known, (name, objects)
    assert load_protocol("experiment2").partial and load_protocol("experiment3").train_partial


@pytest.mark.parametrize(
    "text, says",
    [
        ("rows: [{hand: dlr_hit_2, demo: rim-water_glass, objects: [tea_cup_1]}]\ncolour: red\n", "malformed protocol"),
        ("rows: []\n", "every row needs a hand and a demo"),
        (None, "unknown protocol 'experiment9'"),
    ],
)
def test_a_bad_protocol_is_refused_in_one_line(text, says, tmp_path, capsys):
    if text is None:
        arg = "experiment9"
    else:
        arg = str(tmp_path / "mine.yaml")
        (tmp_path / "mine.yaml").write_text(text)
    assert main(["evaluate", "--protocol", arg, "--seeds", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and len(err.splitlines()) == 1, err
