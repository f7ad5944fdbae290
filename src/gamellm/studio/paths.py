"""Paths a request names, resolved below the runs folder or refused (404, nothing disclosed).

A run is named by its path relative to `--runs` in POSIX form ("table1", "sweeps/cell-3").
Refused: an empty or absolute path, a drive, `..` or `.` parts, a backslash or NUL, any symbolic
link on the way (inside or out), anything that resolves outside the runs folder, and a folder
without run.json. Files inside a run are resolved the same way and by allowed suffix only.
"""

from __future__ import annotations

from pathlib import Path

from gamellm.runfolder import RUN_FILE
from gamellm.studio.errors import not_found


def _parts(relative: str, what: str) -> tuple[str, ...]:
    if not relative or "\\" in relative or "\x00" in relative or relative.startswith("/"):
        raise not_found(what)
    parts = tuple(relative.split("/"))
    if any(p in ("..", ".", "") or ":" in p for p in parts):
        raise not_found(what)
    return parts


def _walk(base: Path, parts: tuple[str, ...], what: str) -> Path:
    """base/parts..., refusing links on the way and anything outside `base`."""
    current = base
    for part in parts:
        current = current / part
        if current.is_symlink():
            raise not_found(what)
    resolved = current.resolve()
    if not resolved.is_relative_to(base.resolve()):
        raise not_found(what)
    return resolved


def run_dir(root: Path, relative: str) -> Path:
    """The run folder `relative` below `root` (StudioError 404 unless it is one)."""
    what = f"run {relative!r}"
    path = _walk(root, _parts(relative, what), what)
    if not path.is_dir() or not (path / RUN_FILE).is_file() or (path / RUN_FILE).is_symlink():
        raise not_found(what)
    return path


def run_file(folder: Path, relative: str, suffixes: tuple[str, ...]) -> Path:
    """A file of a run by its path inside the run folder, with one of `suffixes`."""
    what = f"file {relative!r}"
    path = _walk(folder, _parts(relative, what), what)
    if path.suffix.lower() not in suffixes or not path.is_file():
        raise not_found(what)
    return path


def relative_name(root: Path, path: Path) -> str:
    """The name a run folder is listed by: its path below the runs folder."""
    return path.resolve().relative_to(root.resolve()).as_posix()
