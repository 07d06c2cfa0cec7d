"""Meshcat views (Drake's own Meshcat, on localhost only): live scenes and standalone HTML replays."""

import os
import tempfile
from pathlib import Path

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


def write_text_atomically(path: Path, text: str) -> None:
    """Writes `text` to `path` through a temporary file in the same folder, so no half file is left."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are for everyone to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
