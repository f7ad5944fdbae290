"""The Ray engine on a real local runtime (2 CPUs): the same sweep as the local engine with the
same results, a worker killed mid-sweep, the limits of a model held across the cluster, the
model built once per worker process, and a sweep killed with SIGKILL and resumed."""

from __future__ import annotations

import functools
import importlib.util
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from devtools.loopback import LoopbackServer, call_many
from sweep_helpers import (
    KILL_ONCE_PATH,
    ask_and_report,
    episode_lines,
    history_without_timing,
    summary_rows,
    worker_env,
)
from test_kill import (
    HELD_EPISODES,
    LLM_CELL,
    check_resumed_equals_clean,
    held_sweep,
    llm_lines_in,
)
from test_local import SMALL

from gamellm.cli import main
from gamellm.harness.registry import register_path
from gamellm.llm.limits import Limits
from gamellm.sweep.procs import RUNTIME_FILE
from held_model import HeldModel

# one Ray runtime (the session fixture) serves every test of the group, on one xdist worker
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("ray")]
# the package is found, not imported, at collection: importing ray costs every xdist worker a
# second, and every test here is slow (the engine imports it when a sweep starts)
if importlib.util.find_spec("ray") is None:
    pytest.skip("the Ray tests need the extra gamellm[ray]", allow_module_level=True)
GAMELLM = str(Path(sys.executable).parent / "gamellm")


def run(capsys, *args: str) -> tuple[int, dict, str]:
    capsys.readouterr()
    code = main(["sweep", *args, "--json"])
    out, err = capsys.readouterr()
    # the runtime is this test session's: Ray may report a dead worker on stdout after the
    # sweep returned (a sweep's own runtime is shut down before its JSON is printed)
    last = out.strip().splitlines()[-1] if out.strip() else "{}"
    return code, json.loads(last), err


def write(tmp_path: Path, data: dict, name: str = "sweep.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def transcript_tags(folder: Path) -> list[tuple[str, int]]:
    path = folder / "transcript.jsonl"
    if not path.exists():
        return []
    return sorted(
        (x["planner"], x["episode"]) for x in map(json.loads, path.read_text().splitlines())
    )


def test_the_small_sweep_on_ray_equals_the_local_engine(ray_runtime, tmp_path, capsys):
    path = write(tmp_path, SMALL)
    code, local, err = run(capsys, str(path), "--out", str(tmp_path / "local"), "--workers", "2")
    assert code == 0, err
    code, remote, err = run(capsys, str(path), "--out", str(tmp_path / "ray"), "--ray")
    assert code == 0, err
    assert remote["engine"]["name"] == "ray" and remote["engine"]["cpus"] == 2
    assert [c["status"] for c in remote["cells"]] == ["done"] * len(local["cells"])
    for cell in local["cells"]:
        a, b = tmp_path / "local" / cell["dir"], tmp_path / "ray" / cell["dir"]
        assert (
            json.loads((a / "run.json").read_text())["arguments"]
            == json.loads((b / "run.json").read_text())["arguments"]
        )
        if cell["kind"] == "tuning":
            assert history_without_timing(a) == history_without_timing(b)
            continue
        assert episode_lines(a) == episode_lines(b), cell["id"]
        assert summary_rows(a) == summary_rows(b), cell["id"]
        # every model call's line came home, once, tagged with its episode
        assert transcript_tags(a) == transcript_tags(b), cell["id"]
    assert (tmp_path / "local" / "table.txt").read_text() == (
        tmp_path / "ray" / "table.txt"
    ).read_text()


def test_a_ray_worker_killed_mid_episode_is_retried_and_nothing_is_lost(
    ray_runtime, tmp_path, capsys
):
    register_path("poacher-kill", KILL_ONCE_PATH)
    data = {
        "seed": 60,
        "tasks": {"poacher-kill": {"episodes": 6}},
        "grid": {"tasks": ["poacher-kill"], "planners": ["heuristic"]},
    }
    code, result, err = run(
        capsys, str(write(tmp_path, data)), "--out", str(tmp_path / "s"), "--ray"
    )
    assert result["engine"]["name"] == "ray" and result["status"] == "done"
    assert code == 0, err
    marker = ray_runtime["kill_dir"] / "killed-heuristic-2"
    assert marker.exists()  # a worker process did die mid-episode
    assert int(marker.read_text()) != os.getpid()
    lines = episode_lines(tmp_path / "s/cells/poacher-kill--heuristic--seed-60")
    assert [r["episode"] for r in lines] == list(range(6))
    assert (
        main(
            [
                "poacher",
                "--planner",
                "heuristic",
                "--episodes",
                "6",
                "--seed",
                "60",
                "--out",
                str(tmp_path / "plain"),
            ]
        )
        == 0
    )
    assert lines == episode_lines(tmp_path / "plain")


def test_the_concurrency_limit_holds_across_the_cluster(ray_runtime):
    ray = ray_runtime["ray"]
    from gamellm.sweep.ray_engine import LimiterActor, RayLimiter

    remote = ray.remote(num_cpus=0.25)(call_many)
    with LoopbackServer(delay_s=0.05, max_requests=200) as server:
        # four tasks in several worker processes, three threads each, no limiter
        assert sum(ray.get([remote.remote(server.url, None, 3, 4) for _ in range(4)])) == 48
        assert server.max_in_flight > 2  # they do overlap: the check below can fail
        server.max_in_flight = 0
        actor = ray.remote(num_cpus=0)(LimiterActor).remote("fake", Limits(concurrency=2), 0)
        limiter = RayLimiter(actor)
        assert sum(ray.get([remote.remote(server.url, limiter, 3, 4) for _ in range(4)])) == 48
        assert server.max_in_flight == 2
        stats = ray.get(actor.stats.remote())
        assert stats["spent"] == 48 and stats["max_in_flight"] == 2 and stats["in_flight"] == 0
        ray.kill(actor)


def test_a_sweep_keeps_an_api_models_limit_across_its_ray_workers(ray_runtime, tmp_path, capsys):
    with LoopbackServer(delay_s=0.05, max_requests=1500) as server:
        data = {
            "seed": 70,
            "models": {"api": {"spec": f"openai:fake@{server.url}", "cache": False}},
            "tasks": {"poacher": {"episodes": 8}},
            "grid": {
                "tasks": ["poacher"],
                "planners": ["direct-llm", "game-llm"],
                "models": ["api"],
            },
        }
        code, free, err = run(
            capsys, str(write(tmp_path, data)), "--out", str(tmp_path / "a"), "--ray"
        )
        assert code == 0, err
        assert server.max_in_flight > 2  # API tasks share CPUs: many calls at once
        server.max_in_flight = 0
        data["models"]["api"]["concurrency"] = 2
        code, limited, err = run(
            capsys, str(write(tmp_path, data)), "--out", str(tmp_path / "b"), "--ray"
        )
        assert code == 0, err
        assert server.max_in_flight <= 2
        assert limited["limits"]["api"]["max_in_flight"] <= 2
        assert limited["llm"]["calls"] == free["llm"]["calls"] > 0


def test_the_model_is_built_once_per_worker_process(ray_runtime, tmp_path):
    from gamellm.sweep.ray_engine import CellSink, RayEngine, RayExecutor
    from gamellm.sweep.worker import WorkerClient

    engine = RayEngine()
    engine.start({}, {})
    try:
        executor = RayExecutor(engine, CellSink(tmp_path / "t.jsonl"), 1.0)
        fn = functools.partial(ask_and_report, WorkerClient("null:random"))
        results = [r for _, r in executor.map_unordered(fn, range(12))]
    finally:
        engine.close()
    assert len(results) == 12
    assert all(built == 1 for _, built in results)
    assert len({pid for pid, _ in results}) < 12  # processes ran several items each
    assert len((tmp_path / "t.jsonl").read_text().splitlines()) == 12


def test_a_ray_sweep_killed_with_sigkill_resumes_and_ends_what_it_left(tmp_path):
    """The sweep's model holds its answers once a few of the cell's episodes are written, so
    the SIGKILL lands mid-cell however fast the machine; the resume ends every episode once
    and stops what the killed runtime started."""
    with HeldModel() as model:
        path = write(tmp_path, held_sweep(model))
        clean = tmp_path / "clean"
        args = ["sweep", str(path), "--workers", "2"]
        # processes of their own: the test process may hold a Ray runtime (which the local
        # engine's workers would fork, and which an in-process --ray would join), and the
        # second run is killed
        done = subprocess.run(
            [GAMELLM, *args, "--out", str(clean)],
            capture_output=True,
            text=True,
            timeout=300,
            env=worker_env(),
        )
        assert done.returncode == 0, done.stderr
        out = tmp_path / "out"
        episodes = out / "cells" / LLM_CELL / "episodes.jsonl"
        model.hold_when(lambda: llm_lines_in(episodes) >= 4)
        with (tmp_path / "stderr.txt").open("w") as sink:
            proc = subprocess.Popen(
                [GAMELLM, *args, "--out", str(out), "--ray"],
                stdout=subprocess.DEVNULL,
                stderr=sink,
                env=worker_env(),
            )
        deadline = time.time() + 240
        while time.time() < deadline and proc.poll() is None and not model.holding.is_set():
            time.sleep(0.05)
        assert model.holding.is_set(), f"the sweep never reached the held model ({proc.poll()})"
        recorded = json.loads((out / RUNTIME_FILE).read_text())["processes"]
        assert recorded  # the local runtime's processes, written at start
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
        model.release()
        assert 4 <= llm_lines_in(episodes) < HELD_EPISODES
        time.sleep(2)
        done = subprocess.run(
            [GAMELLM, *args, "--out", str(out), "--ray", "--resume", "--json"],
            capture_output=True,
            text=True,
            timeout=300,
            env=worker_env(),
        )
    assert done.returncode == 0, done.stderr
    assert len(done.stdout.splitlines()) == 1 and json.loads(done.stdout)["status"] == "done"
    check_resumed_equals_clean(out, clean, HELD_EPISODES)
    assert not (out / RUNTIME_FILE).exists()
    for pid, start in recorded:  # nothing the killed runtime left behind still runs
        stat = Path(f"/proc/{pid}/stat")
        if stat.exists():
            fields = stat.read_text().rsplit(")", 1)[1].split()
            assert int(fields[19]) != start or fields[0] == "Z", pid


def test_ray_address_joins_a_running_cluster(tmp_path, capsys):
    """`ray start --head` on a free loopback port, then `gamellm sweep --ray 127.0.0.1:PORT`:
    the sweep runs on that cluster (the 3 CPUs it declares, not this machine's), with the
    results of the local engine."""
    import secrets
    import shutil
    import socket
    import tempfile

    from devtools.serve import free_port
    from test_local import POACHER_ONLY

    port = free_port()
    ray_bin = str(Path(sys.executable).parent / "ray")
    # a short folder of its own (Ray's socket paths must stay short); removed at the end
    scratch = Path(tempfile.mkdtemp(prefix="ray-", dir="/tmp"))
    # Ray's token authentication: the cluster's token, in a file both sides are pointed to
    token = scratch / "auth_token"
    token.write_text(secrets.token_hex(32))
    env = worker_env(RAY_USAGE_STATS_ENABLED="0", RAY_AUTH_TOKEN_PATH=str(token))
    head = [ray_bin, "start", "--head", "--block", f"--port={port}", "--num-cpus=3"]
    head += ["--node-ip-address=127.0.0.1", "--include-dashboard=false"]
    head += [f"--temp-dir={scratch}", "--disable-usage-stats"]
    # --block: the head's processes live as long as this one, which the test ends by its pid
    # (SIGTERM: it stops what it started); `ray stop` would stop every Ray on the machine
    log = tmp_path / "head.log"
    with log.open("w") as sink:
        cluster = subprocess.Popen(head, stdout=sink, stderr=subprocess.STDOUT, env=env)
    try:
        path = write(tmp_path, POACHER_ONLY)
        local = tmp_path / "local"
        code, _, err = run(capsys, str(path), "--out", str(local))
        assert code == 0, err
        deadline = time.time() + 90
        while time.time() < deadline and cluster.poll() is None:
            if "Ray runtime started" in log.read_text():
                break
            time.sleep(0.5)
        assert cluster.poll() is None and "Ray runtime started" in log.read_text(), log.read_text()
        with socket.create_connection(("127.0.0.1", port), timeout=10):
            pass  # the head's GCS listens on the port given
        # a process of its own: this test process may hold the session's Ray runtime, which
        # an in-process --ray would use instead of joining the cluster
        argv = [GAMELLM, "sweep", str(path), "--out", str(tmp_path / "ray"), "--json"]
        joined = subprocess.run(
            [*argv, "--ray", f"127.0.0.1:{port}"],
            capture_output=True,
            text=True,
            timeout=240,
            env=env,
        )
        assert joined.returncode == 0, joined.stderr
        result = json.loads(joined.stdout.strip().splitlines()[-1])
    finally:
        cluster.terminate()
        try:
            cluster.wait(timeout=60)
        except subprocess.TimeoutExpired:
            cluster.kill()
            cluster.wait()
        shutil.rmtree(scratch, ignore_errors=True)
    assert result["status"] == "done"
    assert result["engine"]["name"] == "ray"
    assert result["engine"]["address"] == f"127.0.0.1:{port}" and result["engine"]["cpus"] == 3
    assert f"ray: 127.0.0.1:{port}, 3 CPU(s)" in joined.stderr
    for cell in result["cells"]:
        assert episode_lines(tmp_path / "ray" / cell["dir"]) == episode_lines(
            local / cell["dir"]
        ), cell["id"]
