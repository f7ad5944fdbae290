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


@pytest.mark.slow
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


@pytest.mark.slow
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


# --- teams of three and four (--agents N) ----------------------------------------------------


def _traces(folder) -> list[dict]:
    lines = (folder / "episodes.jsonl").read_text().splitlines()
    return [json.loads(line) for line in lines]


@pytest.mark.parametrize("agents, names", [(3, "Alice Bob Carol"), (4, "Alice Bob Carol Dave")])
@pytest.mark.parametrize("planner", ["heuristic", "random", "game-rollout"])
def test_a_team_of_three_or_four_plays_generated_houses_end_to_end(
    tmp_path, capsys, agents, names, planner
):
    argv = ["--planner", planner, "--agents", str(agents), "--generated", "1", "--seed", "200000"]
    if planner == "game-rollout":  # two samples and a few decisions: the path, not the quality
        argv += ["--samples", "2", "--max-decisions", "4"]
    out = run_json(capsys, *argv, "--out", str(tmp_path))
    assert out["episodes"] == 1 and out["errors"] == 0
    records = {r["planner"]: r for r in _traces(tmp_path)}
    assert records["single"]["agents"] == 1  # the efficiency gain's reference: one agent
    team = records[planner]
    assert team["agents"] == agents and team["trace"]
    assert all(list(step["joint"]) == names.split() for step in team["trace"])
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["arguments"]["options"]["agents"] == agents


def test_the_default_team_is_left_out_of_the_fingerprint(tmp_path, capsys):
    """A default run's run.json is the one recorded before --agents existed (so old run
    folders resume); --agents 2 given is the same run."""
    argv = ["--planner", "heuristic", "--generated", "1", "--seed", "5", "--out", str(tmp_path)]
    run_json(capsys, *argv)
    assert "agents" not in json.loads((tmp_path / "run.json").read_text())["arguments"]["options"]
    assert main(["transport", *argv, "--agents", "2", "--resume"]) == 0
    capsys.readouterr()
    assert main(["transport", *argv, "--agents", "3", "--resume"]) == 2
    assert "different arguments" in capsys.readouterr().err


@pytest.mark.regression_guard
def test_the_two_agent_figures_are_unchanged_by_the_team_size_knob(capsys):
    """Regression guard: the default heuristic's figures on generated houses 200000–200007,
    recorded before --agents existed (transport rate 0.7375, 2996.0 frames on average, EI
    0.31329); extra agents' starts are drawn after the rest of a house, so the house and the
    first two starts must not move."""
    out = run_json(capsys, "--planner", "heuristic", "--generated", "8", "--seed", "200000")
    assert out["transport_rate"] == pytest.approx(0.7375)
    assert out["frames_mean"] == pytest.approx(2996.0)
    assert out["ei"] == pytest.approx(0.3132936507936507)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--agents", "3"], "--agents 3: the TDW-MAT test layouts give start positions for two"),
        (["--agents", "5", "--generated", "1"], "--agents: must be within [2, 4], got 5"),
        (["--agents", "1", "--generated", "1"], "--agents: must be within [2, 4], got 1"),
        (["--agents", "three", "--generated", "1"], "--agents: expected a whole number"),
    ],
)
def test_a_bad_team_size_is_one_line_naming_the_flag(capsys, argv, message):
    try:
        code = main(["transport", "--planner", "heuristic", *argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["build", "--task", "transport", "--option", "agents=5"],
            "--option agents: must be within [2, 4], got 5",
        ),
        (
            ["build", "--task", "poacher", "--option", "agents=3"],
            "--option agents: not an option of the task poacher",
        ),
        (["--task", "transport", "--option", "agents=3", "--noise", "0"], "--option: only for"),
    ],
    ids=["too-many", "no-such-option", "not-when-probing"],
)
def test_probe_build_agents_mistakes_are_one_line(tmp_path, capsys, argv, message):
    assert main(["probe", *argv, "--decisions", "1", "--out", str(tmp_path / "b.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


@pytest.mark.slow
def test_probe_builds_and_probes_a_bank_of_a_team_of_three(tmp_path, capsys):
    bank = tmp_path / "bank3.json"
    argv = ["probe", "build", "--task", "transport", "--option", "agents=3", "--decisions", "2"]
    assert main([*argv, "--samples", "2", "--out", str(bank)]) == 0
    data = json.loads(bank.read_text())
    assert "--option agents=3" in data["build"]["command"]
    assert data["build"]["options"] == {"agents": 3}
    assert all(list(s["options"]) == ["Alice", "Bob", "Carol"] for s in data["states"])
    capsys.readouterr()
    probe = ["probe", "--task", "transport", "--bank", str(bank), "--noise", "0", "--json"]
    assert main([*probe, "--out", str(tmp_path / "probe")]) == 0
    assert json.loads(capsys.readouterr().out)
