"""A small sweep on the local engine: its cells equal the same runs made one by one with the
task commands; resume, added cells, refused changes; model failures and budgets; a worker
process that dies mid-episode."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml
from sweep_helpers import (
    KILL_DIR,
    KILL_ONCE_PATH,
    episode_lines,
    history_without_timing,
    summary_rows,
)

from gamellm.cli import main
from gamellm.harness.registry import get_task, register_path
from gamellm.sweep import expand, load_sweep
from gamellm.sweep.run import drop_unfinished_transcript

SMALL = {
    "name": "t",
    "seed": 300,
    "models": {"first": {"spec": "null:first"}, "rand": {"spec": "null:random"}},
    "tasks": {"poacher": {"episodes": 3, "options": {"samples": 2}}, "transport": {"episodes": 1}},
    "grid": {
        "tasks": ["poacher", "transport"],
        "planners": ["random", "single", "heuristic", "game-rollout", "direct-llm", "game-llm"],
        "models": ["first", "rand"],
        "scoring": ["greedy", "expected"],
    },
    "exclude": [
        {"planners": "direct-llm", "scoring": "expected"},
        {"tasks": "transport", "planners": "game-rollout"},
    ],
    "tuning": {
        "scenarios": ["tune_no_overtake"],
        "tuners": ["baseline"],
        "seeds": [0, 1],
        "rounds": 3,
    },
}
FLAGS = {
    "concept": "--concept",
    "scores": "--scores",
    "prune": "--prune",
    "option_order": "--option-order",
    "scoring": "--scoring",
    "votes": "--votes",
    "temperature": "--temperature",
}


def write(tmp_path: Path, data: dict, name: str = "sweep.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def sweep(capsys, *args: str) -> tuple[int, dict | None, str]:
    capsys.readouterr()
    code = main(["sweep", *args])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if out.strip() else None), err


def command_for(cell, out: Path) -> list[str]:
    """The `gamellm` command that runs the same cell on its own."""
    p = cell.params
    if cell.kind == "tuning":
        return [
            "tune",
            p["scenario"],
            "--tuner",
            p["tuner"],
            "--feedback",
            "auto",
            "--seed",
            str(p["seed"]),
            "--rounds",
            str(p["rounds"]),
            "--out",
            str(out),
            "--json",
        ]
    argv = [
        p["task"],
        "--planner",
        p["planner"],
        "--episodes",
        str(p["episodes"]),
        "--seed",
        str(p["seed"]),
        "--out",
        str(out),
        "--json",
    ]
    for key, value in p["options"].items():
        argv += [f"--{key}", str(value)]
    if p["model"] is not None:
        argv += ["--model", p["spec"]]
        default = get_task(p["task"]).default_design
        for axis, flag in FLAGS.items():
            value = p["design"][axis]
            if value != getattr(default, axis):
                argv += [flag, str(0 if value is None else value)]
        if p["design"]["hints"]:
            argv.append("--hints")
    return argv


@pytest.mark.slow
def test_a_small_sweep_equals_its_cells_run_one_by_one_with_the_task_commands(tmp_path, capsys):
    path = write(tmp_path, SMALL)
    out = tmp_path / "sweep"
    code, result, err = sweep(capsys, str(path), "--out", str(out), "--workers", "2", "--json")
    assert code == 0, err
    cells = expand(load_sweep(path)).cells
    assert result["status"] == "done" and len(result["cells"]) == len(cells) == 20
    assert {c["status"] for c in result["cells"]} == {"done"}
    assert "sweep: 0/" in err and "model calls" in err and "sweep folder:" in err
    rows = {r["cell"]: r for r in result["results"]}
    for cell in cells:
        mine = out / cell.dir
        theirs = tmp_path / "one-by-one" / cell.id
        code = main(command_for(cell, theirs))
        assert code == 0, cell.id
        capsys.readouterr()
        run_mine = json.loads((mine / "run.json").read_text())
        run_theirs = json.loads((theirs / "run.json").read_text())
        assert run_mine["arguments"] == run_theirs["arguments"], cell.id
        assert run_mine["kind"] == run_theirs["kind"]
        if cell.kind == "tuning":
            assert history_without_timing(mine) == history_without_timing(theirs)
            assert run_mine["status"] == run_theirs["status"] == "met"
            continue
        assert episode_lines(mine) == episode_lines(theirs), cell.id
        assert summary_rows(mine) == summary_rows(theirs), cell.id
        # the sweep's table row is the command's own summary
        row = dict(rows[cell.id]["summary"])
        row["llm"] = {k: v for k, v in row["llm"].items() if k != "latency_s"}
        assert row == summary_rows(theirs)[0], cell.id
        transcript = mine / "transcript.jsonl"
        if cell.model is not None:
            lines = [json.loads(x) for x in transcript.read_text().splitlines()]
            calls = sum(r["llm"]["calls"] for r in episode_lines(mine))
            assert len(lines) == calls > 0  # null models: one attempt per call
            assert {(x["planner"], x["episode"]) for x in lines} <= {
                (r["planner"], r["episode"]) for r in episode_lines(mine)
            }
    # the folder: sweep.json, the final table, summary.json, plots (one panel per model)
    stored = json.loads((out / "sweep.json").read_text())
    assert stored["format"] == "gamellm.sweep/1" and stored["file"] == SMALL
    assert [c["id"] for c in stored["cells"]] == [c.id for c in cells]
    assert sorted(p.name for p in (out / "plots").iterdir()) == [
        "poacher-seed300.png",
        "transport-seed300.png",
        "tuning.png",
    ]
    table = (out / "table.txt").read_text()
    assert "game-llm (scoring=expected)" in table and "McNemar's exact p" in table
    assert "mean difference in transport rate" in table and "rounds to success" in table
    summary = json.loads((out / "summary.json").read_text())
    assert summary["tuning"][0]["runs"] == 2 and summary["tuning"][0]["successes"] == 2
    pairs = {(p["panel"], p["a"], p["b"]) for p in summary["paired"] if p["task"] == "poacher"}
    assert (None, "random", "heuristic") in pairs
    assert ("first", "heuristic", "game-llm (scoring=expected)") in pairs
    assert not any(p[0] is None and "llm" in p[1] + p[2] for p in pairs)
    # and per task and seed, the smallest difference those comparisons detect, under the table
    found = {(d["task"], d["seed"]): d for d in summary["detectable_difference"]}
    assert {key[0]: found[key]["test"] for key in found} == {
        "poacher": "mcnemar",
        "transport": "paired-t",
    }
    assert table.count("These paired comparisons detect") == len(found)


POACHER_ONLY = {
    "seed": 11,
    "models": {"first": {"spec": "null:first"}},
    "tasks": {"poacher": {"episodes": 4}},
    "grid": {"tasks": ["poacher"], "planners": ["random", "direct-llm"], "models": ["first"]},
}


@pytest.mark.slow
def test_resume_keeps_finished_cells_runs_added_cells_and_refuses_changes(tmp_path, capsys):
    path = write(tmp_path, POACHER_ONLY)
    out = tmp_path / "sweep"
    code, _, err = sweep(capsys, str(path), "--out", str(out))
    assert code == 0, err
    before = {p: p.read_bytes() for p in out.glob("cells/*/episodes.jsonl")}
    # a fresh start on the same folder is refused
    code, _, err = sweep(capsys, str(path), "--out", str(out))
    assert code == 2 and "already holds a sweep; pass --resume" in err
    # a changed grid is refused, naming what changed
    changed = json.loads(json.dumps(POACHER_ONLY))
    changed["tasks"]["poacher"]["episodes"] = 5
    code, _, err = sweep(
        capsys, str(write(tmp_path, changed, "changed.yaml")), "--out", str(out), "--resume"
    )
    assert code == 2
    line = err.strip().splitlines()[-1]
    assert "tasks.poacher.episodes: was 4, now 5" in line
    assert "cell poacher--random--seed-11: episodes: was 4, now 5" in line
    removed = json.loads(json.dumps(POACHER_ONLY))
    removed["grid"]["planners"] = ["random"]
    code, _, err = sweep(
        capsys, str(write(tmp_path, removed, "removed.yaml")), "--out", str(out), "--resume"
    )
    assert code == 2 and "cell poacher--direct-llm--first--seed-11 is no longer in the sweep" in err
    # added cells (a planner, a model) run; the cells already there stay as they were
    added = json.loads(json.dumps(POACHER_ONLY))
    added["grid"]["planners"].append("heuristic")
    added["models"]["rand"] = {"spec": "null:random", "budget": 1000}  # limits may change too
    added["grid"]["models"].append("rand")
    code, result, err = sweep(
        capsys, str(write(tmp_path, added, "added.yaml")), "--out", str(out), "--resume", "--json"
    )
    assert code == 0, err
    assert {c["id"] for c in result["cells"]} == {
        "poacher--random--seed-11",
        "poacher--direct-llm--first--seed-11",
        "poacher--heuristic--seed-11",
        "poacher--direct-llm--rand--seed-11",
    }
    assert {p: p.read_bytes() for p in before} == before
    assert (
        len((out / "cells/poacher--heuristic--seed-11/episodes.jsonl").read_text().splitlines())
        == 4
    )
    # an unchanged resume does nothing new and exits 0
    code, _, err = sweep(
        capsys, str(write(tmp_path, added, "added.yaml")), "--out", str(out), "--resume"
    )
    assert code == 0 and "sweep: 16/16 episodes" in err


@pytest.mark.slow
def test_a_resume_runs_again_a_done_cell_whose_folder_was_deleted_or_cut_short(tmp_path, capsys):
    import shutil

    path = write(tmp_path, POACHER_ONLY)
    out = tmp_path / "sweep"
    code, _, err = sweep(capsys, str(path), "--out", str(out))
    assert code == 0, err
    cells = out / "cells"
    kept = episode_lines(cells / "poacher--random--seed-11")
    shutil.rmtree(cells / "poacher--random--seed-11")
    short = cells / "poacher--direct-llm--first--seed-11/episodes.jsonl"
    short.write_text("".join(short.read_text().splitlines(keepends=True)[:2]))
    code, result, err = sweep(capsys, str(path), "--out", str(out), "--resume", "--json")
    assert code == 0, err
    rows = {r["cell"]: r["summary"] for r in result["results"]}
    assert rows["poacher--random--seed-11"]["episodes"] == 4
    assert rows["poacher--direct-llm--first--seed-11"]["episodes"] == 4
    assert episode_lines(cells / "poacher--random--seed-11") == kept


def test_a_model_that_never_answers_marks_episodes_error_and_the_sweep_goes_on(tmp_path, capsys):
    data = json.loads(json.dumps(POACHER_ONLY))
    data["models"]["broken"] = {"spec": "scripted"}  # no replies: every call fails
    data["grid"]["models"] = ["broken", "first"]
    code, result, err = sweep(
        capsys, str(write(tmp_path, data)), "--out", str(tmp_path / "s"), "--json"
    )
    assert code == 0, err
    rows = {r["cell"]: r["summary"] for r in result["results"]}
    assert rows["poacher--direct-llm--broken--seed-11"]["errors"] == 4
    assert rows["poacher--direct-llm--first--seed-11"]["errors"] == 0
    assert result["errors"] == 4 and "4 episode(s) ended in an error" in err


@pytest.mark.slow
def test_a_spent_budget_stops_that_models_cells_and_a_resume_with_more_completes(tmp_path, capsys):
    data = json.loads(json.dumps(POACHER_ONLY))
    data["models"]["first"]["budget"] = 12  # a few episodes' worth (about 5 calls each)
    data["tasks"]["poacher"]["episodes"] = 6
    out = tmp_path / "s"
    code, result, err = sweep(capsys, str(write(tmp_path, data)), "--out", str(out), "--json")
    assert code == 1
    status = {c["id"]: (c["status"], c["message"]) for c in result["cells"]}
    assert status["poacher--random--seed-11"][0] == "done"
    assert status["poacher--direct-llm--first--seed-11"] == (
        "budget",
        "model first: its budget of 12 call(s) is spent",
    )
    assert "cell poacher--direct-llm--first--seed-11: budget" in err
    first = episode_lines(out / "cells/poacher--direct-llm--first--seed-11")
    spent = sum(r["llm"]["calls"] for r in first)
    assert 1 <= len(first) < 6 and spent <= 12
    data["models"]["first"]["budget"] = 1000
    code, result, err = sweep(
        capsys, str(write(tmp_path, data)), "--out", str(out), "--resume", "--json"
    )
    assert code == 0, err
    after = episode_lines(out / "cells/poacher--direct-llm--first--seed-11")
    assert [r["episode"] for r in after] == list(range(6))
    assert after[: len(first)] == first  # finished episodes kept exactly


def test_a_local_worker_process_that_dies_mid_episode_is_rerun_once(tmp_path, capsys, monkeypatch):
    register_path("poacher-kill", KILL_ONCE_PATH)
    monkeypatch.setenv(KILL_DIR, str(tmp_path))
    data = {
        "seed": 40,
        "tasks": {"poacher-kill": {"episodes": 5}},
        "grid": {"tasks": ["poacher-kill"], "planners": ["heuristic"]},
    }
    out = tmp_path / "s"
    code, result, err = sweep(
        capsys, str(write(tmp_path, data)), "--out", str(out), "--workers", "2", "--json"
    )
    assert result["cells"][0]["status"] == "done"
    assert code == 0, err
    assert (tmp_path / "killed-heuristic-2").exists()  # the worker did die
    lines = episode_lines(out / "cells/poacher-kill--heuristic--seed-40")
    assert [r["episode"] for r in lines] == list(range(5))
    code = main(
        [
            "poacher",
            "--planner",
            "heuristic",
            "--episodes",
            "5",
            "--seed",
            "40",
            "--out",
            str(tmp_path / "plain"),
        ]
    )
    assert code == 0
    assert lines == episode_lines(tmp_path / "plain")


def test_transcript_lines_of_unfinished_episodes_are_dropped_before_a_resume(tmp_path):
    folder = tmp_path / "cell"
    folder.mkdir()
    (folder / "episodes.jsonl").write_text(
        json.dumps({"planner": "direct-llm", "episode": 0, "seed": 0, "outcome": "secured"}) + "\n"
    )
    lines = [
        {"planner": "direct-llm", "episode": 0, "n": 1},
        {"planner": "direct-llm", "episode": 1, "n": 2},  # no record: cut short
        {"n": 3},
    ]  # untagged: kept
    (folder / "transcript.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    assert drop_unfinished_transcript(folder) == 1
    kept = [json.loads(x)["n"] for x in (folder / "transcript.jsonl").read_text().splitlines()]
    assert kept == [1, 3]
    assert drop_unfinished_transcript(folder) == 0


def test_resume_without_out_is_a_one_line_error(tmp_path, capsys):
    code, _, err = sweep(capsys, str(write(tmp_path, POACHER_ONLY)), "--resume")
    assert code == 2 and err.strip() == (
        "gamellm sweep: error: --resume needs --out DIR (the sweep folder to continue)"
    )


def test_ray_without_the_extra_exits_2_naming_it(tmp_path, capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray" or name.startswith("ray."):
            raise ImportError("No module named 'ray'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    code, _, err = sweep(
        capsys, str(write(tmp_path, POACHER_ONLY)), "--out", str(tmp_path / "s"), "--ray"
    )
    assert code == 2
    assert err.strip() == (
        "gamellm sweep: error: --ray: needs Ray, the optional extra "
        "gamellm[ray] (pip install 'gamellm[ray]')"
    )
    assert not (tmp_path / "s").exists()


@pytest.mark.slow
def test_a_model_server_that_is_down_fails_its_cell_and_a_resume_runs_it_again(
    tmp_path, capsys, monkeypatch
):
    from devtools.loopback import LoopbackServer
    from devtools.serve import free_port

    monkeypatch.setenv("GAMELLM_LLM_MAX_ATTEMPTS", "1")
    port = free_port()
    data = json.loads(json.dumps(POACHER_ONLY))
    data["models"]["down"] = {"spec": f"openai:x@http://127.0.0.1:{port}/v1", "cache": False}
    data["grid"]["models"] = ["down"]
    path = write(tmp_path, data)
    out = tmp_path / "s"
    code, result, err = sweep(capsys, str(path), "--out", str(out), "--json")
    assert code == 1, err
    cells = {c["id"]: c for c in result["cells"]}
    down = cells["poacher--direct-llm--down--seed-11"]
    assert down["status"] == "failed" and "cannot connect" in down["message"]
    assert cells["poacher--random--seed-11"]["status"] == "done"
    kept = out / "cells/poacher--direct-llm--down--seed-11/episodes.jsonl"
    assert not kept.exists() or '"direct-llm"' not in kept.read_text()  # nothing scored
    # the server is back: a resume runs the failed cell again rather than keep it as a result
    with LoopbackServer(delay_s=0.0, port=port):
        code, result, err = sweep(capsys, str(path), "--out", str(out), "--resume", "--json")
    assert code == 0, err
    cells = {c["id"]: c for c in result["cells"]}
    assert cells["poacher--direct-llm--down--seed-11"]["status"] == "done"
    rows = {r["cell"]: r["summary"] for r in result["results"]}
    assert rows["poacher--direct-llm--down--seed-11"]["episodes"] == 4


def test_without_out_the_sweep_writes_a_stamped_folder_under_runs(tmp_path, capsys, monkeypatch):
    import re

    path = write(tmp_path, {**POACHER_ONLY, "name": "mine"})
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    code, result, err = sweep(capsys, str(path), "--json")
    assert code == 0, err
    (folder,) = (work / "runs").iterdir()
    assert list(work.iterdir()) == [work / "runs"]
    assert re.fullmatch(r"sweep-mine-\d{8}-\d{6}", folder.name), folder.name
    assert result["out"] == str(Path("runs") / folder.name)
    assert (folder / "sweep.json").is_file() and (folder / "summary.json").is_file()
    assert {c["status"] for c in json.loads((folder / "sweep.json").read_text())["cells"]} == {
        "done"
    }


def test_ctrl_c_stops_the_sweep_with_exit_130_and_a_resume_finishes_it(
    tmp_path, capsys, monkeypatch
):
    from gamellm.sweep.run import _Sweep

    real_run_cell = _Sweep.run_cell
    started = []

    def run_cell(self, cell):
        started.append(cell.id)
        if len(started) == 2:  # as if Ctrl-C came during the second cell
            raise KeyboardInterrupt
        return real_run_cell(self, cell)

    monkeypatch.setattr(_Sweep, "run_cell", run_cell)
    path = write(tmp_path, POACHER_ONLY)
    out = tmp_path / "s"
    code, result, err = sweep(capsys, str(path), "--out", str(out), "--json")
    assert code == 130 and result is None
    assert err.splitlines()[-2:] == [
        f"sweep stopped; continue it with: gamellm sweep {path} --out {out} --resume",
        "gamellm sweep: interrupted",
    ]
    assert "Traceback" not in err
    stored = json.loads((out / "sweep.json").read_text())
    assert stored["status"] == "interrupted"
    statuses = {c["id"]: c["status"] for c in stored["cells"]}
    assert statuses[started[0]] == "done" and statuses[started[1]] != "done"
    monkeypatch.setattr(_Sweep, "run_cell", real_run_cell)
    code, result, err = sweep(capsys, str(path), "--out", str(out), "--resume", "--json")
    assert code == 0, err
    assert result["status"] == "done"


def test_ray_address_is_the_cluster_joined(tmp_path, capsys, monkeypatch):
    """--ray ADDRESS joins that cluster: ray.init gets the address (no CPUs of its own: the
    cluster's), and the GAMELLM_* variables of this shell travel with the job."""
    ray = pytest.importorskip("ray")
    calls = []

    def init(**options):
        calls.append(options)
        raise ConnectionError("no cluster here")

    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    monkeypatch.setattr(ray, "init", init)
    monkeypatch.setenv("GAMELLM_TEST_MARK", "travels")
    path = write(tmp_path, POACHER_ONLY)
    args = ["--out", str(tmp_path / "s"), "--ray", "10.1.2.3:6379"]
    code, result, err = sweep(capsys, str(path), *args)
    assert code == 2 and result is None
    assert err.strip() == (
        "gamellm sweep: error: --ray 10.1.2.3:6379: cannot start or join Ray (no cluster here)"
    )
    (options,) = calls
    assert options["address"] == "10.1.2.3:6379" and "num_cpus" not in options
    assert options["runtime_env"]["env_vars"]["GAMELLM_TEST_MARK"] == "travels"
    assert all(k.startswith("GAMELLM_") for k in options["runtime_env"]["env_vars"])
    # plain --ray starts a runtime of its own on this machine instead
    calls.clear()
    code, _, err = sweep(capsys, str(path), "--out", str(tmp_path / "t"), "--ray", "--workers", "3")
    assert code == 2 and "--ray local: cannot start or join Ray" in err
    (options,) = calls
    assert "address" not in options and options["num_cpus"] == 3
