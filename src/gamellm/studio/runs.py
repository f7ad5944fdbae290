"""Run folders read as data for the inspector: the list, one run, its decisions, a change stamp.

Only files are read (run.json, summary.json, episodes.jsonl, decisions.jsonl, history.json,
plots/): no task code is imported, so a run of any task opens. Nothing is written: a torn last
line of a run still being written is skipped, not repaired. A run still running has no
summary.json yet; its per-planner counts are then tallied from episodes.jsonl as they come.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from pathlib import Path
from typing import Any

from gamellm.design.tuning.rundir import HISTORY_FILE
from gamellm.harness.store import DECISIONS_FILE, EPISODES_FILE, PLOTS_DIR, SUMMARY_FILE
from gamellm.runfolder import RUN_FILE
from gamellm.studio.paths import relative_name

MAX_DEPTH = 3  # run folders are listed this deep below --runs (sweeps keep cells in subfolders)
WATCHED = (RUN_FILE, SUMMARY_FILE, EPISODES_FILE, DECISIONS_FILE, HISTORY_FILE)
IMAGE_SUFFIXES = (".png", ".gif")


def read_json(path: Path) -> Any:
    """A JSON file's content, or None when it is missing or unreadable."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def read_lines(path: Path) -> list[dict[str, Any]]:
    """The whole JSON-object lines of a JSON-lines file (torn or odd lines skipped)."""
    try:
        text = path.read_text(encoding="utf-8")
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
    """Changes whenever one of the run's files changes (size or modification time)."""
    parts = []
    for name in WATCHED:
        try:
            info = (folder / name).stat()
        except OSError:
            parts.append(f"{name}:-")
            continue
        parts.append(f"{name}:{info.st_size}:{info.st_mtime_ns}")
    return hashlib.sha1("|".join(parts).encode()).hexdigest()[:16]


def _run_folders(root: Path) -> list[Path]:
    found: list[Path] = []

    def visit(folder: Path, depth: int) -> None:
        try:
            children = sorted(folder.iterdir())
        except OSError:
            return
        for child in children:
            if child.is_symlink() or not child.is_dir():
                continue
            if (child / RUN_FILE).is_file():
                found.append(child)
            elif depth < MAX_DEPTH:
                visit(child, depth + 1)

    if root.is_dir():
        visit(root, 1)
    return found


def list_runs(root: Path) -> list[dict[str, Any]]:
    """Every run folder below `root`, newest first, with what the list shows."""
    out = [entry(root, folder) for folder in _run_folders(root)]
    return sorted(out, key=lambda e: (e["created"] or "", e["path"]), reverse=True)


def entry(root: Path, folder: Path) -> dict[str, Any]:
    """One line of the list: kind, task, planners, episodes, model, date, status."""
    stored = read_json(folder / RUN_FILE)
    stored = stored if isinstance(stored, dict) else {}
    arguments = _mapping(stored.get("arguments"))
    kind = stored.get("kind")
    line: dict[str, Any] = {
        "path": relative_name(root, folder),
        "kind": kind if isinstance(kind, str) else "unknown",
        "created": stored.get("created") if isinstance(stored.get("created"), str) else None,
        "status": stored.get("status"),
        "message": stored.get("message"),
        "model": arguments.get("model"),
    }
    if kind == "tuning":
        history = read_json(folder / HISTORY_FILE)
        line.update(
            task="tune",
            scenario=arguments.get("scenario"),
            planners=[arguments.get("tuner")],
            episodes=len(history) if isinstance(history, list) else 0,
            episodes_label="rounds",
        )
    else:
        planners = arguments.get("planners")
        planners = planners if isinstance(planners, list) else []
        count = arguments.get("episodes")
        finished = [r for r in read_lines(folder / EPISODES_FILE) if r.get("planner") in planners]
        line.update(
            task=arguments.get("task"),
            planners=planners,
            episodes=len(finished),
            episodes_planned=count * len(planners) if isinstance(count, int) else None,
            episodes_label="episodes",
        )
    return line


def _tally(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per planner: episodes finished, outcome counts and model totals (a running run)."""
    rows: dict[str, dict[str, Any]] = {}
    for record in records:
        planner = str(record.get("planner"))
        row = rows.setdefault(
            planner, {"planner": planner, "episodes": 0, "outcomes": Counter(), "llm": Counter()}
        )
        row["episodes"] += 1
        row["outcomes"][str(record.get("outcome"))] += 1
        for key, value in _mapping(record.get("llm")).items():
            if isinstance(value, int | float) and not isinstance(value, bool):
                row["llm"][key] += value
    return [
        {**row, "outcomes": dict(row["outcomes"]), "llm": dict(row["llm"])} for row in rows.values()
    ]


def episodes_view(root: Path, folder: Path) -> dict[str, Any]:
    """An episodes run: what it is, its summary (or live tallies), its episodes and plots."""
    stored = read_json(folder / RUN_FILE) or {}
    summary = read_json(folder / SUMMARY_FILE)
    records = read_lines(folder / EPISODES_FILE)
    counts = Counter(
        (str(d.get("planner")), d.get("episode")) for d in read_lines(folder / DECISIONS_FILE)
    )
    plots = _images(folder)
    episodes = []
    for record in sorted(records, key=lambda r: (str(r.get("planner")), r.get("episode", 0))):
        planner, number = str(record.get("planner")), record.get("episode")
        plot = f"{PLOTS_DIR}/{planner}-episode{number:04d}.png" if isinstance(number, int) else ""
        episodes.append(
            {
                "planner": planner,
                "episode": number,
                "seed": record.get("seed"),
                "outcome": record.get("outcome"),
                "decisions": record.get("decisions"),
                "message": record.get("message"),
                "llm": record.get("llm"),
                "logged_decisions": counts.get((planner, number), 0),
                "plot": plot if plot in plots else None,
            }
        )
    return {
        **entry(root, folder),
        "run": stored,
        "summaries": summary.get("summaries") if isinstance(summary, dict) else None,
        "paired": summary.get("paired") if isinstance(summary, dict) else None,
        "reference": summary.get("reference") if isinstance(summary, dict) else None,
        "live": _tally(records),
        "episodes_list": episodes,
        "plots": [p for p in plots if "-episode" not in p],
        "stamp": stamp(folder),
    }


def _images(folder: Path) -> list[str]:
    plots = folder / PLOTS_DIR
    if not plots.is_dir() or plots.is_symlink():
        return []
    return sorted(
        f"{PLOTS_DIR}/{p.name}"
        for p in plots.iterdir()
        if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file() and not p.is_symlink()
    )


def tuning_view(root: Path, folder: Path) -> dict[str, Any]:
    """A tuning run: what it is and its rounds (history.json)."""
    history = read_json(folder / HISTORY_FILE)
    return {
        **entry(root, folder),
        "run": read_json(folder / RUN_FILE) or {},
        "history": history if isinstance(history, list) else [],
        "evolution_plot": "params_evolution.png"
        if (folder / "params_evolution.png").is_file()
        else None,
        "stamp": stamp(folder),
    }


def decisions(folder: Path, planner: str, episode: int) -> list[dict[str, Any]]:
    """The logged decisions of one episode, in order, each with its chosen cell located."""
    out = []
    for line in read_lines(folder / DECISIONS_FILE):
        if str(line.get("planner")) != planner or line.get("episode") != episode:
            continue
        out.append({**line, "chosen_index": _chosen_index(line)})
    return sorted(out, key=_decision_number)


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


def round_motion(folder: Path, number: int) -> dict[str, Any] | None:
    """A tuning round's trajectories from round_NN/result.json: times and states per car."""
    result = read_json(folder / f"round_{number:02d}" / "result.json")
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
