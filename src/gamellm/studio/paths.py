"""Paths a request names, checked below the runs folder or refused (404, nothing disclosed).

A run is named by its path relative to `--runs` in POSIX form ("table1", "sweeps/cell-3").
Refused: an empty or absolute path, `..` or `.` parts, a backslash or NUL, any symbolic link
on the way, and a folder without a regular run.json. Files inside a run are named the same way
and by allowed suffix only. The reading itself is `files.RunsTree`'s, which refuses links again
at every component when the file is opened.
"""

from __future__ import annotations

from gamellm.runfolder import RUN_FILE
from gamellm.studio.errors import not_found
from gamellm.studio.files import Refused, RunsTree, split


def run_dir(tree: RunsTree, relative: str) -> str:
    """The run folder `relative` below the runs folder, by its name (StudioError 404 unless
    it is a folder reached without links that holds a regular run.json)."""
    what = f"run {relative!r}"
    try:
        parts = split(relative)
    except Refused:
        raise not_found(what) from None
    name = "/".join(parts)
    if not parts or not tree.is_dir(name) or not tree.is_file(f"{name}/{RUN_FILE}"):
        raise not_found(what)
    return name


def run_file(tree: RunsTree, run: str, relative: str, suffixes: tuple[str, ...]) -> str:
    """A file of run `run` by its path inside the run folder, with one of `suffixes`: its
    name below the runs folder (404 unless it is a regular file reached without links)."""
    what = f"file {relative!r}"
    try:
        parts = split(relative)
    except Refused:
        raise not_found(what) from None
    name = "/".join((run, *parts))
    if not parts or not parts[-1].lower().endswith(suffixes) or not tree.is_file(name):
        raise not_found(what)
    return name
