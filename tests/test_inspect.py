"""grasp-transfer inspect: the scene a person explores in the browser, and its standalone page."""

import os

import numpy as np
import pytest

from pipeline import browser
from pipeline.cli import main

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def inspected(tmp_path_factory):
    """One inspection of the rim grasp on tea cup 1 (seed 1), live and exported."""
    from pipeline.demonstration import load_demonstration
    from pipeline.meshcat_server import start_meshcat
    from pipeline.scenario import load_scenario
    from pipeline.visualise import inspect

    meshcat = start_meshcat()
    result = inspect(meshcat, load_demonstration("rim-water_glass"), "tea_cup_1", load_scenario(), seed=1, top=5)
    page = tmp_path_factory.mktemp("inspect") / "inspect.html"
    page.write_text(meshcat.StaticHtml())
    return meshcat, result, page


def test_every_layer_is_in_the_scene(inspected):
    meshcat, result, _ = inspected
    for path in (
        "/inspect/training/cloud",
        "/inspect/training/features/normals",
        "/inspect/training/hand",
        "/inspect/novel/cloud",
        "/inspect/novel/features/k1",
        "/inspect/clusters/1",
        f"/inspect/clusters/{result.clusters}",
        "/drake/illustration",
    ):
        assert meshcat.HasPath(path), path
    links = [p for p in ("index_distal", "thumb_middle") if meshcat.HasPath(f"/inspect/training/contact/{p}")]
    assert links, "no contact model drawn"
    assert all(meshcat.HasPath(f"/inspect/novel/query/{p}") for p in links)
    assert result.clusters == 5 and result.replay_s > 5.0


def test_live_slider_steps_through_the_clusters(inspected):
    from pipeline.visualise import serve_inspection

    meshcat, result, _ = inspected
    serve_inspection(meshcat, result, duration_s=0.3)
    assert "grasp cluster (0: all)" in meshcat.GetSliderNames()
    meshcat.SetSliderValue("grasp cluster (0: all)", 3)
    serve_inspection(meshcat, result, duration_s=0.3)
    assert meshcat.GetSliderValue("grasp cluster (0: all)") == 3
    meshcat.DeleteAddedControls()


def test_the_standalone_page_draws_in_a_browser(inspected, tmp_path):
    _, _, page = inspected
    if browser.chromium() is None:
        if os.environ.get("CI") == "true":
            pytest.fail("CI=true, but chromium is missing: `make test` installs it (apt-get install chromium)")
        pytest.skip("chromium is not installed (apt-get install chromium); the browser check did not run")
    # The page (7 MB of scene) takes most of the time to parse, not to draw: on a slower 2-core
    # machine (AMD EPYC, Zen 1) 84 s at 1 s of virtual time, 135 s at 6 s, 285 s with the test
    # suite beside it; the scene is drawn alike at both (171 and 169 colours, 39% and 38% coloured).
    shot = browser.screenshot(page.as_uri(), tmp_path / "inspect.png", wait_ms=1000, timeout_s=400)
    colours, coloured = browser.colour_count(shot)
    print(f"screenshot: {colours} colours, {coloured:.0%} of the pixels not background grey")
    # An empty page: a grey gradient (a handful of colours, nothing coloured).
    assert colours > 60
    assert coloured > 0.15


def test_an_empty_page_fails_the_check(tmp_path):
    """The check above can fail: a page without a scene has few colours."""
    if browser.chromium() is None:
        pytest.skip("chromium is not installed")
    page = tmp_path / "empty.html"
    page.write_text("<html><body style='background:#ddd'></body></html>")
    colours, coloured = browser.colour_count(browser.screenshot(page.as_uri(), tmp_path / "empty.png", wait_ms=500))
    assert colours < 10 and coloured < 0.01


def test_inspect_cli_bad_object_is_one_line_exit_2(capsys):
    assert main(["inspect", "--demo", "rim-water_glass", "--object", "no_such_object", "--html", "x.html"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no_such_object" in err[0]


def test_weight_colours_rank_the_weights():
    from pipeline.visualise import weight_colours

    c = weight_colours(np.array([1e-9, 1.0, 1e-3]))
    assert np.allclose(c[0], [0.267, 0.005, 0.329]) and np.allclose(c[1], [0.993, 0.906, 0.144])
    assert 0 < c[2, 1] < 1


def test_meshcat_listens_on_localhost_only(monkeypatch):
    from pipeline.meshcat_server import start_meshcat

    monkeypatch.delenv("GRASP_TRANSFER_MESHCAT_HOST", raising=False)
    url = start_meshcat().web_url()
    assert url.startswith(("http://localhost:", "http://127.0.0.1:")), url
