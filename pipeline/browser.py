"""Screenshots of Meshcat pages in headless Chromium (Debian's `chromium`), for tests and docs.

Only local files and 127.0.0.1 are opened; the flags keep Chromium from calling out (no component
updates, sync or background networking) and render WebGL in software (SwiftShader).
"""

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--timeout=30000",
)


def chromium() -> str | None:
    """The Chromium executable, or None where none is installed."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if path := shutil.which(name):
            return path
    return None


def screenshot(url: str, out: Path, size=(1280, 800), wait_ms: int = 6000, timeout_s: float = 90.0) -> Path:
    """Writes a PNG of the page at url (file:// or http://127.0.0.1) after wait_ms of virtual time,
    with a fresh profile folder. Raises RuntimeError when Chromium is missing or fails."""
    exe = chromium()
    if exe is None:
        raise RuntimeError("chromium is not installed (Debian: apt-get install chromium)")
    out = Path(out)
    with tempfile.TemporaryDirectory(prefix="grasp-transfer-chromium-") as profile:
        cmd = [
            exe,
            *FLAGS,
            f"--user-data-dir={profile}",
            f"--window-size={size[0]},{size[1]}",
            f"--virtual-time-budget={wait_ms}",
            f"--screenshot={out}",
            url,
        ]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
    if not out.exists():
        raise RuntimeError(f"chromium wrote no screenshot (exit {done.returncode}): {done.stderr[-500:]}")
    return out


def colour_count(png: Path, min_pixels: int = 20) -> tuple[int, float]:
    """(distinct colours with at least min_pixels pixels, fraction of pixels unlike the corner's
    background) of a screenshot: an empty Meshcat page has a grey gradient and little else."""
    from PIL import Image

    rgb = np.asarray(Image.open(png).convert("RGB")).reshape(-1, 3)
    # Quantised to 4 bits a channel so that anti-aliasing does not count as colours.
    q = (rgb >> 4).astype(np.int32)
    keys = q[:, 0] * 256 + q[:, 1] * 16 + q[:, 2]
    counts = np.bincount(keys, minlength=4096)
    # The background: the grey gradient, whose channels are nearly equal.
    grey = np.abs(rgb.astype(int) - rgb.mean(axis=1, keepdims=True)).max(axis=1) < 12
    return int((counts >= min_pixels).sum()), float(1.0 - grey.mean())
