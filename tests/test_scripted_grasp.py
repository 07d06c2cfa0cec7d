"""The scripted grasp that proves the models: close on a cylinder and lift it 25 cm, by physics."""

import json

import pytest

from pipeline.cli import main
from pipeline.scenario import load_scenario
from pipeline.scripted import run_scripted_grasp


@pytest.mark.slow
def test_scripted_grasp_lifts_the_cylinder():
    scenario = load_scenario()
    g = scenario.scripted_grasp
    assert g.object_radius * 2 == pytest.approx(0.065) and g.object_mass == pytest.approx(0.2)
    r = run_scripted_grasp(scenario)
    assert r.lift_m >= 0.20, r.height_trace
    assert len(r.fingers_in_contact) >= 2
    assert r.success


@pytest.mark.slow
def test_scripted_grasp_squeezes_after_contact_stops_the_fingers():
    """Each finger closes until contact stops it, then squeezes with its grip torque: the fingers on
    the cylinder press it with about grip_torque / lever newtons, and contact stopped them."""
    r = run_scripted_grasp(load_scenario())
    assert {"thumb", "index"} <= set(r.stopped_fingers)
    pressing = [f for f, n in r.finger_forces_n.items() if n >= 1.0]
    assert len(pressing) >= 2 and r.finger_forces_n["thumb"] > 3.0, r.finger_forces_n
    # The fingers press the cylinder, not each other.
    assert all(n < 1.0 for n in r.finger_self_forces_n.values()), r.finger_self_forces_n
    # Closing did not push the cylinder: the fingers stop where they touch.
    assert r.closing_motion_m < 0.005, r.closing_motion_m
    # The squeeze settles it in the hand (6 mm measured) and does not press it out: the thumb and
    # the fingers press it from opposite sides.
    assert r.squeeze_motion_m < 0.015, r.squeeze_motion_m


@pytest.mark.slow
def test_hand_above_the_cylinder_closes_on_nothing():
    """The same motion with the hand 15 cm too high: every finger closes on air, the arm rises and the
    cylinder stays on the table, and the judge names the failure."""
    scenario = load_scenario()
    scenario.scripted_grasp.X_WH.xyz[2] += 0.15
    r = run_scripted_grasp(scenario)
    assert abs(r.lift_m) < 0.02 and not r.success
    assert r.failure_mode == "closed on nothing", r.failure_mode
    assert all(n < 1.0 for n in r.finger_forces_n.values()), r.finger_forces_n
    # Closed on air, the thumb ends pressing the fingers it opposes (its grip goes into the hand).
    assert r.finger_self_forces_n["thumb"] > 5.0, r.finger_self_forces_n
    assert r.finger_self_forces_n["index"] + r.finger_self_forces_n["middle"] > 5.0, r.finger_self_forces_n


@pytest.mark.slow
def test_demo_writes_summary_and_replay(tmp_path):
    assert main(["scripted", "--out", str(tmp_path), "--quiet"]) == 0
    summary = json.loads((tmp_path / "scripted_grasp.json").read_text())
    assert summary["success"] and summary["lift_m"] >= 0.20
    html = (tmp_path / "scripted_grasp.html").read_text()
    assert "<html" in html.lower() and len(html) > 100_000  # the scene and its animation are inlined
    assert not list(tmp_path.glob(".*.tmp"))
