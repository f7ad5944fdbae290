"""A tuning cell: one `gamellm tune SCENARIO --feedback auto` run, written to its folder.

The run is the command's own (`tune()` with the same tuner, settings and automatic feedback),
so the folder is the one `gamellm tune` writes and resumes; the cell's row is read back from
it (`tuning_row`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from gamellm.design.tuning import BaselineTuner, LLMTuner, auto_feedback, tune
from gamellm.design.tuning.rundir import RunDir, TuningRun
from gamellm.errors import InputError
from gamellm.games.trajectory import load_scenario
from gamellm.llm import Usage

#: a tuning run that ended one of these ways is finished (a resume would not change it); one
#: that "failed" (the model gave no usable answer, its server could not be reached, its budget
#: ran out) is continued by a resume, as `gamellm tune --resume` does
FINISHED = ("met", "accepted", "stopped", "exhausted")


def run_tuning(params: Mapping[str, Any], out_dir: Path, client: Any = None) -> dict[str, Any]:
    """Run (or resume) the tuning cell `params` in `out_dir`; its row."""
    scenario = load_scenario(str(params["source"]))
    seed = int(params["seed"])
    if params["tuner"] == "llm":
        tuner: Any = LLMTuner(
            client,
            scenario,
            str(params["goal"]),
            temperature=float(params["temperature"]),
            seed=seed,
        )
    else:
        tuner = BaselineTuner(scenario, seed=seed)
    settings = {
        "model": params["spec"] if params["tuner"] == "llm" else None,
        "seed": seed,
        "temperature": float(params["temperature"]),
    }
    tune(
        scenario,
        tuner,
        out_dir,
        goal=str(params["goal"]),
        rounds=int(params["rounds"]),
        feedback=auto_feedback,
        feedback_mode="auto",
        resume=True,
        settings=settings,
    )
    return tuning_row(out_dir)


def tuning_row(folder: Path) -> dict[str, Any]:
    """What a tuning run folder says: status, success, rounds played, model usage (its
    run.json and history read through their models; a folder without them is "missing")."""
    run_dir = RunDir(folder)
    try:
        if not run_dir.history_file.exists():
            raise InputError(f"{run_dir.history_file}: missing")
        run = run_dir.parse_run(TuningRun)
        history = run_dir.read_history()
    except InputError:
        return {"status": "missing", "success": False, "rounds": 0, "llm": Usage().as_dict()}
    usage = Usage.total(r.llm for r in history)
    met = [r.round for r in history if r.expectation_met]
    return {
        "status": run.status,
        "success": bool(run.success),
        "rounds": len(history),
        "rounds_to_success": met[0] if met else None,
        "message": run.message,
        "llm": usage.as_dict(),
    }
