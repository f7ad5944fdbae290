"""The tuning page's API: scenarios, starting or reopening a run, and the round's actions."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Query

from gamellm.errors import InputError
from gamellm.studio import jobs
from gamellm.studio.errors import not_found
from gamellm.studio.models import Design, Edit, NewTuning, OpenRun, ScenarioText, Verdict
from gamellm.studio.scenarios import parse_text, scene_view, shipped, shipped_text
from gamellm.studio.sessions import Sessions, scenario_error

MAX_WAIT_S = 20.0


def router(sessions: Sessions) -> APIRouter:
    """The routes under /api for the tuning page."""
    api = APIRouter(prefix="/api")

    @api.get("/config")
    def config() -> dict[str, Any]:
        offered = sessions.config.offered
        return {
            "model": offered[0],
            "models": list(offered),
            "tuners": ["llm", "baseline"],
            "runs": sessions.tree.given.name or ".",
        }

    @api.get("/scenarios")
    def scenarios() -> dict[str, Any]:
        return {"scenarios": shipped()}

    @api.get("/scenarios/{name}")
    def scenario(name: str) -> dict[str, Any]:
        try:
            text = shipped_text(name)
        except InputError:
            raise not_found(f"scenario {name!r}") from None
        return {"name": name, "yaml": text, "scene": scene_view(parse_text(text, f"{name}.yaml"))}

    @api.post("/scenarios/check")
    def check(body: ScenarioText) -> dict[str, Any]:
        try:
            parsed = parse_text(body.yaml)
        except InputError as exc:
            raise scenario_error(exc, body.yaml) from None
        return {"ok": True, "scene": scene_view(parsed)}

    @api.post("/tuning", status_code=201)
    def create(body: NewTuning) -> dict[str, Any]:
        live = sessions.create(
            scenario=body.scenario,
            yaml_text=body.yaml,
            goal=body.goal,
            tuner=body.tuner,
            model=body.model,
            rounds=body.rounds,
            seed=body.seed,
            temperature=body.temperature,
        )
        return live.view()

    @api.post("/tuning/open")
    def reopen(body: OpenRun) -> dict[str, Any]:
        return sessions.open(body.path).view()

    @api.get("/tuning/{ident}")
    async def state(
        ident: str,
        since: int = Query(default=-1, ge=-1),
        wait: float = Query(default=0.0, ge=0.0, le=MAX_WAIT_S),
        known: int | None = Query(default=None, ge=0),
    ) -> dict[str, Any]:
        return await sessions.get(ident).wait(since, wait, known)

    @api.post("/tuning/{ident}/design", status_code=202)
    def design(ident: str, body: Design) -> dict[str, Any]:
        live = sessions.get(ident)
        jobs.design(live, body.rounds)
        return live.view()

    @api.post("/tuning/{ident}/edit", status_code=202)
    def edit(ident: str, body: Edit) -> dict[str, Any]:
        live = sessions.get(ident)
        jobs.edit(live, body.params)
        return live.view()

    @api.post("/tuning/{ident}/feedback", status_code=202)
    def feedback(ident: str, body: Verdict) -> dict[str, Any]:
        live = sessions.get(ident)
        jobs.feedback(live, body.decision, body.text, body.design_next)
        return live.view()

    @api.get("/tuning/{ident}/rounds/{number}")
    def motion(ident: str, number: int) -> dict[str, Any]:
        live = sessions.get(ident)
        data = live.motion_of(number) if number >= 1 else None
        if data is None:
            raise not_found(f"round {number}")
        return data

    return api
