"""Drake's Meshcat server, bound to localhost, and the visualizer a simulation adds to it: the
bottom of the viewing stack, which the simulation may use without the interactive views above it
(pipeline.visualise)."""

import os

from pydrake.geometry import Meshcat, MeshcatParams, MeshcatVisualizer, MeshcatVisualizerParams, Role


def start_meshcat(port: int | None = None) -> Meshcat:
    """Returns a Meshcat server bound to 127.0.0.1 (never another interface), unless the environment
    variable GRASP_TRANSFER_MESHCAT_HOST names another: the Docker image sets 0.0.0.0, the container's
    own interfaces, since `docker run -p 7000:7000` can reach nothing bound to its loopback."""
    params = MeshcatParams(host=os.environ.get("GRASP_TRANSFER_MESHCAT_HOST", "localhost"))
    if port is not None:
        params.port = port
    return Meshcat(params)


# Frames per second of a recorded replay: video rate, where Drake's default is 64 (measured: a
# scripted-grasp page 5.5 MB with both layers at 64 fps, 4.0 MB with the illustration alone).
REPLAY_FPS = 30.0


def add_visualizer(builder, scene_graph, meshcat: Meshcat, collision: bool = False):
    """Adds the illustration visualizer (REPLAY_FPS) and, with `collision`, a hidden collision one
    (a live session's; a standalone page would carry every convex part twice); returns the first."""
    vis = MeshcatVisualizer.AddToBuilder(
        builder,
        scene_graph,
        meshcat,
        MeshcatVisualizerParams(role=Role.kIllustration, prefix="illustration", publish_period=1.0 / REPLAY_FPS),
    )
    if collision:
        MeshcatVisualizer.AddToBuilder(
            builder,
            scene_graph,
            meshcat,
            MeshcatVisualizerParams(role=Role.kProximity, prefix="collision", visible_by_default=False),
        )
    return vis
