"""Meshcat views (Drake's own Meshcat, on localhost only): live scenes and standalone HTML replays."""

from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer, MeshcatVisualizerParams, Role


def start_meshcat(port: int | None = None) -> Meshcat:
    """Returns a Meshcat server bound to 127.0.0.1 (never another interface)."""
    params = MeshcatParams(host="localhost")
    if port is not None:
        params.port = port
    return Meshcat(params)


def add_visualizer(builder, scene_graph, meshcat: Meshcat):
    """Adds illustration and (hidden) collision visualizers; returns the illustration one."""
    vis = MeshcatVisualizer.AddToBuilder(
        builder, scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration, prefix="illustration")
    )
    MeshcatVisualizer.AddToBuilder(
        builder,
        scene_graph,
        meshcat,
        MeshcatVisualizerParams(role=Role.kProximity, prefix="collision", visible_by_default=False),
    )
    return vis
