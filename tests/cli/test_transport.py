"""`gamellm transport`: JSON contract, Table 2, resume, generated houses, errors, exit codes."""

from __future__ import annotations

import json

import pytest

from gamellm.cli import main

KEYS = {
    "planner",
    "episodes",
    "transport_rate",
    "ci95",
    "ei",
    "ei_excluded",
    "frames_mean",
    "errors",
    "llm",
}


STDERR: list[str] = []


def run_json(capsys, *argv: str) -> dict:
    assert main(["transport", *argv, "--json"]) == 0
    captured = capsys.readouterr()
    STDERR.append(captured.err)
    assert len(captured.out.strip().splitlines()) == 1
    return json.loads(captured.out)


@pytest.mark.regression_guard
def test_single_and_heuristic_json_on_all_24_episodes(capsys):
    """The JSON of the 24 test layouts' episodes. Regression guard on one figure: the frames
    and view models were calibrated on generated houses 0–199 (benchmarks/calibrate_transport.py)
    so that one agent transports 0.5 ± 0.1; not tuned on these 24 layouts, where it measured
    0.52 afterwards (docs/explanation/simulators.md), and this keeps it in that band."""
    single = run_json(capsys, "--planner", "single")
    assert set(single) >= KEYS
    assert single["episodes"] == 24 and single["ei"] is None
    assert 0.4 <= single["transport_rate"] <= 0.6
    heur = run_json(capsys, "--planner", "heuristic")
    assert set(heur) >= KEYS
    assert heur["transport_rate"] > single["transport_rate"]
    assert heur["ei"] is not None and heur["ei_excluded"] == 0
    lo, hi = heur["ci95"]
    assert 0 <= lo <= heur["transport_rate"] <= hi <= 1


def test_all_prints_table_and_counts_llm_errors(capsys):
    # the scripted double has no replies: every LLM decision fails, and that is shown
    # (four rollout samples: the rollout row's quality is not what this test is about)
    out = run_json(
        capsys, "--planner", "all", "--episodes", "2", "--model", "scripted", "--samples", "4"
    )
    rows = {r["planner"]: r for r in out["planners"]}
    assert list(rows) == ["single", "heuristic", "direct-llm", "game-llm", "game-rollout"]
    assert rows["direct-llm"]["errors"] == 2 and rows["game-llm"]["errors"] == 2
    assert out["episodes"] == 2 and all(r["episodes"] == 2 for r in rows.values())
    err = STDERR[-1]
    assert "efficiency gain" in err and "game-rollout" in err
    assert "ended in an error" in err


def test_resume_finishes_without_duplicates_and_refuses_other_arguments(tmp_path, capsys):
    out = tmp_path / "run"
    first = run_json(capsys, "--planner", "heuristic", "--episodes", "4", "--out", str(out))
    path = out / "episodes.jsonl"
    lines = path.read_text().splitlines()
    assert len(lines) == 8  # the reference planner (single) and heuristic, 4 episodes each
    path.write_text("\n".join(lines[:6]) + "\n" + lines[6][:15])  # interrupted mid-line
    again = run_json(
        capsys, "--planner", "heuristic", "--episodes", "4", "--out", str(out), "--resume"
    )
    assert again["transport_rate"] == first["transport_rate"]
    records = [json.loads(x) for x in path.read_text().splitlines()]
    heuristic = [r["episode"] for r in records if r["planner"] == "heuristic"]
    assert heuristic[:2] == [0, 1] and sorted(heuristic) == [0, 1, 2, 3]
    assert len(records) == 8
    assert main(["transport", "--planner", "heuristic", "--episodes", "4", "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err
    code = main(
        ["transport", "--planner", "heuristic", "--episodes", "3", "--out", str(out), "--resume"]
    )
    assert code == 2 and "a resume can raise it to extend the run" in capsys.readouterr().err


def test_generated_houses_and_plots(tmp_path, capsys):
    out = run_json(
        capsys, "--planner", "heuristic", "--generated", "3", "--seed", "5", "--out", str(tmp_path)
    )
    assert out["episodes"] == 3
    assert (
        main(
            [
                "transport",
                "--planner",
                "heuristic",
                "--generated",
                "3",
                "--seed",
                "5",
                "--out",
                str(tmp_path),
                "--resume",
                "--plot",
            ]
        )
        == 0
    )
    capsys.readouterr()
    assert (tmp_path / "plots" / "episode_000.png").stat().st_size > 0
    assert (tmp_path / "plots" / "transport_rate.png").exists()


def test_the_rollout_planner_gives_the_same_houses_the_same_rates_with_any_worker_count(capsys):
    argv = ("--planner", "game-rollout", "--generated", "2", "--seed", "5", "--samples", "4")
    one = run_json(capsys, *argv)
    two = run_json(capsys, *argv, "--workers", "2")
    assert one["episodes"] == two["episodes"] == 2
    assert two["transport_rate"] == one["transport_rate"]
    assert one["errors"] == two["errors"] == 0


def test_samples_reach_the_rollout_planners_and_the_run_fingerprint(tmp_path, capsys):
    from gamellm.planners import DesignOptions
    from gamellm.tasks.transport.task import TransportOptions, TransportTask

    options = TransportOptions(rollout_samples=3)
    for name in ("game-rollout", "oracle"):
        assert TransportTask().make_planner(name, options, None, DesignOptions()).samples == 3
    argv = ["--planner", "game-rollout", "--generated", "1", "--seed", "5", "--max-decisions", "1"]
    run_json(capsys, *argv, "--samples", "3", "--out", str(tmp_path))
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["arguments"]["options"]["rollout_samples"] == 3
    code = main(["transport", *argv, "--samples", "4", "--out", str(tmp_path), "--resume"])
    assert code == 2 and "different arguments" in capsys.readouterr().err
    with pytest.raises(SystemExit) as refused:
        main(["transport", *argv, "--samples", "0"])
    assert refused.value.code == 2 and "--samples: must be at least 1" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--planner", "heuristic", "--episodes", "30"], "--episodes"),
        (["--planner", "heuristic", "--resume"], "--resume"),
        (["--planner", "heuristic", "--plot"], "--plot"),
        (["--planner", "direct-llm", "--episodes", "1", "--model", "nonsense:x"], "model"),
    ],
)
def test_user_mistakes_exit_2_with_one_line(capsys, argv, message):
    assert main(["transport", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert message in err[-1]
