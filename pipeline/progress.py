"""Progress bars on stderr for the long steps (query densities, annealing, trials).

A bar redraws in place on a terminal; elsewhere (a log, CI) it writes one line when a stage ends,
so logs stay short. `--quiet` passes None instead, and nothing is written.
"""

import sys
import time


class ProgressBar:
    """Call as bar(stage, done, total, note=""): draws `stage [#####.....] done/total note`."""

    def __init__(self, stream=None, width: int = 30):
        self.stream = stream or sys.stderr
        self.width = width
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._stage, self._t0, self._last = None, 0.0, 0.0

    def __call__(self, stage: str, done: int, total: int, note: str = "") -> None:
        now = time.monotonic()
        if stage != self._stage:
            self._stage, self._t0, self._last = stage, now, 0.0
        finished = done >= total
        if self.tty and (finished or now - self._last > 0.1):
            fill = int(self.width * done / max(total, 1))
            bar = "#" * fill + "." * (self.width - fill)
            self.stream.write(f"\r{stage:<18} [{bar}] {done}/{total} {note}\x1b[K")
            self._last = now
        if finished:
            if not self.tty:
                self.stream.write(f"{stage}: {done}/{total} in {now - self._t0:.1f} s {note}".rstrip())
            self.stream.write("\n")
        self.stream.flush()


def bar(quiet: bool):
    """A ProgressBar, or None under --quiet."""
    return None if quiet else ProgressBar()
