"""The run inspector's API: run folders below --runs, read as data (see `runs`)."""

from __future__ import annotations

import asyncio
import time
from pathlib import Path
from typing import Any

from fastapi import APIRouter, Query
from fastapi.responses import FileResponse

from gamellm.studio import runs
from gamellm.studio.errors import not_found
from gamellm.studio.paths import run_dir, run_file

MAX_WAIT_S = 20.0
POLL_S = 0.25


def router(root: Path) -> APIRouter:
    """The routes under /api for the run inspector."""
    api = APIRouter(prefix="/api")

    @api.get("/runs")
    def listing() -> dict[str, Any]:
        return {"root": str(root), "runs": runs.list_runs(root)}

    @api.get("/run")
    def run(path: str = Query(max_length=1000)) -> dict[str, Any]:
        folder = run_dir(root, path)
        entry = runs.entry(root, folder)
        if entry["kind"] == "tuning":
            return runs.tuning_view(root, folder)
        return runs.episodes_view(root, folder)

    @api.get("/run/wait")
    async def wait(
        path: str = Query(max_length=1000),
        stamp: str = Query(default="", max_length=64),
        wait: float = Query(default=10.0, ge=0.0, le=MAX_WAIT_S),
    ) -> dict[str, Any]:
        folder = run_dir(root, path)
        deadline = time.monotonic() + wait
        current = runs.stamp(folder)
        while current == stamp and time.monotonic() < deadline:
            await asyncio.sleep(POLL_S)
            current = runs.stamp(folder)
        return {"stamp": current, "changed": current != stamp}

    @api.get("/run/decisions")
    def decisions(
        path: str = Query(max_length=1000),
        planner: str = Query(max_length=200),
        episode: int = Query(ge=0),
    ) -> dict[str, Any]:
        folder = run_dir(root, path)
        return {"decisions": runs.decisions(folder, planner, episode)}

    @api.get("/run/round")
    def round_motion(path: str = Query(max_length=1000), number: int = Query(ge=1)) -> Any:
        data = runs.round_motion(run_dir(root, path), number)
        if data is None:
            raise not_found(f"round {number}")
        return data

    @api.get("/run/file")
    def file(path: str = Query(max_length=1000), name: str = Query(max_length=300)) -> Any:
        target = run_file(run_dir(root, path), name, runs.IMAGE_SUFFIXES)
        return FileResponse(target, headers={"Cache-Control": "no-cache"})

    return api
