"""`gamellm tune` for people: each round's line names what failed, a run out of rounds exits 1,
and nobody is asked for feedback where no person can answer."""

from __future__ import annotations

import io
import json

import pytest

from cli_run import run_cli

SCENARIO = "tune_force_overtake"
BASELINE = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto"]


@pytest.mark.slow
def test_a_run_out_of_rounds_exits_1_naming_the_failed_conditions(tmp_path, capsys):
    out = tmp_path / "run"
    done = run_cli([*BASELINE, "--rounds", "2", "--out", out, "--json"], capsys)
    assert done.returncode == 1
    payload = json.loads(done.stdout)
    assert payload["status"] == "exhausted" and payload["success"] is False
    lines = done.stderr.splitlines()
    rounds = [line for line in lines if line.startswith("round ")]
    failed = [
        [c["name"] for c in h["check"]["conditions"] if not c["ok"]]
        for h in json.loads((out / "history.json").read_text())
    ]
    assert len(rounds) == 2 and all(failed)
    for line, names in zip(rounds, failed, strict=True):
        assert f"; failed: {', '.join(names)}; files in " in line
    assert lines[-1].startswith(f"tune {SCENARIO}: exhausted after 2 round(s); the goal was not")
    assert f"round 2 failed: {', '.join(failed[-1])}" in lines[-1]
    assert f"--resume --out {out} --rounds N" in lines[-1]

    more = run_cli([*BASELINE, "--rounds", "4", "--out", out, "--resume"], capsys)
    assert more.returncode == 0, more.stderr
    assert "round 3: goal met; files in" in more.stderr
    assert json.loads((out / "run.json").read_text())["status"] == "met"


def test_without_a_terminal_a_person_is_not_asked_and_auto_is_named(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO("ok\n"))  # piped text is not a person
    out = tmp_path / "run"
    done = run_cli(["tune", SCENARIO, "--tuner", "baseline", "--out", out], capsys)
    assert done.returncode == 2
    [line] = done.stderr.splitlines()
    assert "no person can answer here" in line and "--feedback auto" in line
    assert not out.exists()


def test_ctrl_c_at_the_feedback_prompt_leaves_the_run_interrupted(tmp_path, capsys, monkeypatch):
    from gamellm.cli import tune as tune_cli

    def person_presses_ctrl_c():
        def ask(record):
            raise KeyboardInterrupt

        return ask

    monkeypatch.setattr(tune_cli, "person_can_answer", lambda stream: True)
    monkeypatch.setattr(tune_cli, "human_feedback", person_presses_ctrl_c)
    out = tmp_path / "run"
    done = run_cli(["tune", SCENARIO, "--tuner", "baseline", "--out", out], capsys)
    assert done.returncode == 130
    stored = json.loads((out / "run.json").read_text())
    assert stored["status"] == "interrupted" and "--resume continues" in stored["message"]
    assert (out / "round_01" / "params.json").is_file()  # the round played is kept
