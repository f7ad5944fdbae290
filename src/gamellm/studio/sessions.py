"""Starting and reopening tuning runs from the page, with the settings `gamellm tune` records.

A new run goes to `--runs/tune-SCENARIO-TIME` (the CLI's default name), with the fingerprint
`gamellm tune` writes (scenario, goal, tuner, resolved model spec, seed, temperature) and
feedback "human", so `gamellm tune SCENARIO --out DIR --resume` (with the same --model, --seed
and --temperature) continues it. An uploaded or edited scenario is kept in the run folder as
scenario.yaml and the run is started from that file, so the CLI resumes it from there. Any
tuning run below `--runs` (one the CLI started included) reopens here as a `--resume` would,
unless it holds a symbolic link or was tuned with a model this studio does not offer (403): the
models are the ones fixed when the server started (`StudioConfig.offered`), whatever a request
or a run folder names.
"""

from __future__ import annotations

import re
import secrets
import shutil
import threading
import time
from pathlib import Path
from typing import Any

from gamellm.design.tuning.baseline import BaselineTuner
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.loop import scenario_goal
from gamellm.design.tuning.rundir import RUN_KIND
from gamellm.design.tuning.session import TuningSession
from gamellm.errors import InputError
from gamellm.games.trajectory import list_scenarios, load_scenario
from gamellm.games.trajectory.scenario import Scenario
from gamellm.llm import LLMConfigError
from gamellm.studio.config import StudioConfig
from gamellm.studio.errors import StudioError, field_of, not_found
from gamellm.studio.files import RunsTree
from gamellm.studio.live import LiveRun
from gamellm.studio.paths import run_dir
from gamellm.studio.progress import ProgressClient
from gamellm.studio.runs import read_json
from gamellm.studio.scenarios import (
    MAX_SCENARIO_BYTES,
    UPLOAD_NAME,
    locate,
    parse_text,
    scenario_of_run,
)

TUNERS = ("llm", "baseline")


_SOURCE = re.compile(r"^[^\s:]+\.ya?ml: ")
_AT = re.compile(r"\(line (\d+), column \d+\)")


def scenario_error(exc: InputError, text: str | None) -> StudioError:
    """422 naming the scenario field (and its line in the YAML text, when there is one); the
    file name in front of the message is left out, the page shows the text itself."""
    message = _SOURCE.sub("", " ".join(str(exc).split()), count=1)
    field = field_of(message)
    if text is None:
        return StudioError(422, message, "scenario")
    line = locate(text, field)
    at = _AT.search(message)
    if line is None and at is not None:
        line = int(at.group(1))
    return StudioError(422, message, "yaml", line=line, yaml_field=field)


def _safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_-]+", "-", name).strip("-")[:40] or "scenario"


class Sessions:
    """The tuning runs open in this studio, by id and by run folder."""

    def __init__(self, config: StudioConfig, tree: RunsTree | None = None) -> None:
        self.config = config
        self.tree = tree if tree is not None else RunsTree(config.runs)
        self._by_id: dict[str, LiveRun] = {}
        self._by_path: dict[str, str] = {}
        self._lock = threading.Lock()
        self._opening = threading.Lock()

    def get(self, ident: str) -> LiveRun:
        live = self._by_id.get(ident)
        if live is None:
            raise not_found(f"tuning session {ident!r}")
        return live

    def model_spec(self, spec: str | None) -> str:
        """The offered spec a request names (the first offered when it names none); 403 for
        any other: the models are fixed by whoever started the server."""
        offered = self.config.offered
        if spec is None or not spec.strip():
            return offered[0]
        if spec not in offered:  # exactly as offered: nothing is parsed from the request
            raise StudioError(
                403,
                f"model: {_short(spec)!r} is not offered by this studio (offered: "
                f"{', '.join(offered)}); the models are chosen with --model when it starts",
                "model",
            )
        return spec

    def create(
        self,
        *,
        scenario: str | None,
        yaml_text: str | None,
        goal: str | None,
        tuner: str,
        model: str | None,
        rounds: int,
        seed: int | None,
        temperature: float,
    ) -> LiveRun:
        """Start a tuning run (nothing is played yet: `jobs.design` plays round 1)."""
        if tuner not in TUNERS:
            raise StudioError(422, f"tuner: must be one of {', '.join(TUNERS)}", "tuner")
        if (scenario is None) == (yaml_text is None):
            raise StudioError(
                422, "scenario: give a shipped scenario name or YAML text", "scenario"
            )
        checked = self.model_spec(model)  # a spec not offered is refused, whatever the tuner
        spec = checked if tuner == "llm" else None
        if scenario is not None and scenario not in list_scenarios():
            known = ", ".join(list_scenarios())
            raise StudioError(
                422, f"scenario: no shipped scenario {scenario!r} (shipped: {known})", "scenario"
            )
        try:
            parsed = (
                parse_text(yaml_text) if yaml_text is not None else load_scenario(scenario or "")
            )
        except InputError as exc:
            raise scenario_error(exc, yaml_text) from None
        try:
            goal_text = scenario_goal(parsed, goal if goal and goal.strip() else None)
        except InputError:
            raise StudioError(
                422, "goal: say what the cars should do (the scenario has no goal text)", "goal"
            ) from None
        folder = self._new_folder(parsed.name)
        try:
            if yaml_text is not None:
                (folder / UPLOAD_NAME).write_text(yaml_text, encoding="utf-8")
                parsed = parse_text(yaml_text, str(folder / UPLOAD_NAME))
            live = self._start(
                folder,
                parsed,
                goal_text,
                tuner,
                spec,
                rounds,
                seed,
                temperature,
                resume=False,
                yaml_text=yaml_text,
            )
        except BaseException:
            if not (folder / "run.json").exists():
                shutil.rmtree(folder, ignore_errors=True)
            raise
        return live

    def open(self, path: str) -> LiveRun:
        """Reopen the tuning run at `path` below --runs (the live one if already open)."""
        name = run_dir(self.tree, path)
        with self._opening:  # two pages opening one run at once get one session
            ident = self._by_path.get(name)
            if ident is not None:
                return self._by_id[ident]
            return self._reopen(name)

    def _reopen(self, name: str) -> LiveRun:
        stored = read_json(self.tree, f"{name}/run.json")
        if not isinstance(stored, dict) or stored.get("kind") != RUN_KIND:
            raise StudioError(422, f"path: {name} is not a tuning run", "path")
        # The tuning session reads the folder itself (--resume): nothing in it may be a link.
        link = self.tree.links_in(name, depth=2)
        if link is not None:
            raise StudioError(
                403, f"path: {link} is a symbolic link or a special file; not opened", "path"
            )
        arguments = stored.get("arguments")
        arguments = arguments if isinstance(arguments, dict) else {}
        tuner = arguments.get("tuner")
        if tuner not in TUNERS:
            raise StudioError(422, f"path: {name} has an unknown tuner {tuner!r}", "path")
        used = arguments.get("model") if tuner == "llm" else None
        if tuner == "llm" and (not isinstance(used, str) or used not in self.config.offered):
            raise StudioError(
                403,
                f"model: {name} was tuned with {_short(str(used))!r}, which this studio does "
                f"not offer; start gamellm studio with --model {_short(str(used))} to go on",
                "model",
            )
        scenario = scenario_of_run(self.tree, name, stored)
        copy = f"{name}/{UPLOAD_NAME}"
        yaml_text = (
            self.tree.read_text(copy, MAX_SCENARIO_BYTES) if self.tree.is_file(copy) else None
        )
        rounds = stored.get("rounds")
        temperature = arguments.get("temperature", 0.0)
        live = self._start(
            self.tree.path(name),
            scenario,
            str(arguments.get("goal", "")),
            tuner,
            used,
            rounds if isinstance(rounds, int) and rounds >= 1 else 8,
            arguments.get("seed"),
            float(temperature) if isinstance(temperature, int | float) else 0.0,
            resume=True,
            yaml_text=yaml_text,
        )
        session = live.session
        if session.result is None and session.pending is None and not session.can_propose:
            session.exhaust()  # all rounds played: say so, as `gamellm tune --resume` would
            live.publish()
        return live

    def _new_folder(self, name: str) -> Path:
        stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
        base = f"tune-{_safe_name(name)}-{stamp}"
        self.tree.root.mkdir(parents=True, exist_ok=True)
        for n in range(1, 1000):
            folder = self.tree.root / (base if n == 1 else f"{base}-{n}")
            try:
                folder.mkdir()
            except FileExistsError:
                continue
            return folder
        raise StudioError(409, f"runs: cannot make a new folder named {base}")

    def _start(
        self,
        folder: Path,
        scenario: Scenario,
        goal: str,
        tuner_name: str,
        spec: str | None,
        rounds: int,
        seed: int | None,
        temperature: float,
        *,
        resume: bool,
        yaml_text: str | None = None,
    ) -> LiveRun:
        client: ProgressClient | None = None
        tuner: Any
        if tuner_name == "llm":
            try:
                client = ProgressClient(self.config.client_factory(spec, folder))
            except LLMConfigError as exc:
                raise StudioError(422, f"model: {exc}", "model") from None
            tuner = LLMTuner(client, scenario, goal, temperature=temperature, seed=seed)
            client.motion_schema = tuner.motion_schema
        else:
            tuner = BaselineTuner(scenario, seed=0 if seed is None else seed)
        settings = {"model": spec, "seed": seed, "temperature": temperature}
        session = TuningSession(
            scenario,
            tuner,
            folder,
            goal=goal,
            rounds=rounds,
            feedback_mode="human",
            resume=resume,
            settings=settings,
        )
        ident = secrets.token_hex(6)
        name = self.tree.name_of(folder)
        live = LiveRun(
            ident,
            name,
            folder,
            scenario,
            session,
            client,
            {"tuner": tuner_name, **settings},
            tree=self.tree,
            yaml_text=yaml_text,
        )
        with self._lock:
            self._by_id[ident] = live
            self._by_path[name] = ident
        return live


def _short(text: str, limit: int = 120) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 1] + "…"
