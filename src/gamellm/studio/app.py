"""The studio's ASGI app: the guard, the two APIs, the page and its static files.

Every JSON answer passes the `files.Redactor` on its way out: the page sees names relative to
the runs folder, never the server's absolute paths.
"""

from __future__ import annotations

import os
import sys
from importlib import resources
from pathlib import Path
from typing import Any

from fastapi import FastAPI
from fastapi.responses import FileResponse, JSONResponse
from fastapi.staticfiles import StaticFiles

import gamellm
from gamellm import __version__
from gamellm.figures import new_figure
from gamellm.studio import errors, routes_runs, routes_tuning
from gamellm.studio.config import StudioConfig
from gamellm.studio.files import Redactor, RunsTree
from gamellm.studio.security import Guard
from gamellm.studio.sessions import Sessions


def static_dir() -> Path:
    """The page's files, shipped as package data."""
    return Path(str(resources.files("gamellm.studio") / "static"))


def warm_up() -> None:
    """Load matplotlib (the cars' colours, the round plots) before the first request, so that
    the first Design does not wait for it."""
    import matplotlib.colors  # noqa: F401

    new_figure(1, 1)


def redactor_for(tree: RunsTree) -> Redactor:
    """What is taken out of the answers: the runs folder, and the server's other folders (the
    package, the Python environment, the working folder, the home folder)."""
    package = Path(gamellm.__file__).resolve().parent
    others = [package.parent, Path(sys.prefix), Path.cwd(), Path(os.path.expanduser("~"))]
    return Redactor(tree, tuple(p for p in others if len(p.parts) > 2))


def create_app(config: StudioConfig) -> FastAPI:
    """The app for `config`: every request passes the guard (`security`) first."""
    tree = RunsTree(config.runs)
    redactor = redactor_for(tree)

    class Redacted(JSONResponse):
        def render(self, content: Any) -> bytes:
            return super().render(redactor.value(content))

    app = FastAPI(
        title="gamellm studio",
        version=__version__,
        docs_url=None,
        redoc_url=None,
        openapi_url=None,
        default_response_class=Redacted,
    )
    sessions = Sessions(config, tree)
    app.state.sessions = sessions
    errors.install(app, redactor.text)
    app.include_router(routes_tuning.router(sessions))
    app.include_router(routes_runs.router(tree))
    static = static_dir()

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(static / "index.html", headers={"Cache-Control": "no-cache"})

    app.mount("/static", StaticFiles(directory=static), name="static")
    app.add_middleware(
        Guard,
        token=config.token,
        allowed_hosts=config.allowed_hosts,
        max_body_bytes=config.max_body_bytes,
    )
    return app
