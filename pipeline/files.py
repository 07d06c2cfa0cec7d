"""Writing results so that nothing half-written is ever left: a file or a folder appears whole or not at all."""

import contextlib
import fcntl
import os
import shutil
import tempfile
from pathlib import Path

from pipeline.errors import UserError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def check_writable(path: Path, what: str = "output", folder: bool = False) -> Path:
    """Raises UserError (one line) unless a file (folder: a folder) can be written at `path`: checked
    before the work that produces it starts, so that a finished run is never lost to its output path."""
    path = Path(path)
    if path.is_dir() and not folder:
        raise UserError(f"{what} {path} is a folder; give a file name")
    if path.exists() and folder and not path.is_dir():
        raise UserError(f"{what} {path} is a file; give a folder")
    parent = path.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise UserError(f"{what} {path} cannot be written: {parent} is a file, not a folder")
    target = path if path.exists() else parent
    if not os.access(parent, os.W_OK | os.X_OK) or not os.access(target, os.W_OK):
        raise UserError(f"{what} {path} cannot be written (no permission in {parent})")
    return path


def write_text_atomically(path: Path, text: str) -> None:
    """Writes `text` to `path` through a temporary file in the same folder, then renames it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; results are for everyone to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def atomic_folder(folder: Path):
    """Yields a temporary folder beside `folder`; on success it replaces `folder`, on error it goes."""
    folder = Path(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}."))
    try:
        yield tmp
        mask = _umask()
        for p in tmp.rglob("*"):
            p.chmod((0o777 if p.is_dir() else 0o666) & ~mask)
        tmp.chmod(0o777 & ~mask)
        if folder.exists():
            shutil.rmtree(folder)
        os.replace(tmp, folder)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


@contextlib.contextmanager
def locked(path: Path):
    """Holds an exclusive lock on the file `path` (made if absent) while the block runs: processes
    that share a cache (parallel tests, Ray workers on one machine) prepare an entry one at a time,
    the second finding the first's finished entry instead of removing it half-read."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)
