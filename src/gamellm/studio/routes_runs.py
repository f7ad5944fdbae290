"""The run inspector's API: run folders below --runs, read as data (see `runs`), every file
through `files.RunsTree` (no link followed), every name relative to the runs folder."""

from __future__ import annotations

import asyncio
import time
from typing import Any

from fastapi import APIRouter, Query, Request
from fastapi.responses import Response

from gamellm.studio import runs
from gamellm.studio.errors import not_found
from gamellm.studio.files import RunsTree
from gamellm.studio.paths import run_dir, run_file

MAX_WAIT_S = 20.0
POLL_S = 0.25
MAX_IMAGE_BYTES = 64 * 1024 * 1024
MEDIA_TYPES = {".png": "image/png", ".gif": "image/gif"}


def router(tree: RunsTree) -> APIRouter:
    """The routes under /api for the run inspector."""
    api = APIRouter(prefix="/api")

    @api.get("/runs")
    def listing() -> dict[str, Any]:
        return {"root": tree.given.name or ".", "runs": runs.list_runs(tree)}

    @api.get("/run")
    def run(path: str = Query(max_length=1000)) -> dict[str, Any]:
        name = run_dir(tree, path)
        if runs.entry(tree, name)["kind"] == "tuning":
            return runs.tuning_view(tree, name)
        return runs.episodes_view(tree, name)

    @api.get("/run/wait")
    async def wait(
        request: Request,
        path: str = Query(max_length=1000),
        stamp: str = Query(default="", max_length=64),
        wait: float = Query(default=10.0, ge=0.0, le=MAX_WAIT_S),
    ) -> dict[str, Any]:
        folder = tree.path(run_dir(tree, path))
        deadline = time.monotonic() + wait
        current = runs.stamp(folder)
        # a page that went away ends its poll at once (a shutdown does not wait it out)
        while current == stamp and time.monotonic() < deadline:
            await asyncio.sleep(POLL_S)
            if await request.is_disconnected():
                break
            current = runs.stamp(folder)
        return {"stamp": current, "changed": current != stamp}

    @api.get("/run/decisions")
    def decisions(
        path: str = Query(max_length=1000),
        planner: str = Query(max_length=200),
        episode: int = Query(ge=0),
    ) -> dict[str, Any]:
        name = run_dir(tree, path)
        return {
            "decisions": runs.decisions(tree, name, planner, episode),
            "trace": runs.trace(tree, name, planner, episode),
        }

    @api.get("/run/round")
    def round_motion(path: str = Query(max_length=1000), number: int = Query(ge=1)) -> Any:
        data = runs.round_motion(tree, run_dir(tree, path), number)
        if data is None:
            raise not_found(f"round {number}")
        return data

    @api.get("/run/file")
    def file(path: str = Query(max_length=1000), name: str = Query(max_length=300)) -> Any:
        target = run_file(tree, run_dir(tree, path), name, runs.IMAGE_SUFFIXES)
        try:
            content = tree.read_bytes(target, MAX_IMAGE_BYTES)
        except OSError:
            raise not_found(f"file {name!r}") from None
        media = MEDIA_TYPES.get(target[target.rfind(".") :].lower(), "application/octet-stream")
        return Response(content, media_type=media, headers={"Cache-Control": "no-cache"})

    return api
