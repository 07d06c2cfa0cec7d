"""Learning from a demonstration: contact models, the hand model, files on disk, bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from pipeline.demonstration import available_demos, execute_demonstration, load_demonstration
from pipeline.errors import UserError
from pipeline.learn import learn, load, save
from pipeline.scenario import load_scenario


@pytest.fixture(scope="module")
def learned():
    return learn(load_demonstration("power-dumpling_box"), load_scenario())


def test_contact_models_of_the_links_that_touch(learned):
    kernels = learned.kernels_per_link()
    assert len(kernels) >= 5 and all(k >= 50 for k in kernels.values())
    # The fingertips on the box's sides have models; links far from the box drop out.
    assert "thumb_distal" in kernels and any(k.startswith("index_") for k in kernels)
    assert set(learned.meta["links_without_model"]).isdisjoint(kernels)


def test_kernel_centres_put_the_link_back_on_its_pose(learned):
    """s = v u (Eq. 10): a feature frame times its kernel centre gives the demonstrated link pose."""
    from scipy.spatial.transform import Rotation

    from pipeline.features import compute_features
    from pipeline.hand import load_hand
    from pipeline.kinematics import HandKinematics, make_hand_plant
    from pipeline.poses import pose_matrix

    demo = load_demonstration("power-dumpling_box")
    hand = load_hand()
    plant, model = make_hand_plant(hand)
    kin = HandKinematics(plant, model, hand)
    X_WL = kin.links(pose_matrix(demo.point("h_g").X_WH)[None], demo.joints("h_g", hand)[None])[0]
    scenario = load_scenario()
    from pipeline.demonstration import place_frames
    from pipeline.objects import load_object, object_cloud

    obj = load_object(demo.object.id)
    _, X_WO = place_frames(demo, obj)
    if demo.point("h_g").X_WO is not None:  # where the object really was at contact
        X_WO = pose_matrix(demo.point("h_g").X_WO)
    p, n = object_cloud(obj, X_WO, np.random.default_rng(scenario.seed), spacing=scenario.learning.cloud_spacing)
    F = compute_features(p, n, scenario.learning.features)
    m = learned.contact_models["thumb_distal"]
    d = m.density_
    X_FL = np.tile(np.eye(4), (d.n_kernels, 1, 1))
    X_FL[:, :3, :3] = Rotation.from_quat(d.q_).as_matrix()
    X_FL[:, :3, 3] = d.p_
    X_WL_again = F.subset(m.index_).X @ X_FL
    assert np.abs(X_WL_again - X_WL[hand.links.index("thumb_distal")]).max() < 1e-9


def test_hand_model_peaks_at_contact_and_extrapolates(learned):
    hm = learned.hand_model
    h_g, h_t = hm.h_g_, hm.h_t_
    past = 2 * h_g - h_t  # gamma = -1
    far = h_g + 0.5
    scores = hm.score_samples(np.stack([h_g, h_t, past, far]))
    assert scores[0] > scores[1] and scores[0] > scores[2] and scores[2] > scores[3]


def test_saved_model_round_trip_is_exact(learned, tmp_path, rng):
    save(learned, tmp_path / "model")
    again = load(tmp_path / "model")
    assert again.kernels_per_link() == learned.kernels_per_link()
    for name, m in learned.contact_models.items():
        p, q, r = m.density_.sample(200, rng)
        assert np.array_equal(
            m.density_.score_samples(p, q, r), again.contact_models[name].density_.score_samples(p, q, r)
        )
    h = learned.hand_model.sample(100, rng)
    assert np.array_equal(learned.hand_model.score_samples(h), again.hand_model.score_samples(h))
    assert np.array_equal(again.X_WH_g, learned.X_WH_g)
    meta = json.loads((tmp_path / "model" / "model.json").read_text())
    assert meta["demo"] == "power-dumpling_box" and "drake" in meta["versions"]


def test_a_pre_shape_recorded_open_lets_the_hand_model_open_the_finger():
    """The hand configuration model spans the recorded closing: the tablet tube's pinch, recorded with
    the thumb open, scores its thumb 0.2 rad more open within a few units of the peak; the same grasp
    with the thumb pre-curled to 13 mrad from contact (as it was once recorded) scores it tens of
    units lower, so that a transfer cannot open the thumb for a wider object."""
    from pipeline.hand import load_hand
    from pipeline.hand_model import HandConfigurationModel

    hand = load_hand("dlr_hit_2")
    demo = load_demonstration("pinch_support-tablet_tube", "dlr_hit_2")
    travel = demo.closing_travel(hand)
    assert set(travel) == {"thumb", "index", "middle"} and travel["thumb"] > 0.3
    h_t, h_g = demo.joints("h_t", hand), demo.joints("h_g", hand)
    thumb = hand.finger_joints("thumb")
    curled = h_g.copy()
    curled[thumb] -= 0.013
    wider = h_g.copy()
    wider[thumb] -= 0.2
    open_model = HandConfigurationModel().fit(h_t, h_g)
    curled_model = HandConfigurationModel().fit(curled, h_g)
    peak = open_model.score_samples(h_g[None])[0]
    assert peak - open_model.score_samples(wider[None])[0] < 5.0
    assert peak - curled_model.score_samples(wider[None])[0] > 30.0


def test_demo_lookup_by_type_and_name():
    assert load_demonstration("power").name == "power-dumpling_box"
    assert "power-dumpling_box" in available_demos("dlr_hit_2")
    with pytest.raises(UserError, match="known: "):
        load_demonstration("rim-no_such_object")


@pytest.mark.slow
@pytest.mark.parametrize("name", available_demos("dlr_hit_2"))
def test_demonstration_lifts_its_own_object(name):
    """Executed in simulation (pre-grasp, approach, squeeze, lift 25 cm, hold 2 s)."""
    result = execute_demonstration(load_demonstration(name), load_scenario()).result
    assert result.lift_m >= 0.20 and len(result.fingers_in_contact) >= 2, result


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline.cli", *args], capture_output=True, text=True, timeout=300)


def test_learn_cli_writes_a_model(tmp_path):
    r = _cli("learn", "--demo", "power", "--out", str(tmp_path / "m"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "m" / "model.npz").is_file() and "kernels per link" in r.stdout


def _demo_file(tmp_path, edit):
    from pipeline.demonstration import demo_path

    text = demo_path("power-dumpling_box").read_text()
    path = tmp_path / "demo.yaml"
    path.write_text(edit(text))
    return path


@pytest.mark.parametrize(
    "edit, needle",
    [
        (lambda t: t.replace("thumb_j0:", "thumb_jx:", 1), "unknown joints"),
        (lambda t: t.replace("id: dumpling_box", "id: no_such_object"), "unknown object"),
        (lambda t: t + "\nbogus_key: 1\n", "bogus_key"),
        (lambda t: t.replace("grasp_type: power", "grasp_type: [power"), "malformed demonstration"),
        # The wrist 30 cm above the grasp: the hand touches nothing.
        (lambda t: t.replace("xyz: [0.1, -0.045, 0.23]", "xyz: [0.1, -0.045, 0.53]"), "touches nothing"),
    ],
)
def test_learn_bad_input_is_one_line_exit_2(tmp_path, edit, needle):
    path = _demo_file(tmp_path, edit)
    out = tmp_path / "m"
    r = _cli("learn", "--demo", str(path), "--out", str(out))
    assert r.returncode == 2 and needle in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not out.exists()


@pytest.mark.slow
def test_interactive_recorder_follows_the_sliders_and_saves(tmp_path):
    from pipeline.meshcat_server import start_meshcat
    from pipeline.visualise import InteractiveRecorder

    demo = load_demonstration("pinch_support-tablet_tube")
    meshcat = start_meshcat()
    out = tmp_path / "demo.yaml"
    rec = InteractiveRecorder(demo, load_scenario(), meshcat, out)
    meshcat.SetSliderValue("wrist z (m)", 0.30)
    meshcat.SetSliderValue("index_j1", 0.4)
    rec.step()
    plant_context = rec.plant.GetMyContextFromRoot(rec.context)
    palm = rec.plant.GetBodyByName("palm")
    assert rec.plant.EvalBodyPoseInWorld(plant_context, palm).translation()[2] == pytest.approx(0.30)
    assert rec.plant.GetJointByName("index_j1").get_angle(plant_context) == pytest.approx(0.4)
    assert rec.plant.GetJointByName("index_j3").get_angle(plant_context) == pytest.approx(0.0)  # j2 stays 0
    # The demonstration's own recording values: pressing the button saves a grasp that lifts.
    meshcat.SetSliderValue("wrist z (m)", demo.recording.X_PH.xyz[2])
    meshcat.SetSliderValue("index_j1", rec.hand.preshape_vector()[rec.hand.actuated_joints.index("index_j1")])
    result = rec.close_and_save()
    assert result.success and out.is_file()
    assert load_demonstration(str(out)).point("h_g").joints


def test_hand_model_fast_score_matches_the_generic_density(learned, rng):
    hm = learned.hand_model
    h = hm.sample(300, rng) + rng.normal(0, 0.05, (300, len(hm.h_g_)))
    assert np.allclose(hm.score_samples(h), hm.density_.score_samples(h), atol=1e-9)
