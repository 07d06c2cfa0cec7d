"""The scripted grasp that proves the models: close on a cylinder and lift it 25 cm, by physics."""

import json

import pytest

from pipeline.cli import main
from pipeline.scenario import load_scenario
from pipeline.simulate import run_scripted_grasp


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
def test_open_hand_lifts_nothing():
    """The same motion with the fingers left open: the arm rises and the cylinder stays on the table."""
    scenario = load_scenario()
    scenario.scripted_grasp.closed = {}  # (YAML overlays merge maps, so clear it here)
    r = run_scripted_grasp(scenario)
    assert abs(r.lift_m) < 0.02 and not r.success


@pytest.mark.slow
def test_demo_writes_summary_and_replay(tmp_path):
    assert main(["scripted", "--out", str(tmp_path), "--quiet"]) == 0
    summary = json.loads((tmp_path / "scripted_grasp.json").read_text())
    assert summary["success"] and summary["lift_m"] >= 0.20
    html = (tmp_path / "scripted_grasp.html").read_text()
    assert "<html" in html.lower() and len(html) > 100_000  # the scene and its animation are inlined
    assert not list(tmp_path.glob(".*.tmp"))
