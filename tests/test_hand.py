"""Hand descriptions: loading, listing, and one-line errors for bad input."""

import json
import subprocess
import sys
import textwrap

import pytest

from pipeline.errors import UserError
from pipeline.hand import available, check_against_plant, load_arm, load_hand


def test_default_hand_and_arm_load():
    hand = load_hand("dlr_hit_2")
    assert hand.n_actuated == 15 and len(hand.coupled_joints) == 5 and len(hand.fingers) == 5
    assert load_arm("kuka_lwr4").joints[0] == "kuka_lwr4_joint1"
    assert "dlr_hit_2" in available("hands")


def test_hand_matches_its_model(hand, hand_plant):
    plant, model = hand_plant
    check_against_plant(hand, plant, model)


def _write(tmp_path, text):
    path = tmp_path / "hand.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def _edited_default(tmp_path, old, new):
    """The default hand description with every `old` replaced by `new`."""
    from pipeline.paths import models_dir

    text = (models_dir() / "hands" / "dlr_hit_2.yaml").read_text()
    assert old in text
    return _write(tmp_path, text.replace(old, new))


def test_unknown_link_is_named(tmp_path, hand_plant):
    plant, model = hand_plant
    path = _edited_default(tmp_path, "thumb_distal", "thumb_nail")
    hand = load_hand(str(path))
    with pytest.raises(UserError, match="unknown links: thumb_nail"):
        check_against_plant(hand, plant, model)


def test_unknown_joint_is_named(tmp_path, hand_plant):
    plant, model = hand_plant
    path = _edited_default(tmp_path, "actuated_joints: [thumb_j0,", "actuated_joints: [thumb_jx,")
    with pytest.raises(UserError, match="thumb_jx"):
        check_against_plant(load_hand(str(path)), plant, model)


def test_missing_model_file(tmp_path):
    path = _edited_default(tmp_path, "sdf/dlr_hit_2.sdf", "sdf/no_such_hand.sdf")
    with pytest.raises(UserError, match="no_such_hand"):
        load_hand(str(path))


def test_malformed_yaml(tmp_path):
    path = _write(tmp_path, "id: [unclosed\n")
    with pytest.raises(UserError, match="malformed hand description"):
        load_hand(str(path))


def test_unknown_key_is_rejected(tmp_path):
    path = _edited_default(tmp_path, "base_link: palm", "base_link: palm\nwrist_camera: true")
    with pytest.raises(UserError, match="wrist_camera"):
        load_hand(str(path))


def test_unknown_hand_id_lists_known_ones():
    with pytest.raises(UserError, match="known: .*dlr_hit_2"):
        load_hand("no_such_hand")


def _cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "pipeline.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


def test_cli_lists_hands_as_json():
    r = _cli("hands", "--json", "-")
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)
    by_id = {row["id"]: row for row in rows}
    assert by_id["dlr_hit_2"]["actuated_joints"] == 15
    assert by_id["dlr_hand_2"]["actuated_joints"] == 12
    assert by_id["allegro"]["actuated_joints"] == 16 and by_id["allegro"]["arm"] == "iiwa14"


@pytest.mark.parametrize(
    "args, needle",
    [
        (["scripted", "--scenario", "/no/such/scenario.yaml"], "scenario file not found"),
        (["scripted", "--scenario-text", "{hand: [1, 2"], "malformed scenario"),
        (["evaluate", "--scenario-text", "{no_such_key: 1}"], "no_such_key"),
        (["demo", "--scenario-text", "{hand: no_such_hand}"], "unknown hand"),
        (["bench-fk", "--hand", "no_such_hand"], "unknown hand"),
    ],
)
def test_cli_bad_input_is_one_line_exit_2(tmp_path, args, needle):
    out = tmp_path / "out"
    r = _cli(*args, *(["--out", str(out)] if args[0] in ("demo", "scripted") else []))
    assert r.returncode == 2
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and needle in lines[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists()  # nothing half-written


def test_cli_bad_hand_description_file(tmp_path):
    path = _edited_default(tmp_path, "thumb_distal", "thumb_nail")
    out = tmp_path / "out"
    r = _cli("scripted", "--out", str(out), "--scenario-text", f"{{hand: {path}}}")
    assert r.returncode == 2 and "unknown links: thumb_nail" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()
