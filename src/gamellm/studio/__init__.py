"""gamellm studio: the human-in-the-loop tuner and the run inspector as a local web app.

`create_app(StudioConfig(runs=...))` builds the ASGI app (FastAPI): a JSON API over the tuning
step API (`gamellm.design.tuning.session`) and over run folders read as data, plus one plain
HTML/CSS/JS page shipped in `static/` (no build step, nothing loaded from elsewhere).
`gamellm studio` serves it with uvicorn (`server.serve`). Needs the `studio` extra.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from gamellm.studio.app import create_app
    from gamellm.studio.config import StudioConfig

__all__ = ["StudioConfig", "create_app"]


def __getattr__(name: str) -> Any:
    """Import the app on first use, so that `gamellm.studio.models` (the request formats,
    listed by `gamellm schema`) needs pydantic only, not the studio extra."""
    if name == "create_app":
        from gamellm.studio.app import create_app

        return create_app
    if name == "StudioConfig":
        from gamellm.studio.config import StudioConfig

        return StudioConfig
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
