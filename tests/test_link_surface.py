import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from pipeline.link_surface import LinkSurfaces
from pipeline.paths import make_parser


@pytest.fixture(scope="module")
def surfaces(hand):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.0), builder)
    (model,) = make_parser(plant).AddModels(url=hand.model_url)
    plant.Finalize()
    return LinkSurfaces(plant, scene_graph, model, hand.links)


def test_every_link_has_a_surface(surfaces, hand, rng):
    assert len(surfaces) == len(hand.links)
    for i in range(len(surfaces)):
        p, n = surfaces.sample_points(i, 500, rng)
        assert len(p) > 300
        assert np.allclose(np.linalg.norm(n, axis=1), 1.0)


@pytest.mark.parametrize("link", ["palm", "index_proximal", "thumb_distal"])
def test_closest_points_of_offset_samples(surfaces, hand, rng, link):
    """A point pushed out along the normal by d is at distance d, its closest point the sample."""
    i = hand.links.index(link)
    p, n = surfaces.sample_points(i, 2000, rng)
    d0, a0 = surfaces.signed_distance(i, p)
    assert np.abs(d0).max() < 1e-9
    q = p + 0.004 * n
    d, a = surfaces.signed_distance(i, q)
    # Points near a concave seam between two boxes may be nearer another face; most are exact.
    exact = np.abs(d - 0.004) < 1e-9
    assert exact.mean() > 0.9
    assert np.abs(a[exact] - p[exact]).max() < 1e-9


def test_inside_points_are_negative(surfaces, hand):
    i = hand.links.index("palm")
    d, _ = surfaces.signed_distance(i, np.array([[0.0, 0.0, 0.05]]))
    assert d[0] < -0.01
