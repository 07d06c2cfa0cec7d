"""Shared fixtures: the default hand, its plant and kinematics, built once per test session."""

import numpy as np
import pytest

from pipeline.hand import load_hand
from pipeline.kinematics import HandKinematics, make_hand_plant


@pytest.fixture(scope="session")
def hand():
    return load_hand("dlr_hit_2")


@pytest.fixture(scope="session")
def hand_plant(hand):
    """(plant, model) of the hand alone, its base a free body."""
    return make_hand_plant(hand)


@pytest.fixture(scope="session")
def kin(hand, hand_plant):
    plant, model = hand_plant
    return HandKinematics(plant, model, hand)


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
