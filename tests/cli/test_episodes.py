"""The one episodes command behind `gamellm poacher` and `gamellm transport`: one contract."""

from __future__ import annotations

import json

import pytest

from cli_run import CliResult, run_cli

LAYOUT = {"run.json", "episodes.jsonl", "summary.json", "transcript.jsonl", "decisions.jsonl"}


@pytest.fixture
def cli(capfd):
    """`gamellm ARGS` in-process, with $GAMELLM_MODEL unset unless given."""

    def run(*args: str, **env: str) -> CliResult:
        return run_cli(args, capfd, env={"GAMELLM_MODEL": None, "MPLBACKEND": "Agg", **env})

    return run


@pytest.mark.parametrize("task", ["poacher", "transport"])
@pytest.mark.slow
def test_all_planners_json_shape_and_run_folder_are_the_same_for_every_task(task, tmp_path, cli):
    out = tmp_path / task
    done = cli(
        task,
        "--planner",
        "all",
        "--episodes",
        "2",
        "--samples",  # the rollout rows' quality is not what this test is about
        "2",
        "--json",
        "--out",
        str(out),
        GAMELLM_MODEL="scripted",
    )
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert list(data) == ["planner", "episodes", "planners", "paired", "detectable_difference"]
    assert data["planner"] == "all" and data["episodes"] == 2
    assert all({"planner", "episodes", "errors", "llm", "ci95"} <= set(p) for p in data["planners"])
    assert {p.name for p in out.iterdir()} == LAYOUT
    run = json.loads((out / "run.json").read_text())
    assert run["kind"] == "episodes" and run["arguments"]["task"] == task
    assert run["arguments"]["model"] == "scripted"  # the resolved $GAMELLM_MODEL
    summary = json.loads((out / "summary.json").read_text())
    assert [s["planner"] for s in summary["summaries"]] == [p["planner"] for p in data["planners"]]


@pytest.mark.parametrize("task", ["poacher", "transport"])
def test_resume_under_another_model_is_refused_with_one_line(task, tmp_path, cli):
    out = str(tmp_path / "run")
    args = (task, "--planner", "direct-llm", "--episodes", "1", "--out", out)
    first = cli(*args, GAMELLM_MODEL="scripted")
    assert first.returncode == 0, first.stderr
    again = cli(*args, "--resume", GAMELLM_MODEL="scripted:other")
    assert again.returncode == 2
    last = again.stderr.strip().splitlines()[-1]
    assert "model: was 'scripted', now 'scripted:other'" in last
    assert "Traceback" not in again.stderr
    same = cli(*args, "--resume", GAMELLM_MODEL="scripted")
    assert same.returncode == 0, same.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--votes", "3"], "--votes above 1 needs --temperature above 0"),
        (["--option-order", "sideways"], "--option-order: unknown value 'sideways'"),
        (["--concept", "zero-sum"], "a team table gives both agents the same score"),
    ],
)
def test_design_flags_reject_mistakes_with_one_line(args, message, cli):
    done = cli("poacher", "--planner", "game-llm", "--episodes", "1", *args)
    assert done.returncode == 2, done.stderr
    assert message in done.stderr and "Traceback" not in done.stderr


def test_decisions_log_the_options_as_shown_and_the_hints_variant(tmp_path, cli):
    out = tmp_path / "run"
    done = cli(
        "transport",
        "--planner",
        "game-llm",
        "--episodes",
        "1",
        "--max-decisions",
        "3",
        "--model",
        "null:random",
        "--hints",
        "--scoring",
        "expected",
        "--out",
        str(out),
        "--json",
    )
    assert done.returncode == 0, done.stderr
    decisions = [json.loads(x) for x in (out / "decisions.jsonl").read_text().splitlines()]
    assert [d["decision"] for d in decisions] == [0, 1, 2]
    first = decisions[0]
    assert first["planner"] == "game-llm" and "Hints:" in first["objective"]
    assert set(first["options"]) == {"Alice", "Bob"} and first["table"]
    for agent, shown in first["options"].items():
        assert sorted(first["order"][agent]) == list(range(len(shown)))
    # the table is over the options pruning kept (transport prunes to 5 by default)
    pruned = [d for d in decisions if "kept" in d]
    assert pruned, "no decision had more than 5 options to prune"
    for d in pruned:
        for agent, kept in d["kept"].items():
            assert set(kept) <= set(d["options"][agent]) and len(kept) <= 5
        rows = d["table"]["Alice"]
        assert (len(rows), len(rows[0])) == (len(d["kept"]["Alice"]), len(d["kept"]["Bob"]))
    summary = json.loads(done.stdout)
    assert 0.0 <= summary["tied_cell_fraction"] <= 1.0 and summary["tables"] >= 3
    run = json.loads((out / "run.json").read_text())
    assert run["arguments"]["design"]["hints"] is True
    assert run["arguments"]["design"]["scoring"] == "expected"


@pytest.mark.parametrize("task", ["poacher", "transport"])
@pytest.mark.slow
def test_a_model_server_that_is_down_stops_the_run_with_exit_1_and_keeps_what_finished(
    task, tmp_path, cli
):
    from devtools.serve import free_port

    out = tmp_path / "run"
    url = f"http://127.0.0.1:{free_port()}"  # nothing listens there
    done = cli(
        task,
        "--planner",
        "all",
        "--episodes",
        "2",
        "--model",
        f"openai:x@{url}",
        "--out",
        str(out),
        GAMELLM_LLM_MAX_ATTEMPTS="1",
    )
    assert done.returncode == 1, done.stderr
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith(f"gamellm {task}: failed: server {url}")
    assert "rerun with --resume" in last and "Traceback" not in done.stderr
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "stopped" and "cannot connect" in run["message"]
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert records and all(r["outcome"] != "error" for r in records)  # none scored as a loss
    assert {r["planner"] for r in records} & {"direct-llm", "game-llm"} == set()


def test_flags_that_do_not_apply_are_refused_before_anything_runs(cli):
    done = cli("poacher", "--planner", "direct-llm", "--scores", "per-player", "--episodes", "1")
    assert done.returncode == 2 and "--scores: only game-llm designs a game" in done.stderr
    done = cli("transport", "--planner", "direct-llm", "--prune", "3", "--generated", "1")
    assert done.returncode == 2 and "--prune: only game-llm" in done.stderr, done.stderr
    done = cli("poacher", "--planner", "heuristic", "--prune", "3", "--episodes", "1")
    assert done.returncode == 2 and "heuristic would ignore it" in done.stderr
    done = cli("transport", "--planner", "heuristic", "--generated", "2", "--episodes", "5")
    assert done.returncode == 2
    assert "--episodes 5 with --generated 2" in done.stderr and "Traceback" not in done.stderr


def test_ctrl_c_exits_130_with_one_line_and_keeps_the_finished_episodes(tmp_path, cli, monkeypatch):
    from gamellm.tasks.poacher.task import PoacherTask

    real_make_env = PoacherTask.make_env

    def make_env(self, options, episode, seed, planner=""):
        if episode == 2:  # as if Ctrl-C came while the third episode starts
            raise KeyboardInterrupt
        return real_make_env(self, options, episode, seed, planner)

    monkeypatch.setattr(PoacherTask, "make_env", make_env)
    out = tmp_path / "run"
    args = ["poacher", "--planner", "game-rollout", "--samples", "1", "--episodes", "4"]
    done = cli(*args, "--out", str(out), "--json")
    assert done.returncode == 130 and done.stdout == ""
    # after the progress lines, one line says so (no traceback)
    assert done.stderr.endswith("\ngamellm poacher: interrupted\n")
    assert done.stderr.count("interrupted") == 1 and "Traceback" not in done.stderr
    kept = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert [r["episode"] for r in kept] == [0, 1]
    monkeypatch.setattr(PoacherTask, "make_env", real_make_env)
    again = cli(*args, "--out", str(out), "--resume", "--json")
    assert again.returncode == 0 and json.loads(again.stdout)["episodes"] == 4
    assert "resumed: 2 episode(s)" in again.stderr


@pytest.mark.slow
def test_without_out_nothing_is_written(tmp_path, cli, monkeypatch):
    """No --out: the table and the JSON only; the working folder stays empty (no run folder,
    no transcript, no plots)."""
    monkeypatch.setenv("GAMELLM_CACHE_DIR", str(tmp_path / "cache"))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    done = cli(
        "poacher",
        "--planner",
        "all",
        "--episodes",
        "2",
        "--samples",
        "2",
        "--json",
        GAMELLM_MODEL="null:first",
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["episodes"] == 2
    assert list(work.iterdir()) == []
    assert "run folder:" not in done.stderr


@pytest.mark.slow
def test_the_table_is_headed_in_words_and_names_planners_by_their_ids(cli):
    done = cli("poacher", "--planner", "all", "--episodes", "2", "--model", "null:first")
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    header = next(line for line in lines if line.startswith("planner "))
    assert "success rate" in header and "95 % interval" in header and "tied cells" in header
    assert header == header.lower()  # words, not field names in capitals
    rows = [line.split("|")[0].strip() for line in lines[lines.index(header) + 2 :]][:5]
    assert rows == ["random", "heuristic", "direct-llm", "game-llm", "game-rollout"]
    game = next(line for line in lines if line.startswith("game-llm "))
    assert game.rstrip().endswith("%")  # its tied-cell fraction; the other rows leave it blank
    assert not next(line for line in lines if line.startswith("heuristic ")).rstrip().endswith("%")
    assert "direct-llm, game-llm: null:first answers from the answer format alone" in done.stderr
    pair = next(line for line in lines if line.startswith("pair (A vs B)"))
    assert "won only by A" in pair and "McNemar's exact p" in pair


def test_transport_pairs_are_compared_by_the_mean_difference_in_transport_rate(cli):
    # two rollout samples: the rollout row's quality is not what this test is about
    done = cli(
        "transport",
        "--planner",
        "all",
        "--episodes",
        "1",
        "--model",
        "null:first",
        "--samples",
        "2",
    )
    assert done.returncode == 0, done.stderr
    assert "| mean difference in transport rate |" in done.stderr


def test_the_embedded_models_rows_say_they_are_a_pipeline_check(cli, monkeypatch):
    # The spec is the embedded model's; the answers come from a null model, so the run is fast.
    from gamellm.cli import episodes
    from gamellm.llm import make_client

    monkeypatch.setattr(
        episodes, "client_from_args", lambda args, run_dir=None: make_client("null:first")
    )
    done = cli("poacher", "--planner", "game-llm", "--episodes", "1", "--model", "local")
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    row = next(i for i, line in enumerate(lines) if line.startswith("game-llm "))
    assert lines[row + 1].startswith("game-llm: the embedded SmolLM2-135M proves that the pipeline")
    assert "a pipeline check" in lines[row + 1] and "point --model at a real LLM" in lines[row + 1]
    other = cli("poacher", "--planner", "heuristic", "--episodes", "1", "--model", "local")
    assert "pipeline check" not in other.stderr  # no model rows, no note
