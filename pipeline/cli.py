"""The grasp-transfer command line.

Every subcommand that runs the pipeline takes --scenario FILE (a typed scenario YAML) and
--scenario-text YAML (laid over it), as Drake's own tools do. Bad input gives a one-line error and
exit code 2, never a traceback.
"""

import argparse
import dataclasses
import json
import logging
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from pipeline.batch import benchmark, find_objects, read_results, run_batch
from pipeline.bench import run_benchmark, run_library_benchmark
from pipeline.demonstration import (
    available_demos,
    demo_dir,
    demo_path,
    execute_demonstration,
    load_demonstration,
    record,
    save_demonstration,
)
from pipeline.errors import UserError
from pipeline.evaluate import METHODS, available_protocols, check_objects, load_protocol, run_trials, summary, tables
from pipeline.files import check_writable, write_text_atomically
from pipeline.hand import available, load_hand
from pipeline.kinematics import benchmark_fk
from pipeline.learn import learn, load, save
from pipeline.library import AUTO, learn_library, library_to_json, plan_library
from pipeline.meshcat_server import start_meshcat
from pipeline.objects import bundled_ids, describe, load_object, ycb_urls
from pipeline.plan import object_pose, plan, to_json
from pipeline.progress import ProgressBar, bar
from pipeline.random_objects import write_random_objects
from pipeline.scenario import load_scenario
from pipeline.scene import scenario_arm_id
from pipeline.scripted import run_scripted_grasp
from pipeline.sensing import load_cloud, perceive
from pipeline.visualise import InteractiveRecorder, inspect, serve_inspection


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line on stderr (exit code 2), like every other bad input."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _at_least(minimum: int):
    """An argparse type: an integer no smaller than `minimum`."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be at least {minimum}, not {value}")
        return value

    parse.__name__ = f"integer >= {minimum}"
    return parse


COUNT = _at_least(1)
SEED = _at_least(0)


def _port(text: str) -> int:
    value = _at_least(1)(text)
    if value > 65535:
        raise argparse.ArgumentTypeError(f"not a port: {value}")
    return value


_BARE_JSON = "\0stdout"


def _add_json_arg(p: argparse.ArgumentParser, what: str) -> None:
    """--json FILE, one convention for every command: FILE, or '-' for standard output (the human
    text then goes nowhere, so the output parses). A bare --json is the old spelling of '--json -'."""
    p.add_argument(
        "--json", nargs="?", const=_BARE_JSON, metavar="FILE", help=f"write {what} as JSON to FILE ('-': stdout)"
    )


def _resolve_json(args) -> None:
    """Before any work: a bare --json becomes '-' (with a deprecation line); a FILE must be writable."""
    if args.json == _BARE_JSON:
        print("grasp-transfer: --json without FILE is deprecated; use --json - for standard output", file=sys.stderr)
        args.json = "-"
    if args.json and args.json != "-":
        check_writable(Path(args.json), "--json")


def _emit_json(args, doc) -> bool:
    """Writes doc where --json says; True when that was standard output (print nothing else then)."""
    if not args.json:
        return False
    text = json.dumps(doc, indent=2) + "\n"
    if args.json == "-":
        sys.stdout.write(text)
        return True
    write_text_atomically(Path(args.json), text)
    return False


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number, not {text}")
    return value


def _add_user_mesh_args(p: argparse.ArgumentParser) -> None:
    """--scale, --mass, --density: how a user's mesh file becomes an object (the scenario's user_mesh)."""
    p.add_argument("--scale", type=_positive_float, help="factor from a mesh file's units to metres (mm: 0.001)")
    p.add_argument("--mass", type=_positive_float, metavar="KG", help="a mesh file's mass (default: from --density)")
    p.add_argument(
        "--density", type=_positive_float, metavar="KG_PER_M3",
        help="density that gives a mesh file its mass from its volume (default: the scenario's, 500)",
    )  # fmt: skip


def _add_scenario_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", metavar="FILE", help="scenario YAML (default: models/scenarios/default.yaml)")
    p.add_argument("--scenario-text", metavar="YAML", help="YAML laid over the scenario, e.g. '{seed: 3}'")


def _scenario(args):
    """The scenario of --scenario and --scenario-text; --hand, where a command has it, picks the hand."""
    scenario = load_scenario(args.scenario, args.scenario_text)
    hand = getattr(args, "hand", None)
    if hand:
        if hand.endswith((".yaml", ".yml")) or "/" in hand or "://" in hand:
            raise UserError(
                f"--hand takes an installed hand's id ({', '.join(available('hands'))}), not a file: a new hand's "
                "description goes in models/hands/<id>.yaml"
            )
        load_hand(hand)  # an unknown id: "unknown hand ... (known: ...)"
        scenario.hand = hand
    elif str(getattr(args, "demo", None) or "").endswith((".yaml", ".yml")):
        # A demonstration file names its hand: without --hand, that hand is the one used.

        scenario.hand = load_demonstration(args.demo).hand
    if getattr(args, "verify", None) is not None:
        scenario.planning.verify.candidates = args.verify
    if getattr(args, "replans", None) is not None:
        scenario.planning.verify.replans = args.replans
    for flag, field in (("scale", "scale"), ("mass", "mass_kg"), ("density", "density")):
        if getattr(args, flag, None) is not None:
            setattr(scenario.user_mesh, field, getattr(args, flag))
    return scenario


def _add_verify_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--verify", type=_at_least(0), metavar="K",
        help="simulate the K best feasible candidates on the object as perceived and execute the first that holds "
        "(default: the scenario's, 5; 0: execute the best feasible candidate as it is)",
    )  # fmt: skip
    p.add_argument(
        "--replans", type=_at_least(0), metavar="R",
        help="plan again on the same cloud, up to R times, when a plan leaves nothing to execute (no feasible "
        "candidate, or none of the K that holds; default: the scenario's, 3; 0: one plan)",
    )  # fmt: skip


def cmd_demos(args) -> int:
    if args.hand:
        load_hand(args.hand)
    rows = []
    for hand_id in [args.hand] if args.hand else available("hands"):
        defaults_file = demo_dir(hand_id) / "defaults.yaml"
        defaults = (yaml.safe_load(defaults_file.read_text()) or {}) if defaults_file.is_file() else {}
        for name in available_demos(hand_id):
            d = load_demonstration(name, hand_id)
            rows.append(
                {
                    "hand": hand_id,
                    "name": d.name,
                    "grasp_type": d.grasp_type,
                    "object": d.object.id,
                    "grip_fingers": list(d.grip_fingers),
                    "default_for_type": defaults.get(d.grasp_type) == d.name,
                    "file": str(demo_dir(hand_id) / f"{name}.yaml"),
                }
            )
    if _emit_json(args, rows):
        return 0
    for r in rows:
        default = " (the type's default)" if r["default_for_type"] else ""
        grip = ", ".join(r["grip_fingers"])
        print(f"{r['hand']:<11} {r['name']:<28} {r['grasp_type']:<14} on {r['object']:<16} grip: {grip}{default}")
    return 0


def cmd_hands(args) -> int:
    rows = []
    for hand_id in available("hands"):
        h = load_hand(hand_id)
        rows.append(
            {
                "id": h.id,
                "name": h.name,
                "model_url": h.model_url,
                "arm": h.arm,
                "links": len(h.links),
                "actuated_joints": h.n_actuated,
                "coupled_joints": len(h.coupled_joints),
                "fingers": [f.name for f in h.fingers],
            }
        )
    if not _emit_json(args, rows):
        for r in rows:
            print(
                f"{r['id']:<12} {r['name']}  ({r['links']} links, {r['actuated_joints']} actuated, on {r['arm']}, "
                f"{r['model_url']})"
            )
    return 0


def cmd_objects(args) -> int:
    rows = [describe(i) for i in bundled_ids()]
    for url in ycb_urls():
        try:
            rows.append(describe(url))
        except UserError as e:
            rows.append({"id": url, "kind": "ycb", "name": "", "extents_m": None, "mass_kg": None, "error": str(e)})
    if _emit_json(args, rows):
        return 0
    for r in rows:
        if r["extents_m"] is None:
            print(f"{r['id']:<52} unavailable: {r['error']}")
            continue
        size = " x ".join(f"{x * 100:.1f}" for x in r["extents_m"])
        print(f"{r['id']:<52} {r['kind']:<8} {size + ' cm':<22} {r['mass_kg']:.3f} kg  {r['name']}")
    density = _scenario(args).user_mesh.density
    print(f"and any mesh file: its mass from --mass KG, else its volume x --density (default {density:g} kg/m^3)")
    return 0


def cmd_object(args) -> int:
    scenario = _scenario(args)
    t0 = time.perf_counter()
    m = load_object(args.object, **scenario.user_mesh.options(), simulation=scenario.simulation)
    row = {
        "id": m.id,
        "source": m.source,
        "name": m.name,
        "mass_kg": m.mass,
        "extents_m": [float(x) for x in m.extents],
        "parts": len(m.parts),
        "decomposition_s": m.decomposition_s,
        "rest_poses": len(m.rest_poses),
        "sdf": str(m.sdf_path),
        "prepared_s": round(time.perf_counter() - t0, 2),
    }
    if Path(args.object).is_file() and Path(args.object).suffix.lower() not in (".sdf", ".urdf"):
        # A user's mesh: how it became this object (its mass from --mass, else volume x density).
        row["user_mesh"] = dataclasses.asdict(scenario.user_mesh)
    if not _emit_json(args, row):
        size = " x ".join(f"{x * 100:.1f}" for x in row["extents_m"])
        parts = f"{len(m.parts)} convex part{'s' if len(m.parts) != 1 else ''}"
        poses = f"{len(m.rest_poses)} resting pose{'s' if len(m.rest_poses) != 1 else ''}"
        print(f"{m.id}: {size} cm, {m.mass:.3f} kg, {parts}, {poses}")
        print(f"  physics model: {m.sdf_path}")
    return 0


def cmd_learn(args) -> int:
    scenario = _scenario(args)
    check_writable(Path(args.out), "--out", folder=True)
    demo = load_demonstration(args.demo, scenario.hand)
    model = learn(demo, scenario)
    save(model, Path(args.out))
    if not args.quiet:
        print(f"learned {demo.name} ({demo.grasp_type}) on {demo.object.id} in {model.meta['learn_s']:.2f} s")
        print(f"  {model.meta['features']} surface features; contact models (kernels per link):")
        for name, k in model.kernels_per_link().items():
            print(f"    {name:<18} {k}")
        if model.meta["links_without_model"]:
            print(f"  no model (too few points near): {', '.join(model.meta['links_without_model'])}")
        print(f"wrote {args.out}")
    return 0


def cmd_record(args) -> int:
    scenario = _scenario(args)
    demo = load_demonstration(args.demo, scenario.hand)
    # A recording goes where --out says, by default a new file in the working directory; only
    # --replace writes over the demonstration's own file (the installed library's included).
    if args.replace and args.out:
        raise UserError("--replace writes over the demonstration's own file; give --out or --replace, not both")
    if args.replace:
        out = demo_path(args.demo, scenario.hand)
    else:
        out = Path(args.out) if args.out else Path(f"{demo.name}.yaml")
    check_writable(out, "--out")
    if args.interactive:
        InteractiveRecorder(demo, scenario, start_meshcat(args.port), out).run()
        return 0
    recorded, execution = record(demo, scenario)
    check = execute_demonstration(recorded, scenario).result
    if not check.success and not args.force:
        print(
            f"not saved: executing the recorded demonstration lifted the object {check.lift_m:.3f} m "
            f"(fingers: {', '.join(check.fingers_in_contact) or 'none'}); --force saves it anyway"
        )
        return 1
    save_demonstration(recorded, out)
    moved_m, moved_deg = recorded.object_motion
    travel = ", ".join(f"{f} {r:.2f}" for f, r in recorded.closing_travel(load_hand(recorded.hand)).items())
    print(
        f"recorded {recorded.name}: the object moved {1000 * moved_m:.1f} mm and {moved_deg:.1f} degrees while the "
        f"fingers closed on it ({travel} rad from the pre-shape); executed, the object ends {check.lift_m:.3f} m "
        f"up; wrote {out}"
    )
    return 0


def cmd_plan(args) -> int:
    scenario = _scenario(args)
    check_writable(Path(args.out), "--out")
    if args.candidates is not None:
        scenario.planning.optimise = scenario.planning.optimise.with_candidates(args.candidates)
    seed = scenario.seed if args.seed is None else args.seed
    if bool(args.object) == bool(args.cloud):
        raise UserError("plan needs --object OBJ or --cloud FILE (one of them)")
    rng = np.random.default_rng(seed)
    # The object (or the cloud) is checked before the model is learned, so bad input fails fast.
    p = n = obj = None
    if args.cloud:
        p, n = load_cloud(args.cloud)
        X_WO = np.eye(4)
    else:
        obj = load_object(args.object, **scenario.user_mesh.options(), simulation=scenario.simulation)
        X_WO = object_pose(obj, scenario.planning)
    if not args.model and args.demo in (None, AUTO):
        return _plan_library(args, scenario, obj if not args.cloud else None, X_WO, p, n, rng, seed)
    if args.model:
        learned = load(Path(args.model))
    else:
        learned = learn(load_demonstration(args.demo, scenario.hand), scenario, partial=args.train_partial)
    hand = load_hand(learned.hand_id)
    if not args.cloud:
        p, n = perceive(obj, X_WO, rng, args.partial, scenario.sensing, scenario.planning.cloud_spacing)

    result = plan(learned, p, n, scenario, rng, progress=bar(args.quiet))
    meta = {
        "object": args.object or args.cloud,
        "demo": learned.demo_name,
        "hand": hand.id,
        "seed": seed,
        "X_WO": X_WO.tolist(),
    }
    doc = to_json(result, hand, meta)
    write_text_atomically(Path(args.out), json.dumps(doc, indent=1) + "\n")
    if not args.quiet:
        t = result.timings
        print(
            f"{learned.demo_name} on {args.object or args.cloud}: {len(result.scores)} candidates, "
            f"{len(result.clusters)} clusters; "
            f"features {t['features_s']:.2f} s, query {t['query_s']:.2f} s, optimise {t['optimise_s']:.2f} s, "
            f"cluster {t['cluster_s']:.2f} s"
        )
        for c in doc["clusters"][:10]:
            p_WH = np.asarray(c["X_WH"])[:3, 3]
            where = np.round(p_WH, 3).tolist()
            print(f"  #{c['rank']:<3} score {c['score']:8.2f}  members {c['members']:<4} wrist at {where}")
        print(f"wrote {args.out}")
    return 0


def _plan_library(args, scenario, obj, X_WO, p, n, rng, seed) -> int:
    """`plan` with the hand's whole library: one ranked list across grasp types."""
    models = learn_library(scenario.hand, scenario, partial=args.train_partial)
    hand = load_hand(scenario.hand)
    if obj is not None:
        p, n = perceive(obj, X_WO, rng, args.partial, scenario.sensing, scenario.planning.cloud_spacing)
    result = plan_library(models, p, n, scenario, rng, progress=bar(args.quiet))
    meta = {"object": args.object or args.cloud, "demo": AUTO, "hand": hand.id, "seed": seed, "X_WO": X_WO.tolist()}
    doc = library_to_json(result, hand, meta)
    write_text_atomically(Path(args.out), json.dumps(doc, indent=1) + "\n")
    if not args.quiet:
        total = sum(v for k, v in result.timings.items())
        print(
            f"library of {hand.id} ({len(models)} demonstrations) on {args.object or args.cloud}: "
            f"{len(result.ranking)} clusters in {total:.1f} s"
        )
        print("\n".join(result.explain()))
        for c in doc["clusters"][:10]:
            where = np.round(np.asarray(c["X_WH"])[:3, 3], 3).tolist()
            print(
                f"  #{c['rank']:<3} {c['demo']:<28} normalised {c['normalised_score']:7.2f}  "
                f"tier {c['tier']}  wrist at {where}"
            )
        print(f"wrote {args.out}")
    return 0


def cmd_bench(args) -> int:
    scenario = _scenario(args)
    r = run_benchmark(scenario, repeats=args.repeats)
    if args.library:
        r.update(run_library_benchmark(scenario))
    if _emit_json(args, r):
        return 0
    s = r["settings"]
    print(
        f"{s['demo']} -> {s['object']}: {s['candidates']} candidates x {s['steps']} steps, "
        f"{s['kernels_per_link']} kernels x {s['links']} links (median of {s['repeats']})"
    )
    print(f"  features          {r['features_s']:8.3f} s")
    print(f"  query densities   {r['query_s']:8.3f} s")
    print(f"  optimise (1000)   {r['optimise_1000_s']:8.3f} s   target 1.0 s")
    print(f"  cluster           {r['cluster_s']:8.3f} s")
    print(f"  per-candidate loop over Drake / batched: {r['naive_over_vectorised']:.1f} x")
    one_plan = r["query_s"] + r["optimise_1000_s"] + r["cluster_s"]
    print(f"  one plan (query + optimise + cluster) {one_plan:6.3f} s   target 1.0 s")
    if args.library:
        print(f"library of {r['library_hand']} ({len(r['library_per_demo_s'])} demonstrations; plan, hold assessment):")
        for name, sec in r["library_per_demo_s"].items():
            print(f"  {name:<28} {sec:8.3f} s")
        for o, v in r["library_objects"].items():
            total = v["plan_s"] + v["refine_s"]
            print(f"  {o:<28} {total:8.3f} s (refinement {v['refine_s']:.2f} s), chose {v['chosen']}")
        print(f"  whole library per object {r['library_s']:8.3f} s (median, refinement included)   target 5.0 s")
    return 0


def cmd_bench_fk(args) -> int:
    hand = load_hand(_scenario(args).hand)
    r = benchmark_fk(hand, n=args.n, n_drake=args.n_drake, repeats=args.repeats)
    if not _emit_json(args, r):
        print(f"hand {r['hand']}: {r['bodies']} bodies, n = {r['n']} configurations, median of {args.repeats} runs")
        print(f"  vectorised FK          {r['vectorised_configs_per_s']:12.0f} configs/s")
        print(f"  Drake loop (Calc...)   {r['drake_loop_configs_per_s']:12.0f} configs/s")
        print(f"  ratio                  {r['ratio']:12.1f} x   (max |difference| {r['max_abs_error']:.1e})")
    return 0


def cmd_scripted(args) -> int:
    scenario = _scenario(args)
    check_writable(Path(args.out), "--out", folder=True)
    out = Path(args.out)
    # The replay is written as a standalone page; the live server's address is of no use here.
    logging.getLogger("drake").setLevel(logging.WARNING)
    meshcat = start_meshcat() if not args.no_html else None
    if meshcat is not None:
        # Look at the grasp from the front-left, above the table.
        meshcat.SetCameraPose(np.array([0.55, -0.55, 0.45]), np.array([0.1, 0.0, 0.15]))
    if not args.quiet:
        arm = scenario_arm_id(scenario, load_hand(scenario.hand))
        print(f"scripted grasp: hand {scenario.hand} on arm {arm}, closing on a cylinder and lifting")
    r = run_scripted_grasp(scenario, meshcat=meshcat)
    summary = {
        "trial": "scripted_grasp",
        "hand": scenario.hand,
        "success": r.success,
        "lift_m": r.lift_m,
        "fingers_in_contact": r.fingers_in_contact,
        "sim_s": r.sim_s,
        "wall_s": r.wall_s,
        "height_trace": r.height_trace,
    }
    write_text_atomically(out / "scripted_grasp.json", json.dumps(summary, indent=2) + "\n")
    if r.html is not None:
        write_text_atomically(out / "scripted_grasp.html", r.html)
    if not args.quiet:
        verdict = "LIFTED" if r.success else "FAILED"
        print(
            f"{verdict}: object {r.lift_m:.3f} m above its start after the hold, "
            f"fingers in contact: {', '.join(r.fingers_in_contact) or 'none'}; "
            f"{r.sim_s:.1f} s simulated in {r.wall_s:.1f} s"
        )
        print(
            f"wrote {out / 'scripted_grasp.json'}" + ("" if r.html is None else f" and {out / 'scripted_grasp.html'}")
        )
    return 0 if r.success else 1


# `demo --demo rows`: each transfer with its row's demonstration (models/protocols/demo.yaml).
ROWS = "rows"


def demo_pairs() -> dict[str, list[tuple[str, list[str]]]]:
    """`demo`'s transfers per hand, {hand: [(demonstration, [object, ...]), ...]}: the rows of
    models/protocols/demo.yaml."""
    pairs = {}
    for demo, objects, hand in load_protocol("demo").pairs:
        pairs.setdefault(hand, []).append((demo, objects))
    return pairs


def _print_progress(quiet: bool):
    """A line per finished trial: done/total, its outcome, the failures so far and the throughput."""
    failed, t0 = [0], time.perf_counter()

    def report(done, total, t):
        failed[0] += not t.success
        if quiet:
            return
        verdict = "LIFTED" if t.success else f"FAILED ({t.failure_mode})"
        if t.chosen_demo:
            verdict += f" with {t.chosen_demo}"
        rate = done / max(time.perf_counter() - t0, 1e-9) * 60
        print(
            f"[{done:>3}/{total}] {t.demo} -> {t.object} ({t.split}, {t.method}, seed {t.seed}): {verdict}, "
            f"lift {t.lift_m:.3f} m; plan {t.plan_s:.1f} s, refine {t.refine_s:.1f} s, simulate {t.sim_s:.1f} s"
            f" | {failed[0]} failed, {rate:.1f} trials/min",
            flush=True,
        )
        if t.type_scores:
            # The library's types: each one's best normalised score and rank tier (pipeline.library).
            best = ", ".join(f"{d} {v[0]:.2f} (tier {v[1]})" for d, v in t.type_scores.items())
            print(f"      types: {best}", flush=True)
            if t.choice:
                print(f"      chose {t.chosen_demo}: {t.choice}", flush=True)

    return report


def _write_trials(path: Path, trials, complete: bool = True) -> None:
    """The trials and their summaries as JSON; `complete` False while the run is still going (the
    file is rewritten whole, atomically, after each trial, so an interrupted run keeps what it did)."""
    write_text_atomically(path, json.dumps(_trials_doc(trials, complete), indent=1) + "\n")


def _trials_doc(trials, complete: bool = True) -> dict:
    doc = {"complete": complete, "trials": [t.as_dict() for t in trials], "summary": summary(trials)}
    for m in {t.method for t in trials}:
        doc[f"summary_{m}"] = summary([t for t in trials if t.method == m])
    return doc


def cmd_inspect(args) -> int:
    scenario = _scenario(args)
    if args.html:
        check_writable(Path(args.html), "--html")
    demo = AUTO if args.demo == AUTO else load_demonstration(args.demo, scenario.hand)
    check_objects([args.object], scenario.user_mesh, scenario.simulation)
    logging.getLogger("drake").setLevel(logging.WARNING)
    meshcat = start_meshcat(args.port)
    if not args.quiet and not args.html:
        print(f"Meshcat at {meshcat.web_url()} (the scene fills in as each stage finishes)", flush=True)
    seed = scenario.seed if args.seed is None else args.seed

    result = inspect(
        meshcat, demo, args.object, scenario, seed=seed, partial=args.partial, train_partial=args.train_partial,
        top=args.top, progress=bar(args.quiet),
    )  # fmt: skip
    t = result.trial
    if not args.quiet:
        verdict = "LIFTED" if t.success else f"FAILED ({t.failure_mode})"
        if t.chosen_demo:
            verdict += f" with {t.chosen_demo}"
        print(
            f"{getattr(demo, 'name', AUTO)} -> {args.object}: {verdict}, lift {t.lift_m:.3f} m; "
            f"{result.clusters} clusters drawn; "
            f"the animation: the execution {result.replay_s:.1f} s, then one cluster per {result.step_s:.1f} s"
        )
    if args.html:
        write_text_atomically(Path(args.html), meshcat.StaticHtml())
        if not args.quiet:
            print(f"wrote {args.html}")
        return 0
    if not args.quiet:
        print("layers: the scene tree's inspect/ folder; the slider steps through the clusters; Ctrl-C ends")
    serve_inspection(meshcat, result, duration_s=args.duration)
    return 0


def cmd_demo(args) -> int:
    scenario = _scenario(args)
    check_writable(Path(args.out), "--out", folder=True)
    load_hand(scenario.hand)  # a bad hand fails here, before any work
    table = demo_pairs()
    if scenario.hand not in table:
        raise UserError(f"demo has transfers for hands {', '.join(table)}, not {scenario.hand}; use evaluate")
    pairs = table[scenario.hand]
    out = Path(args.out)
    logging.getLogger("drake").setLevel(logging.WARNING)
    if not args.quiet:
        print(
            f"learn, transfer to a novel object, refine, simulate ({scenario.hand}): "
            + "; ".join(f"{d} -> {', '.join(o)}" for d, o in pairs)
            + ("; the transfers planned with the hand's whole library" if args.demo == AUTO else "")
        )
    t0 = time.perf_counter()
    trials = run_trials(
        scenario, pairs, seeds=1, methods=("transfer", "baseline"), out=None if args.no_html else out,
        progress=_print_progress(args.quiet), first_seed=args.seed, library=args.demo == AUTO,
    )  # fmt: skip
    _write_trials(out / "demo.json", trials)
    if not args.quiet:
        print(tables(trials))
        print(f"wrote {out / 'demo.json'}")
        for t in trials:
            if t.replay:
                print(f"wrote {t.replay} (the {t.method} of {t.demo} -> {t.object}: open it in a browser)")
        print(f"{time.perf_counter() - t0:.0f} s in all")
    # A trial that fails is a result, not an error: the report is the job.
    return 0


def cmd_evaluate(args) -> int:
    scenario = _scenario(args)
    load_hand(scenario.hand)
    partial, train_partial = args.partial or args.train_partial, args.train_partial
    if args.protocol:
        protocol = load_protocol(args.protocol)
        # Every hand's rows, or only the rows of the hand that --hand names.
        pairs = protocol.trial_pairs(None if args.hand is None else scenario.hand, args.protocol)
        partial, train_partial = partial or protocol.partial, train_partial or protocol.train_partial
        other_poses = protocol.other_poses
        if args.demo not in (None, AUTO):
            raise UserError(f"--protocol names each row's demonstration; --demo goes with it only as {AUTO}")
    else:
        if not args.demo or not args.object:
            raise UserError("evaluate needs --demo and --object, or --protocol " + "|".join(available_protocols()))
        pairs = [(args.demo, args.object)]
        other_poses = False
    methods = ("transfer", "baseline") if args.method == "both" else (args.method,)
    for m in methods:
        if m not in METHODS:
            raise UserError(f"--method must be one of {', '.join(METHODS)} or both")
    noise = None  # the scenario's (evaluation.pose_noise_mm, pose_noise_deg)
    if args.pose_noise:
        try:
            mm, deg = (float(v) for v in args.pose_noise.split(","))
        except ValueError:
            raise UserError(f"--pose-noise takes MM,DEG, not {args.pose_noise!r}") from None
        noise = (mm, deg)
    logging.getLogger("drake").setLevel(logging.WARNING)
    t0 = time.perf_counter()
    # JSON on standard output: the per-trial lines would break it.
    report, finished = _print_progress(args.quiet or args.json == "-"), []

    to_file = bool(args.json) and args.json != "-"

    def progress(done, total, t):
        finished.append(t)
        if to_file:
            _write_trials(Path(args.json), finished, complete=False)
        report(done, total, t)

    trials = run_trials(
        scenario, pairs, args.seeds, methods, noise, progress=progress,
        partial=partial, train_partial=train_partial, other_poses=other_poses, library=args.demo == AUTO,
    )  # fmt: skip
    if to_file:
        _write_trials(Path(args.json), trials)
    elif args.json == "-":
        sys.stdout.write(json.dumps(_trials_doc(trials), indent=1) + "\n")
        return 0
    if not args.quiet:
        print(tables(trials))
        print(f"{len(trials)} trials in {time.perf_counter() - t0:.0f} s")
    return 0


def cmd_batch(args) -> int:
    scenario = _scenario(args)
    check_writable(Path(args.out), "--out", folder=True)
    load_hand(scenario.hand)
    if args.address and args.workers:
        raise UserError("--workers sizes the local Ray; a cluster given by --address has its own")
    objects = find_objects(args.objects)
    if args.demo != AUTO:
        load_demonstration(args.demo, scenario.hand)  # a bad demonstration fails here, before Ray starts
    logging.getLogger("drake").setLevel(logging.WARNING)

    bar = None if args.quiet else ProgressBar()

    def progress(done, total, ok, bad, per_min):
        bar("batch", done, total, f"{ok} lifted, {bad} failed, {per_min:.1f} objects/min")

    def stage(line):
        print(line, file=sys.stderr, flush=True)

    summary = run_batch(
        scenario, args.demo, objects, Path(args.out), address=args.address, workers=args.workers,
        partial=args.partial, retry_errors=args.retry_errors, progress=None if bar is None else progress,
        stage=None if args.quiet else stage,
    )  # fmt: skip
    table = read_results(Path(args.out))
    if not _emit_json(args, summary) and not args.quiet:
        rows = table.to_pylist()
        lifted = sum(1 for r in rows if r["success"])
        errors = sum(1 for r in rows if r["error"])
        print(
            f"{summary['objects']} objects: {summary['skipped']} had a result, {summary['ran']} ran "
            f"({summary['succeeded']} lifted, {summary['failed']} failed, {summary['errors']} errors) in "
            f"{summary['total_s']:.0f} s: {summary['startup_s']:.0f} s to learn and start Ray, then "
            f"{summary['seconds']:.0f} s of trials, {summary['objects_per_min']:.1f} objects/min"
        )
        print(f"results: {lifted}/{len(rows)} lifted, {errors} errors; table: {Path(args.out) / 'results'} (Parquet)")
        for worker, mb in sorted(summary["peak_rss_mb_per_worker"].items()):
            print(f"  worker {worker}: peak memory {mb:.0f} MiB")
    return 0


def cmd_bench_batch(args) -> int:
    scenario = _scenario(args)
    logging.getLogger("drake").setLevel(logging.WARNING)
    rows = benchmark(scenario, args.demo, args.count, args.workers, args.seed)
    if _emit_json(args, rows):
        return 0
    print(f"{args.count} random objects (seed {args.seed}), demonstration {args.demo}, cold object cache per run:")
    for r in rows:
        peak = ", ".join(f"{mb:.0f}" for mb in sorted(r["peak_rss_mb_per_worker"].values()))
        print(
            f"  {r['workers']} worker(s): {r['objects']} objects in {r['seconds']:.0f} s = "
            f"{r['objects_per_min']:.1f} objects/min ({r['succeeded']} lifted, {r['errors']} errors); "
            f"peak memory per worker {peak} MiB"
        )
    if len(rows) > 1:
        print(f"  ratio {rows[-1]['objects_per_min'] / rows[0]['objects_per_min']:.2f}x")
    return 0


def cmd_random_objects(args) -> int:
    check_writable(Path(args.out), "--out", folder=True)
    paths = write_random_objects(Path(args.out), args.count, args.seed)
    if not args.quiet:
        print(f"wrote {len(paths)} objects and objects.yaml to {args.out}")
    return 0


def _quiet_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")


def _hand_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--hand", help="hand id (default: the scenario's, dlr_hit_2)")


# The flags several commands share, each declared once: argparse parent parsers by name.
_COMMON = {
    "scenario": _add_scenario_args,
    "hand": _hand_arg,
    "quiet": _quiet_arg,
    "verify": _add_verify_arg,
    "user_mesh": _add_user_mesh_args,
}


def _parents(*names: str) -> list[argparse.ArgumentParser]:
    """Parent parsers (argparse's `parents=`) with the common flags of `names` (keys of _COMMON)."""
    parents = []
    for name in names:
        parent = argparse.ArgumentParser(add_help=False)
        _COMMON[name](parent)
        parents.append(parent)
    return parents


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="grasp-transfer",
        description="Learn a dexterous grasp from one demonstration and transfer it to novel objects (Drake).",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser(
        "demo",
        help="the main job: learn, transfer to novel objects, refine, simulate, summarise",
        parents=_parents("scenario", "quiet", "verify"),
    )
    p.add_argument("--out", default="results", help="folder for demo.json and the Meshcat replays")
    p.add_argument("--seed", type=SEED, default=0, help="the trials' seed (resting pose, turn, physics, planner)")
    p.add_argument(
        "--hand",
        help="hand id (the hands of models/protocols/demo.yaml: dlr_hit_2, dlr_hand_2, allegro; default: the "
        "scenario's, dlr_hit_2)",
    )
    p.add_argument("--no-html", action="store_true", help="do not record Meshcat replays")
    # The library by default: a user asks "how do I pick this up?", not which demonstration suits
    # the object (measured on seeds 0-4: the library 15/15, the rows' demonstrations 12/15; README).
    p.add_argument(
        "--demo", choices=[AUTO, ROWS], default=AUTO,
        help="auto (default): plan each transfer with the hand's whole library; rows: with its row's "
        "demonstration (models/protocols/demo.yaml; the baseline replays the row's either way)",
    )  # fmt: skip
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser(
        "scripted",
        help="the scripted grasp that proves the models: close on a cylinder, lift",
        parents=_parents("scenario", "quiet"),
    )
    p.add_argument("--out", default="results", help="folder for the JSON summary and the Meshcat replay")
    p.add_argument("--no-html", action="store_true", help="do not record a Meshcat replay")
    p.set_defaults(func=cmd_scripted)

    p = sub.add_parser(
        "evaluate",
        help="trials of a learned grasp on objects, planned, refined and simulated",
        parents=_parents("scenario", "hand", "verify", "user_mesh"),
    )
    p.add_argument(
        "--demo",
        help="demonstration name (or grasp type, or file); auto: plan with the hand's whole library (with "
        "--protocol: in place of each row's demonstration, which still places the object)",
    )
    p.add_argument("--object", nargs="+", help="objects: bundled ids, package:// URLs or mesh files")
    p.add_argument(
        "--protocol",
        metavar="NAME|FILE",
        help="an experiment's rows: a bundled protocol (models/protocols: experiment1 full models; experiment2 "
        "tested on two depth views; experiment3 learned and tested on two depth views) or a protocol YAML file",
    )
    p.add_argument("--seeds", type=COUNT, default=3, help="trials per pair and method (resting pose, turn, planner)")
    p.add_argument("--method", default="both", help="transfer, baseline or both (default)")
    p.add_argument(
        "--pose-noise", metavar="MM,DEG",
        help="the planner's localisation error: a random pose offset (default: the scenario's, 2,2; 0,0 for none)",
    )  # fmt: skip
    p.add_argument("--partial", action="store_true", help="the planner sees two simulated depth views, not the mesh")
    p.add_argument("--train-partial", action="store_true", help="learn from two depth views too (implies --partial)")
    _add_json_arg(p, "every trial and the summary")
    p.add_argument("--quiet", action="store_true", help="no line per trial")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser(
        "batch",
        help="transfer a grasp to every object of a folder or pattern, on Ray (resumable)",
        parents=_parents("scenario", "hand", "quiet", "verify", "user_mesh"),
    )
    p.add_argument("--demo", required=True, help="demonstration name (or grasp type, or file); auto: the whole library")
    p.add_argument("--objects", required=True, metavar="DIR_OR_GLOB", help="a folder of object files, or a pattern")
    p.add_argument("--out", required=True, help="folder; results are Parquet files under OUT/results/")
    p.add_argument("--address", help="an existing Ray cluster (default: start one here, on 127.0.0.1)")
    p.add_argument("--workers", type=COUNT, help="CPUs of the local Ray, one task each (default: all)")
    p.add_argument("--partial", action="store_true", help="the planner sees two simulated depth views, not the mesh")
    p.add_argument("--retry-errors", action="store_true", help="rerun the objects whose result is an error")
    _add_json_arg(p, "the summary")
    p.set_defaults(func=cmd_batch)

    p = sub.add_parser(
        "bench-batch",
        help="batch throughput with 1 and 2 local workers, side by side",
        parents=_parents("scenario", "hand"),
    )
    p.add_argument("--demo", default="power-coke_bottle", help="demonstration (default: power-coke_bottle)")
    p.add_argument("--count", type=COUNT, default=24, help="random objects per run")
    p.add_argument("--workers", type=COUNT, nargs="+", default=[1, 2], help="worker counts, run in turn")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the random objects")
    _add_json_arg(p, "the result")
    p.set_defaults(func=cmd_bench_batch)

    p = sub.add_parser(
        "random-objects", help="write random procedural objects (meshes) for batches", parents=_parents("quiet")
    )
    p.add_argument("--count", type=COUNT, required=True)
    p.add_argument("--out", required=True, help="folder for the OBJ files and objects.yaml")
    p.add_argument("--seed", type=SEED, default=0)
    p.set_defaults(func=cmd_random_objects)

    p = sub.add_parser("demos", help="the demonstrations of each hand's library (grasp type, object, fingers)")
    p.add_argument("--hand", help="only this hand's")
    _add_json_arg(p, "the result")
    p.set_defaults(func=cmd_demos)

    p = sub.add_parser("hands", help="list the hand descriptions")
    _add_json_arg(p, "the result")
    p.set_defaults(func=cmd_hands)

    p = sub.add_parser(
        "objects", help="list the objects it knows (bundled and YCB) with size and mass", parents=_parents("scenario")
    )
    _add_json_arg(p, "the result")
    p.set_defaults(func=cmd_objects)

    p = sub.add_parser(
        "learn",
        help="learn contact models and the hand configuration model from a demonstration",
        parents=_parents("scenario", "hand", "quiet"),
    )
    p.add_argument("--demo", required=True, help="<type>-<object> name, a grasp type (its default) or a file")
    p.add_argument("--out", required=True, help="folder for the learned model")
    p.set_defaults(func=cmd_learn)

    p = sub.add_parser(
        "record",
        help="record a demonstration's approach in simulation and check that it lifts",
        parents=_parents("scenario", "hand"),
    )
    p.add_argument("--demo", required=True, help="demonstration name or file (its `recording` section)")
    p.add_argument("--out", help="where to write it (default: DEMO_NAME.yaml in the working directory)")
    p.add_argument("--replace", action="store_true", help="write over the demonstration's own file instead")
    p.add_argument("--force", action="store_true", help="save even when the recorded grasp does not lift")
    p.add_argument("--interactive", action="store_true", help="set the wrist and pre-shape with Meshcat sliders")
    p.add_argument("--port", type=_port, help="Meshcat port (localhost only)")
    p.set_defaults(func=cmd_record)

    p = sub.add_parser(
        "plan",
        help="plan grasps of a learned grasp on a novel object (ranked clusters)",
        parents=_parents("scenario", "hand", "quiet", "user_mesh"),
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument(
        "--demo",
        help="learn from this demonstration first; auto (the default without --model): plan with every "
        "demonstration of the hand's library and rank their grasps together",
    )
    src.add_argument("--model", help="a learned model folder (grasp-transfer learn)")
    p.add_argument("--object", help="bundled id, package:// URL or mesh file")
    p.add_argument("--cloud", help="plan on a cloud file instead (.ply, .pcd, .npy; metres, world frame)")
    p.add_argument("--seed", type=SEED, help="default: the scenario's seed")
    p.add_argument("--candidates", type=COUNT, help="annealed candidates (default: the scenario's)")
    p.add_argument("--partial", action="store_true", help="plan on two simulated depth views of the object")
    p.add_argument("--train-partial", action="store_true", help="learn from two depth views of the demonstration")
    p.add_argument("--out", required=True, help="plan.json")
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser(
        "inspect",
        help="draw every stage of one transfer in Meshcat (live, or a standalone page)",
        parents=_parents("scenario", "hand", "quiet", "user_mesh"),
    )
    p.add_argument("--demo", required=True, help="demonstration name or file; auto: the hand's whole library")
    p.add_argument("--object", required=True, help="bundled id, package:// URL or mesh file")
    p.add_argument("--seed", type=SEED, help="the trial's seed (resting pose, turn, planner); default: the scenario's")
    p.add_argument("--partial", action="store_true", help="plan on two simulated depth views of the object")
    p.add_argument("--train-partial", action="store_true", help="learn from two depth views of the demonstration")
    p.add_argument("--top", type=COUNT, default=10, help="ranked clusters to draw")
    p.add_argument("--html", help="write a standalone page (no server needed) and exit")
    p.add_argument("--port", type=_port, help="Meshcat port (localhost only)")
    p.add_argument("--duration", type=float, help="serve this many seconds (default: until Ctrl-C)")
    p.set_defaults(func=cmd_inspect)

    p = sub.add_parser(
        "object",
        help="prepare one object (bundled id, package:// URL or mesh file) and describe it",
        parents=_parents("scenario", "user_mesh"),
    )
    p.add_argument("object", help="bundled id, package:// URL, or mesh file (.obj .stl .ply .gltf .glb)")
    _add_json_arg(p, "the result")
    p.set_defaults(func=cmd_object)

    p = sub.add_parser(
        "bench", help="benchmark the transfer stages (features, query, optimise, cluster)", parents=_parents("scenario")
    )
    p.add_argument("--repeats", type=COUNT, default=3)
    p.add_argument(
        "--library", action="store_true",
        help="also time the hand's whole library (--demo auto) on three objects, refinement included",
    )  # fmt: skip
    _add_json_arg(p, "the figures")
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser(
        "bench-fk", help="benchmark batched hand FK against a loop over Drake", parents=_parents("scenario", "hand")
    )
    p.add_argument("--n", type=COUNT, default=1000, help="configurations for the vectorised FK")
    p.add_argument("--n-drake", type=COUNT, default=200, help="configurations for the Drake loop")
    p.add_argument("--repeats", type=COUNT, default=5)
    _add_json_arg(p, "the result")
    p.set_defaults(func=cmd_bench_fk)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if getattr(args, "json", None) is not None:
            _resolve_json(args)
        return args.func(args)
    except UserError as e:
        print(f"grasp-transfer: error: {e}", file=sys.stderr)
        return UserError.exit_code
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
