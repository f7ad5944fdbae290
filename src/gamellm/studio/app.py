"""The studio's ASGI app: the guard, the two APIs, the page and its static files."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

from gamellm import __version__
from gamellm.figures import new_figure
from gamellm.studio import errors, routes_runs, routes_tuning
from gamellm.studio.config import StudioConfig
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


def create_app(config: StudioConfig) -> FastAPI:
    """The app for `config`: every request passes the guard (`security`) first."""
    app = FastAPI(
        title="gamellm studio",
        version=__version__,
        docs_url=None,
        redoc_url=None,
        openapi_url=None,
    )
    sessions = Sessions(config)
    app.state.sessions = sessions
    errors.install(app)
    app.include_router(routes_tuning.router(sessions))
    app.include_router(routes_runs.router(config.runs))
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
