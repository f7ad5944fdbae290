"""run.json as `RunFolder` writes it passes the run schema; other layouts do not."""

from __future__ import annotations

import json

from jsonschema import Draft202012Validator

from gamellm.runfolder import RUN_FORMAT, RunFolder, run_file_schema


def test_a_fresh_and_an_updated_run_json_pass(tmp_path):
    Draft202012Validator.check_schema(run_file_schema())
    valid = Draft202012Validator(run_file_schema())
    folder = RunFolder(tmp_path / "run")
    folder.open("demo", {"seed": 1, "shape": (2, 3)}, resume=False, extra={"note": "kept"})
    written = json.loads(folder.run_file.read_text(encoding="utf-8"))
    assert written["format"] == RUN_FORMAT and valid.is_valid(written)
    folder.update(status="done", message="2 episodes", episodes=2)
    assert valid.is_valid(folder.read())
    for key in ("format", "kind", "arguments", "created", "status", "message"):
        assert not valid.is_valid({k: v for k, v in written.items() if k != key}), key
    assert not valid.is_valid({**written, "created": "yesterday"})


def test_kinds_name_the_runs_and_add_their_parts(tmp_path):
    part = {"properties": {"arguments": {"required": ["seed"]}}}
    valid = Draft202012Validator(run_file_schema({"demo": part}))
    folder = RunFolder(tmp_path / "run")
    folder.open("demo", {"seed": 1}, resume=False)
    written = folder.read()
    assert valid.is_valid(written)
    assert not valid.is_valid({**written, "arguments": {}})
    assert not valid.is_valid({**written, "kind": "other"})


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
