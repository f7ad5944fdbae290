"""run.json as `RunFolder` writes it is a `RunRecord`; a kind's own model narrows it; other
layouts are refused."""

from __future__ import annotations

import json
from typing import Literal

import pytest
from pydantic import ValidationError

from gamellm.errors import InputError
from gamellm.runfolder import RUN_FORMAT, RunFolder, RunRecord
from gamellm.typed import Record


# a run of kind "demo" fits `RunRecord` but is no kind `gamellm schema run` publishes
@pytest.mark.broken_run_folders
def test_a_fresh_and_an_updated_run_json_are_run_records(tmp_path):
    folder = RunFolder(tmp_path / "run")
    folder.open("demo", {"seed": 1, "shape": (2, 3)}, resume=False, extra={"note": "kept"})
    written = json.loads(folder.run_file.read_text(encoding="utf-8"))
    assert written["format"] == RUN_FORMAT and written["arguments"]["shape"] == [2, 3]
    RunRecord.model_validate(written)
    folder.update(status="done", message="2 episodes", episodes=2)
    assert RunRecord.model_validate(folder.read()).model_extra == {"note": "kept", "episodes": 2}
    for key in ("format", "kind", "arguments", "created", "status", "message"):
        with pytest.raises(ValidationError):
            RunRecord.model_validate({k: v for k, v in written.items() if k != key})
    for key, value in (("created", "yesterday"), ("format", "gamellm.run/0")):
        with pytest.raises(ValidationError):
            RunRecord.model_validate({**written, key: value})


class DemoArguments(Record):
    """The demo's arguments."""

    seed: int
    """A seed."""


class DemoRun(RunRecord[DemoArguments]):
    """run.json of the demo."""

    kind: Literal["demo"]
    """The demo."""


@pytest.mark.broken_run_folders
def test_a_kinds_model_narrows_the_run_and_a_resume_is_read_with_it(tmp_path):
    folder = RunFolder(tmp_path / "run")
    folder.open("demo", {"seed": 1}, resume=False)
    assert folder.parse_run(DemoRun).arguments.seed == 1
    written = folder.read()
    with pytest.raises(ValidationError):
        DemoRun.model_validate({**written, "arguments": {}})
    with pytest.raises(ValidationError):
        DemoRun.model_validate({**written, "kind": "other"})
    folder.update(arguments={"seed": "one"})
    with pytest.raises(InputError, match=r"run\.json: arguments\.seed"):
        folder.parse_run(DemoRun)


def test_an_out_folder_that_cannot_be_created_is_one_line_exit_2(tmp_path, capsys):
    from gamellm.cli import main

    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    for argv in (
        ["poacher", "--planner", "random", "--episodes", "1", "--out", str(blocker / "run")],
        [
            "tune",
            "tune_yield",
            "--tuner",
            "baseline",
            "--feedback",
            "auto",
            "--rounds",
            "1",
            "--out",
            str(blocker / "tune"),
        ],
    ):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert err[-1].endswith("cannot create it (Not a directory)"), err


def test_a_refused_resume_names_the_innermost_keys_that_changed():
    from gamellm.runfolder import describe_difference

    old = {"options": {"config": {"speed": 1.8, "size": 300}, "samples": 16}, "seed": 0}
    new = {"options": {"config": {"speed": 2.0, "size": 300}, "samples": 3}, "seed": 0}
    assert describe_difference(old, new) == (
        "options.config.speed: was 1.8, now 2.0; options.samples: was 16, now 3"
    )
    assert describe_difference({"a": 1}, {"a": {"b": 2}}) == "a: was 1, now {'b': 2}"
