"""Run folders read as data for the inspector: the list, one run, its episodes, a change stamp.

Only files are read (run.json, summary.json, episodes.jsonl, decisions.jsonl, history.json,
round_NN/, plots/), every one through `files.RunsTree` (no symbolic link is followed, nothing
outside the runs folder is read). No task code is needed, so a run of any task opens; the
paper's reference figures come from the task when it is installed. Nothing is written: a torn
last line of a run still being written is skipped, not repaired. A run still running has no
summary.json yet; its per-planner counts are then tallied from episodes.jsonl as they come.
What does not fit its published format is listed in the view's `problems` (`studio.checks`).
"""

from __future__ import annotations

import hashlib
import json
import os
import stat
from collections import Counter
from pathlib import Path
from typing import Any

from gamellm.design.tuning.flags import history_flags
from gamellm.design.tuning.rundir import HISTORY_FILE
from gamellm.harness.store import DECISIONS_FILE, EPISODES_FILE, PLOTS_DIR, SUMMARY_FILE
from gamellm.runfolder import RUN_FILE, effective_status
from gamellm.studio.checks import folder_problems
from gamellm.studio.files import RunsTree

MAX_DEPTH = 3  # run folders are listed this deep below --runs (sweeps keep cells in subfolders)
WATCHED = (RUN_FILE, SUMMARY_FILE, EPISODES_FILE, DECISIONS_FILE, HISTORY_FILE)
IMAGE_SUFFIXES = (".png", ".gif")
EVOLUTION_PLOT = "params_evolution.png"


def read_json(tree: RunsTree, name: str) -> Any:
    """A JSON file's content, or None when it is missing, refused or unreadable."""
    try:
        return json.loads(tree.read_text(name))
    except (OSError, ValueError):
        return None


def read_lines(tree: RunsTree, name: str) -> list[dict[str, Any]]:
    """The whole JSON-object lines of a JSON-lines file (torn or odd lines skipped)."""
    try:
        text = tree.read_text(name)
    except OSError:
        return []
    out = []
    for line in text.splitlines():
        try:
            record = json.loads(line)
        except ValueError:
            continue
        if isinstance(record, dict):
            out.append(record)
    return out


def stamp(folder: Path) -> str:
    """Changes whenever one of the run's files changes (size or modification time); a link
    counts as missing (lstat only: nothing is followed)."""
    parts = []
    for name in WATCHED:
        try:
            info = os.stat(folder / name, follow_symlinks=False)
        except OSError:
            info = None
        if info is None or not stat.S_ISREG(info.st_mode):
            parts.append(f"{name}:-")
            continue
        parts.append(f"{name}:{info.st_size}:{info.st_mtime_ns}")
    return hashlib.sha1("|".join(parts).encode()).hexdigest()[:16]


def run_folders(tree: RunsTree) -> list[str]:
    """Every run folder below the root by name: folders holding a regular run.json, reached
    without following a link, at most MAX_DEPTH deep."""
    found: list[str] = []

    def visit(name: str, depth: int) -> None:
        try:
            children = [e for e in tree.entries(name) if e.kind == "dir"]
        except OSError:
            return
        for child in children:
            inner = f"{name}/{child.name}" if name else child.name
            try:
                files = {e.name for e in tree.entries(inner) if e.kind == "file"}
            except OSError:
                continue
            if RUN_FILE in files:
                found.append(inner)
            elif depth < MAX_DEPTH:
                visit(inner, depth + 1)

    visit("", 1)
    return found


def list_runs(tree: RunsTree) -> list[dict[str, Any]]:
    """Every run folder below the root, newest first, with what the list shows."""
    out = [entry(tree, run) for run in run_folders(tree)]
    return sorted(out, key=lambda e: (e["created"] or "", e["path"]), reverse=True)


def _planners(stored: dict[str, Any]) -> list[str]:
    planners = _mapping(stored.get("arguments")).get("planners")
    return [str(p) for p in planners] if isinstance(planners, list) else []


def entry(tree: RunsTree, run: str) -> dict[str, Any]:
    """One line of the list: kind, task, planners, episodes, model, date, status (a run whose
    owner is gone without a word reads as interrupted)."""
    stored = _mapping(read_json(tree, f"{run}/{RUN_FILE}"))
    arguments = _mapping(stored.get("arguments"))
    kind = stored.get("kind")
    line: dict[str, Any] = {
        "path": run,
        "kind": kind if isinstance(kind, str) else "unknown",
        "created": stored.get("created") if isinstance(stored.get("created"), str) else None,
        "status": effective_status(stored) if isinstance(stored.get("status"), str) else None,
        "message": stored.get("message"),
        "model": arguments.get("model"),
    }
    if kind == "tuning":
        history = read_json(tree, f"{run}/{HISTORY_FILE}")
        line.update(
            task="tune",
            scenario=arguments.get("scenario"),
            planners=[arguments.get("tuner")],
            episodes=len(history) if isinstance(history, list) else 0,
            episodes_label="rounds",
        )
    else:
        planners = _planners(stored)
        count = arguments.get("episodes")
        records = read_lines(tree, f"{run}/{EPISODES_FILE}")
        finished = [r for r in records if not planners or r.get("planner") in planners]
        line.update(
            task=arguments.get("task"),
            planners=planners,
            episodes=len(finished),
            episodes_planned=count * len(planners) if isinstance(count, int) else None,
            reference_episodes=len(records) - len(finished),
            episodes_label="episodes",
        )
    return line


def _tally(records: list[dict[str, Any]], planners: list[str]) -> list[dict[str, Any]]:
    """Per planner: episodes finished, outcome counts and model totals (a running run)."""
    rows: dict[str, dict[str, Any]] = {}
    for record in records:
        planner = str(record.get("planner"))
        row = rows.setdefault(
            planner,
            {
                "planner": planner,
                "reference": bool(planners) and planner not in planners,
                "episodes": 0,
                "outcomes": Counter(),
                "llm": Counter(),
            },
        )
        row["episodes"] += 1
        row["outcomes"][str(record.get("outcome"))] += 1
        for key, value in _mapping(record.get("llm")).items():
            if isinstance(value, int | float) and not isinstance(value, bool):
                row["llm"][key] += value
    return [
        {**row, "outcomes": dict(row["outcomes"]), "llm": dict(row["llm"])} for row in rows.values()
    ]


def _plot_of(record: dict[str, Any], run: str, plots: set[str]) -> str | None:
    """An episode's plot, by its name inside the run folder: the one the record names, the
    planner's own (plots/PLANNER-episodeNNNN.png), or the episode's (plots/episode_NNN.png)."""
    planner, number = str(record.get("planner")), record.get("episode")
    named = record.get("plot")
    candidates = []
    if isinstance(named, str) and named:
        tail = named.replace("\\", "/").rpartition(f"/{PLOTS_DIR}/")[2]
        candidates.append(f"{PLOTS_DIR}/{tail}")
    if isinstance(number, int) and not isinstance(number, bool):
        candidates += [
            f"{PLOTS_DIR}/{planner}-episode{number:04d}.png",
            f"{PLOTS_DIR}/episode_{number:03d}.png",
        ]
    return next((c for c in candidates if c in plots), None)


def episodes_view(tree: RunsTree, run: str) -> dict[str, Any]:
    """An episodes run: what it is, its summary (or live tallies), its episodes and plots."""
    stored = _mapping(read_json(tree, f"{run}/{RUN_FILE}"))
    planners = _planners(stored)
    summary = read_json(tree, f"{run}/{SUMMARY_FILE}")
    summary = summary if isinstance(summary, dict) else None
    records = read_lines(tree, f"{run}/{EPISODES_FILE}")
    counts = Counter(
        (str(d.get("planner")), d.get("episode"))
        for d in read_lines(tree, f"{run}/{DECISIONS_FILE}")
    )
    plots = set(_images(tree, run))
    order = {p: i for i, p in enumerate(planners)}
    episodes, attached = [], set()
    for record in sorted(
        records,
        key=lambda r: (
            str(r.get("planner")) in order,  # the reference rows first, as the run played them
            order.get(str(r.get("planner")), -1),
            str(r.get("planner")),
            r.get("episode", 0) if isinstance(r.get("episode"), int) else 0,
        ),
    ):
        planner, number = str(record.get("planner")), record.get("episode")
        plot = _plot_of(record, run, plots)
        if plot is not None:
            attached.add(plot)
        trace = record.get("trace")
        episodes.append(
            {
                "planner": planner,
                "reference": bool(planners) and planner not in planners,
                "episode": number,
                "seed": record.get("seed"),
                "outcome": record.get("outcome"),
                "decisions": record.get("decisions"),
                "message": record.get("message"),
                "llm": record.get("llm"),
                "logged_decisions": counts.get((planner, number), 0),
                "trace_steps": len(trace) if isinstance(trace, list) else 0,
                "plot": plot,
            }
        )
    reference = summary.get("reference") if summary else None
    return {
        **entry(tree, run),
        "run": stored,
        "summaries": summary.get("summaries") if summary else None,
        "paired": summary.get("paired") if summary else None,
        "reference": reference,
        "reference_planners": sorted({e["planner"] for e in episodes if e["reference"]}),
        "paper": paper_figures(_mapping(stored.get("arguments")).get("task")),
        "live": _tally(records, planners),
        "episodes_list": episodes,
        "plots": sorted(plots - attached),  # the run's own figures (one per episode: attached)
        "problems": folder_problems(tree, run),
        "stamp": stamp(tree.path(run)),
    }


def paper_figures(task_name: Any) -> dict[str, Any] | None:
    """The paper's figures for the task's runs ({source, figures: {figure: {planner: value}}}),
    or None: an unknown task, one that cannot be imported, or one without them."""
    if not isinstance(task_name, str) or not task_name:
        return None
    from gamellm.harness.registry import get_task

    try:
        task = get_task(task_name)
    except Exception:  # a plug-in task that is missing or broken: the run opens all the same
        return None
    figures = getattr(task, "paper_figures", None)
    if not figures:
        return None
    return {
        "source": str(getattr(task, "paper_source", "") or "the paper"),
        "figures": {str(k): {str(p): float(v) for p, v in m.items()} for k, m in figures.items()},
    }


def _images(tree: RunsTree, run: str) -> list[str]:
    try:
        found = tree.entries(f"{run}/{PLOTS_DIR}")
    except OSError:
        return []
    return sorted(
        f"{PLOTS_DIR}/{e.name}"
        for e in found
        if e.kind == "file" and e.name.lower().endswith(IMAGE_SUFFIXES)
    )


def tuning_view(tree: RunsTree, run: str) -> dict[str, Any]:
    """A tuning run: what it is, its rounds (history.json) with their flags, and the scene the
    page draws the rounds on (None when the run's scenario cannot be read here)."""
    from gamellm.studio.scenarios import scenario_of_run, scene_view

    history = read_json(tree, f"{run}/{HISTORY_FILE}")
    history = [r for r in history if isinstance(r, dict)] if isinstance(history, list) else []
    stored = _mapping(read_json(tree, f"{run}/{RUN_FILE}"))
    scene, scene_error = None, None
    try:
        scene = scene_view(scenario_of_run(tree, run, stored))
    except Exception as exc:  # shown on the page, the rounds' table still opens
        scene_error = " ".join(str(exc).split()) or type(exc).__name__
    for record, flags in zip(history, history_flags(history), strict=True):
        record["flags"] = flags
    return {
        **entry(tree, run),
        "run": stored,
        "history": history,
        "scene": scene,
        "scene_error": scene_error,
        "evolution_plot": EVOLUTION_PLOT if tree.is_file(f"{run}/{EVOLUTION_PLOT}") else None,
        "problems": folder_problems(tree, run),
        "stamp": stamp(tree.path(run)),
    }


def decisions(tree: RunsTree, run: str, planner: str, episode: int) -> list[dict[str, Any]]:
    """The logged decisions of one episode, in order, each with its chosen cell located."""
    out = []
    for line in read_lines(tree, f"{run}/{DECISIONS_FILE}"):
        if str(line.get("planner")) != planner or line.get("episode") != episode:
            continue
        out.append({**line, "chosen_index": _chosen_index(line)})
    return sorted(out, key=_decision_number)


def trace(tree: RunsTree, run: str, planner: str, episode: int) -> list[dict[str, Any]]:
    """The decision trace an episode record keeps (every joint action and when it was taken;
    tasks such as transport record it for every planner, model or not)."""
    for record in read_lines(tree, f"{run}/{EPISODES_FILE}"):
        if str(record.get("planner")) == planner and record.get("episode") == episode:
            steps = record.get("trace")
            return [s for s in steps if isinstance(s, dict)] if isinstance(steps, list) else []
    return []


def _decision_number(line: dict[str, Any]) -> int:
    number = line.get("decision")
    return number if isinstance(number, int) else 0


def _mapping(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _chosen_index(line: dict[str, Any]) -> dict[str, int] | None:
    """Per player, the row/column of the chosen action in the designed table: among the
    options pruning kept (`kept`), else among the options as shown."""
    options, chosen = line.get("kept") or line.get("options"), line.get("chosen")
    if not isinstance(options, dict) or not isinstance(chosen, dict):
        return None
    out = {}
    for player, labels in options.items():
        if isinstance(labels, list) and chosen.get(player) in labels:
            out[str(player)] = labels.index(chosen[player])
    return out


def round_motion(tree: RunsTree, run: str, number: int) -> dict[str, Any] | None:
    """A tuning round's trajectories from round_NN/result.json: times and states per car."""
    result = read_json(tree, f"{run}/round_{number:02d}/result.json")
    if not isinstance(result, dict):
        return None
    players = {}
    trajectories = result.get("trajectories")
    for name, data in (trajectories if isinstance(trajectories, dict) else {}).items():
        if isinstance(data, dict) and isinstance(data.get("states"), list):
            players[str(name)] = {"t": data.get("t") or [], "states": data["states"]}
    return {
        "round": number,
        "success": bool(result.get("success")),
        "status": result.get("status"),
        "message": result.get("message"),
        "players": players,
    }
