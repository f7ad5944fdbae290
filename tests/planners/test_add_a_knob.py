"""Adding a design knob is one edit: a field of `DesignOptions` becomes a flag of every episodes
command, an axis of the sweep file, a property of the published schemas and part of the run
fingerprint, with no other file touched (docs/howto/add-a-knob.md).

The test copies the package, adds one field to the copy's `planners/options.py` (the only file
that differs, which the test checks), and asks a fresh interpreter on the copy what the command
line, the sweep loader, the schemas and a real run folder make of it.
"""

from __future__ import annotations

import filecmp
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import gamellm

PACKAGE = Path(gamellm.__file__).resolve().parent
OPTIONS = Path("planners") / "options.py"
#: the whole edit: one field, as the how-to writes it
NEW_FIELD = """
    bluff: Annotated[
        float,
        Field(ge=0.0, le=1.0),
        Knob(
            "--bluff",
            "share of decisions the LLM planners take at random (default %(default)s)",
            metavar="P",
            omit_default=True,
        ),
    ] = 0.0
"""
ANCHOR = "\n    @model_validator"

PROBE = r"""
import contextlib, io, json, sys
from gamellm.cli import main
from gamellm.planners import DesignOptions
from gamellm.schemas import schema
from gamellm.sweep import expand, parse_sweep

def run(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as exc:
            code = exc.code
    return {"code": code, "stdout": out.getvalue(), "stderr": err.getvalue()}

folder = sys.argv[1]
episodes = ("poacher", "--planner", "direct-llm", "--episodes", "1", "--max-decisions", "1",
            "--model", "null:first", "--no-cache")
grid = {"tasks": "poacher", "planners": ["heuristic", "direct-llm"], "models": "m",
        "bluff": [0.0, 0.5]}
cells = expand(parse_sweep({"models": {"m": {"spec": "null:first"}}, "grid": grid})).cells
print(json.dumps({
    "help": run("poacher", "--help")["stdout"],
    "run": run(*episodes, "--bluff", "0.25", "--out", folder),
    "refused": run(*episodes, "--bluff", "2"),
    "cells": [c.id for c in cells],
    "cell_design": [c.params["design"] for c in cells],
    "grid_schema": schema("sweep")["$defs"]["Grid"]["properties"].get("bluff"),
    "design_schema": DesignOptions.model_json_schema()["properties"].get("bluff"),
    "default_fingerprint": DesignOptions().fingerprint(),
}))
"""


def _differing(left: Path, right: Path) -> list[str]:
    """The files (relative paths) that differ between two trees, or exist in one only."""
    out: list[str] = []

    def walk(cmp: filecmp.dircmp[str], at: Path) -> None:
        out.extend(str(at / name) for name in cmp.diff_files + cmp.left_only + cmp.right_only)
        for name, sub in cmp.subdirs.items():
            walk(sub, at / name)

    walk(filecmp.dircmp(left, right, ignore=["__pycache__"]), Path())
    return sorted(out)


# the run folder is written by the copy with the new knob, which this package's schemas lack
@pytest.mark.broken_run_folders
@pytest.mark.slow
def test_one_new_field_is_a_flag_a_sweep_axis_a_schema_property_and_in_the_fingerprint(tmp_path):
    copy = tmp_path / "src" / "gamellm"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    options = copy / OPTIONS
    text = options.read_text(encoding="utf-8")
    assert text.count(ANCHOR) == 1
    options.write_text(text.replace(ANCHOR, NEW_FIELD + ANCHOR), encoding="utf-8")

    touched = _differing(PACKAGE, copy)
    assert touched == [str(OPTIONS)]
    assert len(touched) == 1  # the number of files touched to add one knob

    env = {**os.environ, "PYTHONPATH": str(copy.parent), "GAMELLM_MODEL": ""}
    env.pop("GAMELLM_TASKS", None)
    env.pop("GAMELLM_CONCEPTS", None)
    done = subprocess.run(
        [sys.executable, "-c", PROBE, str(tmp_path / "run")],
        capture_output=True,
        text=True,
        env=env,
        timeout=240,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    seen = json.loads(done.stdout)

    # the command line: a flag with its help, its range checked in one line
    assert "--bluff P" in seen["help"] and "share of decisions" in seen["help"]
    assert seen["run"]["code"] == 0, seen["run"]["stderr"]
    refused = seen["refused"]
    assert refused["code"] == 2 and "--bluff" in refused["stderr"]
    assert "must be within [0, 1], got 2.0" in refused["stderr"]
    assert "Traceback" not in refused["stderr"]

    # the fingerprint: recorded in run.json; left out at its default, so older runs resume
    run = json.loads((tmp_path / "run" / "run.json").read_text())
    assert run["arguments"]["design"]["bluff"] == 0.25
    assert "bluff" not in seen["default_fingerprint"]

    # the sweep file: an axis of the grid, in the cells' ids and fingerprints
    assert seen["cells"] == [
        "poacher--heuristic--seed-0",
        "poacher--direct-llm--m--seed-0",
        "poacher--direct-llm--m--bluff-0.5--seed-0",
    ]
    assert seen["cell_design"][2]["bluff"] == 0.5

    # the schemas: the sweep grid's axis and the design object's property
    assert seen["grid_schema"] is not None and "--bluff" in seen["grid_schema"]["description"]
    design = seen["design_schema"]
    assert design["maximum"] == 1.0 and design["x-flag"] == "--bluff"
