"""The processes of a local Ray runtime this sweep started, so a resume can end what a killed
sweep left behind.

A driver killed with SIGKILL cannot stop its local runtime; most of Ray's processes die with it,
but a few of its agents outlive it (orphans, ignoring SIGTERM). At start the sweep writes the
runtime's processes (pid and start time, read from /proc) to OUT/ray-runtime.json; the next run
in that folder ends those still alive — the same pid with the same start time, now orphaned —
and nothing else. Where /proc does not exist this does nothing.
"""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

RUNTIME_FILE = "ray-runtime.json"
_PROC = Path("/proc")


def _stat(pid: int) -> tuple[int, int] | None:
    """(parent pid, start time in clock ticks) of a live process, or None."""
    try:
        text = (_PROC / str(pid) / "stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()
    return int(fields[1]), int(fields[19])


def descendants(root: int) -> list[tuple[int, int]]:
    """(pid, start time) of every live descendant of process `root`."""
    if not _PROC.is_dir():
        return []
    parents: dict[int, tuple[int, int]] = {}
    for entry in _PROC.iterdir():
        if entry.name.isdigit():
            info = _stat(int(entry.name))
            if info is not None:
                parents[int(entry.name)] = info
    found: list[tuple[int, int]] = []
    frontier = [root]
    while frontier:
        parent = frontier.pop()
        for pid, (ppid, start) in parents.items():
            if ppid == parent:
                found.append((pid, start))
                frontier.append(pid)
    return found


def record_runtime(path: Path) -> None:
    """Write this process's descendants (its local runtime) to `path`."""
    me = _stat(os.getpid())
    driver = [os.getpid(), me[1] if me is not None else 0]
    processes = descendants(os.getpid())
    path.write_text(json.dumps({"driver": driver, "processes": processes}) + "\n")


def end_leftovers(path: Path) -> int:
    """End the recorded processes still alive and orphaned; how many (the file is removed)."""
    if not path.exists():
        return 0
    try:
        recorded = json.loads(path.read_text())
        processes = [(int(pid), int(start)) for pid, start in recorded.get("processes", [])]
        driver, driver_start = (int(v) for v in recorded.get("driver", (-1, 0)))
    except (OSError, ValueError, TypeError):
        path.unlink(missing_ok=True)
        return 0
    alive = _stat(driver)
    if alive is not None and alive[1] == driver_start and driver != os.getpid():
        return 0  # its sweep is still running (another process): leave it alone
    ended = 0
    for pid, start in processes:
        info = _stat(pid)
        if info is not None and info[1] == start and info[0] == 1:
            try:
                os.kill(pid, signal.SIGKILL)
                ended += 1
            except OSError:
                pass
    path.unlink(missing_ok=True)
    return ended
