"""gamellm studio: the human-in-the-loop tuner and the run inspector as a local web app.

`create_app(StudioConfig(runs=...))` builds the ASGI app (FastAPI): a JSON API over the tuning
step API (`gamellm.design.tuning.session`) and over run folders read as data, plus one plain
HTML/CSS/JS page shipped in `static/` (no build step, nothing loaded from elsewhere).
`gamellm studio` serves it with uvicorn (`server.serve`). Needs the `studio` extra.
"""

from __future__ import annotations

from gamellm.studio.app import create_app
from gamellm.studio.config import StudioConfig

__all__ = ["StudioConfig", "create_app"]
