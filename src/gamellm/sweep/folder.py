"""The sweep folder: `sweep.json` (the file as loaded, every cell and its status) and the rule
for starting and resuming::

    OUT/sweep.json        {format, name, source, file, cells: [{id, kind, dir, params, status,
                          message}], status, message, owner, engine, created, updated}
    OUT/cells/<id>/       one normal run folder per cell (what `gamellm poacher|transport|tune`
                          writes), so every tool that reads run folders reads a cell
    OUT/summary.json      at the end: every cell's row, the paired comparisons and what they
                          detect (detectable_difference), the tuning rows
    OUT/table.txt         the same tables as printed
    OUT/plots/            success (or TR) per planner, one panel per model, interval bars

A fresh start refuses a folder that holds a sweep; `--resume` on a folder with none starts one.
A resume must find every cell of the stored sweep unchanged; cells the file adds run, a cell
that is gone or changed (another episode count, seed, model spec ...) refuses the resume with
one line naming what changed. The models' limits may change between runs. `owner` is the
process running the sweep: `runfolder.effective_status(sweep.json)` reports a sweep killed
without a word (SIGKILL) as interrupted, and `--resume` refuses a sweep that a live process on
this host is running now.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from gamellm.errors import InputError
from gamellm.runfolder import (
    describe_difference,
    json_safe,
    make_folder,
    owner_now,
    refuse_if_running,
    write_json,
)
from gamellm.sweep.cells import CELLS_DIR, Cell

SWEEP_FILE = "sweep.json"
SWEEP_FORMAT = "gamellm.sweep/1"
PENDING, RUNNING, DONE, FAILED, BUDGET = "pending", "running", "done", "failed", "budget"


def _flatten(value: Any, prefix: str = "") -> dict[str, Any]:
    """{'grid.planners': [...], 'models.a.spec': ...} of a nested mapping (lists kept whole)."""
    if not isinstance(value, Mapping):
        return {prefix: value}
    out: dict[str, Any] = {}
    for key, item in value.items():
        out.update(_flatten(item, f"{prefix}.{key}" if prefix else str(key)))
    return out


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


class SweepFolder:
    """Owns one sweep folder and its sweep.json (thread-safe updates)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.path = self.root / SWEEP_FILE
        self._lock = threading.Lock()
        self._data: dict[str, Any] = {}

    def cell_dir(self, cell: Cell) -> Path:
        """The cell's run folder."""
        return self.root / cell.dir

    def read(self) -> dict[str, Any]:
        """The stored sweep.json (InputError if unreadable)."""
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
        except OSError as exc:
            raise InputError(f"--resume: cannot read {self.path} ({exc.strerror})") from None
        except ValueError as exc:
            raise InputError(f"--resume: {self.path} is not valid JSON ({exc})") from None
        if not isinstance(data, dict) or data.get("format") != SWEEP_FORMAT:
            raise InputError(f"--resume: {self.path} is not a gamellm sweep; choose another --out")
        return data

    def open(
        self,
        name: str,
        source: str,
        raw: Mapping[str, Any],
        cells: Sequence[Cell],
        resume: bool,
    ) -> dict[str, str]:
        """Start the sweep or reopen it for `--resume`; the stored status of every cell."""
        fresh = {
            "format": SWEEP_FORMAT,
            "name": name,
            "source": source,
            "file": json_safe(raw),
            "created": _now(),
            "updated": _now(),
            "status": "running",
            "message": "",
            "owner": owner_now(),
            "engine": None,
            "cells": [_entry(cell) for cell in cells],
        }
        if not self.path.exists():
            if (self.root / CELLS_DIR).exists():
                raise InputError(
                    f"--out {self.root}: holds cells but no {SWEEP_FILE}; choose another folder"
                )
            make_folder(self.root, "--out")
            self._data = fresh
            self._write()
            return {cell.id: PENDING for cell in cells}
        if not resume:
            raise InputError(
                f"--out {self.root}: already holds a sweep; pass --resume to continue it or "
                "choose another folder"
            )
        stored = self.read()
        refuse_if_running(stored, self.root)
        self._check_resume(stored, raw, cells)
        old = {c["id"]: c for c in stored.get("cells", [])}
        entries = []
        for cell in cells:
            entry = _entry(cell)
            if cell.id in old:
                entry["status"] = old[cell.id].get("status", PENDING)
                entry["message"] = old[cell.id].get("message", "")
            entries.append(entry)
        self._data = {
            **stored,
            "file": json_safe(raw),
            "source": source,
            "updated": _now(),
            "status": "running",
            "message": "",
            "owner": owner_now(),
            "cells": entries,
            "resumed": [*stored.get("resumed", []), _now()],
        }
        self._write()
        return {e["id"]: str(e["status"]) for e in entries}

    def _check_resume(
        self, stored: Mapping[str, Any], raw: Mapping[str, Any], cells: Sequence[Cell]
    ) -> None:
        new = {cell.id: json.loads(json.dumps(json_safe(dict(cell.params)))) for cell in cells}
        problems = []
        for entry in stored.get("cells", []):
            cid = entry.get("id")
            if cid not in new:
                problems.append(f"cell {cid} is no longer in the sweep")
            elif entry.get("params") != new[cid]:
                change = describe_difference(entry.get("params") or {}, new[cid])
                problems.append(f"cell {cid}: {change}")
        if not problems:
            return
        changed = describe_difference(_flatten(stored.get("file") or {}), _flatten(raw))
        shown = "; ".join(problems[:3]) + (
            f"; {len(problems) - 3} more" if len(problems) > 3 else ""
        )
        raise InputError(
            f"--resume: {self.root} was started with a different sweep"
            + (f" ({changed})" if changed else "")
            + f": {shown}. A resume may only add cells; repeat the original file or choose "
            "another --out"
        )

    def set_cell(self, cell_id: str, status: str, message: str = "") -> None:
        """Record a cell's status (and why), at once."""
        with self._lock:
            for entry in self._data["cells"]:
                if entry["id"] == cell_id:
                    entry["status"], entry["message"] = status, message
            self._data["updated"] = _now()
            self._write()

    def update(self, **changes: Any) -> None:
        """Merge `changes` into sweep.json (status, message, engine ...)."""
        with self._lock:
            self._data.update(json_safe(changes))
            self._data["updated"] = _now()
            self._write()

    def _write(self) -> None:
        write_json(self.path, self._data)


def _entry(cell: Cell) -> dict[str, Any]:
    return {
        "id": cell.id,
        "kind": cell.kind,
        "dir": cell.dir,
        "params": json_safe(dict(cell.params)),
        "status": PENDING,
        "message": "",
    }
