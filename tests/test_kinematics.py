import numpy as np
import pytest

from pipeline.kinematics import HandKinematics, drake_link_poses, make_hand_plant, random_configurations


def test_shapes_follow_the_description(hand, kin):
    assert kin.n_actuated == len(hand.actuated_joints) == 15
    assert kin.n_bodies == 21  # palm + 5 x (knuckle, proximal, middle, distal)
    X_WH = np.tile(np.eye(4), (3, 1, 1))
    q = np.zeros((3, kin.n_actuated))
    assert kin.forward(X_WH, q).shape == (3, kin.n_bodies, 4, 4)
    assert kin.links(X_WH, q).shape == (3, len(hand.links), 4, 4)
    with pytest.raises(ValueError):
        kin.forward(X_WH, np.zeros((3, 14)))


def test_fk_matches_drake_on_random_configurations(hand, hand_plant, kin, rng):
    plant, model = hand_plant
    X_WH, q = random_configurations(kin, 50, rng)
    ours = kin.forward(X_WH, q)
    ref = drake_link_poses(plant, model, hand, kin.body_names, X_WH, q)
    assert np.abs(ours - ref).max() < 1e-9


def test_link_poses_are_the_full_batchs_bit_for_bit(kin, rng):
    # links() and link_each() write out only the bodies asked for; the arithmetic is forward()'s.
    X_WH, q = random_configurations(kin, 40, rng)
    every = kin.forward(X_WH, q)
    assert np.array_equal(kin.links(X_WH, q), every[:, kin.link_indices])
    link = rng.integers(0, len(kin.link_indices), len(q))
    each = kin.link_each(X_WH, q, link)
    assert each.shape == (len(q), 4, 4)
    assert np.array_equal(each, every[np.arange(len(q)), np.asarray(kin.link_indices)[link]])


def test_coupled_distal_follows_middle(kin):
    q = np.zeros((1, kin.n_actuated))
    full = kin.full_joints(q + 0.3)
    for name in ("index_j3", "thumb_j3"):
        assert full[0, kin.joint_names.index(name)] == pytest.approx(0.3)


def test_limits_are_read_from_the_model(kin):
    j1 = kin.hand.actuated_joints.index("index_j1")
    assert kin.lower[j1] == pytest.approx(0.0)
    assert kin.upper[j1] == pytest.approx(np.radians(85))
    q = kin.clamp(np.full((2, kin.n_actuated), 10.0))
    assert np.all(q <= kin.upper)


def test_description_limits_narrow_the_model(hand, hand_plant):
    import dataclasses

    plant, model = hand_plant
    narrowed = dataclasses.replace(hand, joint_limits={"index_j1": [0.1, 0.5]})
    k = HandKinematics(plant, model, narrowed)
    j = hand.actuated_joints.index("index_j1")
    assert (k.lower[j], k.upper[j]) == pytest.approx((0.1, 0.5))


# Per hand: the fingertip point in each finger's last link, and the joints that flex its fingers.
FLEXION = {
    "dlr_hit_2": ([0.025, 0.007, 0.0], lambda name: name.endswith(("_j1", "_j2"))),
    "dlr_hand_2": ([0.025, 0.007, 0.0], lambda name: name.endswith(("_j1", "_j2"))),
    # Drake's Allegro: the fingertip sphere 26.7 mm along the last link (42.3 mm for the thumb's);
    # joints 1-3 of each finger flex it, 14-15 flex the thumb (12 turns it to opposition).
    "allegro": ([0.0, 0.0, 0.0267], lambda name: int(name.split("_")[1]) in {1, 2, 3, 5, 6, 7, 9, 10, 11, 14, 15}),
}


def _tips(kin, q, tip):
    """Fingertip reference points in H, (fingers, 3), from the distal link poses."""
    X = kin.forward(np.eye(4)[None], q[None])[0]
    tips = []
    for f in kin.hand.fingers:
        X_HD = X[kin.body_names.index(f.links[-1])]
        tips.append(X_HD[:3, :3] @ np.asarray(tip) + X_HD[:3, 3])
    return np.array(tips)


@pytest.mark.parametrize("hand_id", sorted(FLEXION))
def test_fingers_close_towards_the_palm_side_and_thumb_opposes(hand_id):
    """robots.md: fingertips close onto the palm's grasp region; the thumb opposes the fingers."""
    from pipeline.hand import load_hand

    hand = load_hand(hand_id)
    tip, flexes = FLEXION[hand_id]
    kin = HandKinematics(*make_hand_plant(hand), hand)
    # Open: the pre-shape with every flexion joint straight (the Allegro's thumb stays turned to oppose).
    q0, q = hand.preshape_vector(), hand.preshape_vector()
    for k, name in enumerate(kin.hand.actuated_joints):
        if flexes(name):
            q0[k], q[k] = 0.0, 0.8
    open_tips = _tips(kin, kin.clamp(q0[None])[0], tip)
    closed_tips = _tips(kin, q, tip)
    fingers, thumb = slice(1, None), 0
    # Fingers flex towards +x of H (the palm side), the thumb towards the fingers (-x).
    assert np.all(closed_tips[fingers, 0] - open_tips[fingers, 0] > 0.03)
    assert closed_tips[thumb, 0] - open_tips[thumb, 0] < -0.03
    # The thumb tip moves towards the index and middle tips, and ends centimetres closer to them.
    target = closed_tips[1:3].mean(axis=0) - open_tips[thumb]
    move = closed_tips[thumb] - open_tips[thumb]
    assert move @ target / (np.linalg.norm(move) * np.linalg.norm(target)) > 0.5
    before = np.linalg.norm(open_tips[1:3] - open_tips[thumb], axis=1).min()
    after = np.linalg.norm(closed_tips[1:3] - closed_tips[thumb], axis=1).min()
    assert after < before - 0.03
