"""Stop-the-Poacher with other teams (`--team`): 2 to 4 members, the default team unchanged."""

from __future__ import annotations

import gzip
import json

import numpy as np
import pytest

from cli_run import run_cli
from gamellm.harness import play_episode
from gamellm.harness.records import EpisodeJob
from gamellm.knobs import KnobError
from gamellm.planners import DesignOptions
from gamellm.tasks.poacher.batch import run_episodes
from gamellm.tasks.poacher.config import (
    INTERCEPTED,
    REGIONS,
    RUNNING,
    PoacherConfig,
    responder_mask,
    team_names,
)
from gamellm.tasks.poacher.dynamics import geometry, initial_state, tick
from gamellm.tasks.poacher.heuristic import DRONE_ORDER, RESPONDER_ORDER, sweep_orders
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.perception import describe, objective_text
from gamellm.tasks.poacher.rollout import RolloutPlanner
from gamellm.tasks.poacher.task import TASK

THREE = "responder,responder,drone"
FOUR = "responder,responder,drone,drone"
CFG = PoacherConfig()
GEO = geometry(CFG)


def without_timing(record) -> dict:
    data = record.to_json()
    for key in ("decision_s", "elapsed_s"):
        data.pop(key, None)
    return data


def play(options: PoacherOptions, planner: str, seed: int):
    """One episode through the harness: its record (an illegal action would be `error`)."""
    job = EpisodeJob(planner, 0, seed)
    return play_episode(TASK, TASK.episode_options(options, _planner(planner, options)), _D, job)


_D = DesignOptions()


def _planner(name: str, options: PoacherOptions):
    from gamellm.harness.episode import build_planner

    return build_planner(TASK, name, options, None, _D)


# ----------------------------------------------------------------------------- the knob


def test_names_keep_a_single_role_and_number_a_repeated_one():
    assert team_names(("responder", "drone")) == ("Responder", "Drone")
    assert team_names(("responder", "responder", "drone")) == (
        "Responder 1",
        "Responder 2",
        "Drone",
    )
    assert team_names(("responder", "drone", "drone", "responder")) == (
        "Responder 1",
        "Drone 1",
        "Drone 2",
        "Responder 2",
    )
    assert PoacherOptions(team="Responder, drone,DRONE").agents == (
        "Responder",
        "Drone 1",
        "Drone 2",
    )


@pytest.mark.parametrize(
    ("value", "words"),
    [
        ("drone,drone", "at least one responder"),
        ("responder", "expected 2 to 4 members, got 1"),
        ("responder,drone,drone,drone,drone", "expected 2 to 4 members, got 5"),
        ("responder,pilot", "unknown role 'pilot'"),
        ("responder,,drone", "unknown role ''"),
    ],
)
def test_a_bad_team_is_one_line_naming_the_flag(capfd, value, words):
    with pytest.raises(KnobError, match=words):
        PoacherOptions(team=value)
    done = run_cli(["poacher", "--team", value, "--planner", "heuristic", "--episodes", "1"], capfd)
    assert done.returncode == 2
    line = done.stderr.strip().splitlines()[-1]
    assert "--team" in line and words in line and "Traceback" not in done.stderr


def test_the_default_team_leaves_the_fingerprint_as_it_was():
    # Run folders recorded before the knob must resume: the default adds nothing.
    assert "team" not in PoacherOptions().fingerprint()
    assert PoacherOptions(team="responder,drone").fingerprint() == PoacherOptions().fingerprint()
    assert PoacherOptions(team=THREE).fingerprint()["team"] == THREE


# ------------------------------------------------------ regression guard: the default team

# Regression guard: figures of main before the knob (seed, outcome, ticks, decisions), from
# `gamellm poacher --planner heuristic|game-rollout --episodes 20 --seed 200000 --json`.
MAIN_HEURISTIC = [
    (200000, "poached", 40, 2),
    (200001, "intercepted", 2, 1),
    (200002, "secured", 4, 1),
    (200003, "intercepted", 11, 1),
    (200004, "intercepted", 82, 5),
    (200005, "intercepted", 43, 3),
    (200006, "secured", 21, 3),
    (200007, "intercepted", 14, 1),
    (200008, "poached", 21, 1),
    (200009, "secured", 20, 3),
]
MAIN_ROLLOUT_200004 = [
    [0, "explore S", "explore N"],
    [24, "explore SW", "explore NE"],
    [42, "go to Rhino", "go to Rhino"],
    [56, "go to Poacher", "go to Rhino"],
]


def test_the_default_team_plays_as_on_main():
    jobs = [EpisodeJob("heuristic", i, seed) for i, (seed, *_) in enumerate(MAIN_HEURISTIC)]
    got = [
        (r.seed, r.outcome, r.figures["ticks"], r.decisions)
        for r in run_episodes(PoacherOptions(), jobs)
    ]
    assert got == MAIN_HEURISTIC
    record = play(PoacherOptions(), "game-rollout", 200004)
    assert (record.outcome, record.figures["ticks"]) == ("intercepted", 82)
    assert record.figures["actions"] == MAIN_ROLLOUT_200004


def test_the_default_sweep_orders_are_the_papers():
    responder, drone = sweep_orders((True, False))
    assert [REGIONS[i] for i in responder] == list(RESPONDER_ORDER)
    assert [REGIONS[i] for i in drone] == list(DRONE_ORDER)


# -------------------------------------------------------------------------- N members


def test_any_responder_intercepts_and_a_drone_does_not():
    responders = responder_mask(("Responder 1", "Responder 2", "Drone"))
    rhino, poacher = np.array([[20.0, 20.0]]), np.array([[280.0, 280.0]])
    for catcher, outcome in ((1, INTERCEPTED), (2, RUNNING)):
        state = initial_state(CFG, GEO, rhino, poacher, responders)
        state.team[0, catcher] = poacher[0] + 1.0
        state.actions[0] = 0  # explore C: nobody chases
        tick(state, CFG, GEO)
        assert state.outcome[0] == outcome


def test_a_three_member_episode_names_and_describes_every_member():
    env = TASK.make_env(PoacherOptions(team=THREE), 0, 1000)
    observations, infos = env.reset(seed=1000)
    assert env.agents == ["Responder 1", "Responder 2", "Drone"]
    obs = observations["Drone"]
    assert obs.team.shape == (3, 2) and obs.perceived_by.shape == (3, 2)
    assert obs.team_track.shape == (1, 3, 2)
    prompt = TASK.prompt(obs, {a: infos[a]["legal_actions"] for a in env.agents})
    assert set(prompt.options) == set(env.agents)
    for agent in env.agents:
        assert f"{agent}: at (150, 150) m in region C" in prompt.scene
    assert "All three move" in prompt.scene and "of any agent" in prompt.scene
    assert "a responder (Responder 1 or Responder 2)" in prompt.objective
    assert "The Drone cannot secure" in prompt.objective
    assert set(env.trajectories()) == {"Responder 1", "Responder 2", "Drone", "Poacher", "Rhino"}


def test_the_default_prompt_text_is_unchanged():
    assert objective_text().startswith("Protect the Rhino.")
    assert "if the Responder reaches the Rhino" in objective_text()
    env = TASK.make_env(PoacherOptions(), 0, 3)
    observations, _ = env.reset(seed=3)
    text = describe(observations["Responder"])
    assert "Responder: at (150, 150) m in region C; current action: none.\nDrone: at" in text
    assert "Both move 4 m per tick" in text and "of either agent." in text


@pytest.mark.parametrize("planner", ["random", "heuristic", "game-rollout", "oracle"])
def test_every_planner_plays_a_three_member_episode(planner):
    record = play(PoacherOptions(team=THREE, rollout_samples=4), planner, 1003)
    assert record.outcome in ("poached", "intercepted", "secured")
    assert all(len(row) == 4 for row in record.figures["actions"])  # tick + three actions


@pytest.mark.parametrize("team", [THREE, FOUR, "responder,drone,drone"])
@pytest.mark.slow
def test_batched_episodes_equal_one_at_a_time_for_other_teams(team):
    options = PoacherOptions(team=team)
    jobs = [EpisodeJob(p, i, 700 + i) for i in range(8) for p in ("random", "heuristic")]
    batched = run_episodes(options, jobs)
    single = [play_episode(TASK, options, DesignOptions(), job) for job in jobs]
    assert [without_timing(a) for a in batched] == [without_timing(b) for b in single]


def test_above_max_joint_the_rollout_planner_ascends_from_the_heuristic():
    options = PoacherOptions(team=THREE, rollout_samples=4)
    env = TASK.make_env(options, 0, 1000)
    observations, infos = env.reset(seed=1000)
    legal = {a: infos[a]["legal_actions"] for a in env.agents}
    planner = RolloutPlanner(samples=4, max_joint=10)
    planner.reset(1000)
    joint = planner.act(observations["Drone"], legal)
    assert planner.ascents == 1
    assert all(joint[a] in legal[a] for a in env.agents)


def test_the_reference_table_of_three_members_has_a_cell_per_joint_action():
    env = TASK.make_env(PoacherOptions(team=THREE), 0, 1001)
    _, infos = env.reset(seed=1001)
    legal = {a: infos[a]["legal_actions"] for a in env.agents}
    full = TASK.full_information_table(env, legal, 1, (1, 2))
    size = len(legal["Drone"])
    assert full.agents == tuple(env.agents)
    assert np.asarray(full.value).shape == (size, size, size) and full.samples == 1


# --------------------------------------------------------------------------- the CLI


@pytest.mark.parametrize("team", [THREE, FOUR])
def test_other_teams_run_through_the_cli(capfd, tmp_path, team):
    out = tmp_path / "run"
    argv = ["poacher", "--team", team, "--planner", "heuristic", "--episodes", "4"]
    done = run_cli([*argv, "--seed", "200000", "--json", "--out", out], capfd)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["episodes"] == 4
    run = json.loads((out / "run.json").read_text())
    assert run["arguments"]["options"]["team"] == team
    line = json.loads((out / "episodes.jsonl").read_text().splitlines()[0])
    assert len(line["actions"][0]) == len(team.split(",")) + 1


@pytest.mark.slow
def test_a_four_member_game_rollout_episode_runs_through_the_cli(capfd, tmp_path):
    argv = ["poacher", "--team", FOUR, "--planner", "game-rollout", "--episodes", "1"]
    done = run_cli([*argv, "--seed", "200003", "--samples", "4", "--json"], capfd)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["errors"] == 0


@pytest.mark.slow
def test_probe_build_builds_a_three_member_bank_that_records_its_team(capfd, tmp_path):
    path = tmp_path / "bank.json.gz"
    argv = ["probe", "build", "--task", "poacher", "--decisions", "1", "--samples", "2"]
    done = run_cli([*argv, "--option", f"team={THREE}", "--out", path], capfd)
    assert done.returncode == 0, done.stderr
    bank = json.loads(gzip.decompress(path.read_bytes()))
    assert bank["build"]["options"] == {"team": THREE}
    assert f"--option team={THREE}" in bank["build"]["command"]
    state = bank["states"][0]
    assert list(state["options"]) == ["Responder 1", "Responder 2", "Drone"]
    assert len(state["observation"]["team"]) == 3
    probe = run_cli(["probe", "--task", "poacher", "--bank", path, "--noise", "1", "--json"], capfd)
    assert probe.returncode == 0, probe.stderr


def test_probe_build_refuses_a_bad_team_option_in_one_line(capfd, tmp_path):
    argv = ["probe", "build", "--task", "poacher", "--out", tmp_path / "b.json"]
    done = run_cli([*argv, "--option", "team=drone,drone"], capfd)
    assert done.returncode == 2
    assert "--option team: needs at least one responder" in done.stderr
    done = run_cli([*argv, "--option", "crew=3"], capfd)
    assert (
        done.returncode == 2
        and "--option crew: not an option of the task poacher (choose from samples, team)"
        in done.stderr
    )
