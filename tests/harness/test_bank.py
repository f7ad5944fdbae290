"""Decision banks: built deterministically from seeds, stored strictly, refused with one line."""

from __future__ import annotations

import gzip
import json

import numpy as np
import pytest

from cli_run import run_cli
from gamellm.errors import InputError
from gamellm.harness.bank import (
    BANK_SEED,
    build_bank,
    content_hash,
    load_bank,
    prepare,
    read_bank,
    write_bank,
)
from gamellm.harness.codec import from_data, to_data
from gamellm.harness.registry import get_task

SMALL = {"decisions": 5, "samples": 24}


@pytest.fixture(scope="module")
def poacher():
    return get_task("poacher")


@pytest.fixture(scope="module")
def small_bank(poacher):
    return build_bank(poacher, SMALL["decisions"], BANK_SEED, SMALL["samples"])


@pytest.mark.slow
def test_the_same_seed_rebuilds_the_same_content_hash(poacher, small_bank):
    again = build_bank(poacher, SMALL["decisions"], BANK_SEED, SMALL["samples"])
    assert again.content_hash == small_bank.content_hash
    assert content_hash(again.states) == small_bank.content_hash
    other = build_bank(poacher, SMALL["decisions"], BANK_SEED + 7, SMALL["samples"])
    assert other.content_hash != small_bank.content_hash


def test_states_hold_observation_options_and_both_value_tables(poacher, small_bank):
    assert [s.state for s in small_bank.states] == list(range(SMALL["decisions"]))
    assert small_bank.build.samples == SMALL["samples"]
    for state in prepare(poacher, small_bank):
        sizes = tuple(len(state.options[a]) for a in state.reference.agents)
        assert state.reference.value.shape == sizes
        assert state.full_information.value.shape == sizes
        assert np.all((state.reference.value >= 0) & (state.reference.value <= 1))
        assert np.all((state.full_information.value == 0) | (state.full_information.value == 1))
        assert state.reference.samples in (1, SMALL["samples"])
    assert {s.planner for s in small_bank.states} <= set(poacher.bank_planners)
    assert small_bank.max_stderr == pytest.approx(
        max(float(np.max(s.reference.stderr)) for s in small_bank.states)
    )


def test_a_stored_observation_gives_the_planners_the_same_prompt(poacher):
    env = poacher.make_env(poacher.default_options(), 0, BANK_SEED, "random")
    observations, infos = env.reset(seed=BANK_SEED)
    legal = {a: list(infos[a]["legal_actions"]) for a in env.agents}
    seen = observations[env.agents[0]]
    rebuilt = from_data(poacher.observation_type, json.loads(json.dumps(to_data(seen))))
    assert poacher.prompt(rebuilt, legal) == poacher.prompt(seen, legal)


@pytest.mark.parametrize("name", ["bank.json", "bank.json.gz"])
def test_written_banks_read_back_unchanged(poacher, small_bank, tmp_path, name):
    path = write_bank(small_bank, tmp_path / name)
    bank, where = load_bank(poacher, path)
    assert bank.content_hash == small_bank.content_hash
    assert where == str(path)
    if name.endswith(".gz"):
        assert path.read_bytes() == write_bank(small_bank, tmp_path / "again.json.gz").read_bytes()


def _raw(bank) -> dict:
    return json.loads(json.dumps(bank.model_dump(mode="json")))


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda d: d.update(task="transport"), "a bank of task 'transport', not 'poacher'"),
        (lambda d: d.update(version=99), "bank version 99"),
        (lambda d: d.update(format="gamellm.bank/0"), "not a decision bank of this gamellm"),
        (lambda d: d.update(extra=1), "unknown key 'extra'"),
        (lambda d: d["states"][0].update(observaton={}), "unknown key 'observaton'"),
        (lambda d: d["states"][0]["reference"].update(samples=0), "states[0].reference.samples"),
        (lambda d: d["states"][1].update(planner="oracle"), "do not match its content_hash"),
    ],
)
def test_a_bad_bank_is_refused_in_one_line(poacher, small_bank, change, words):
    data = _raw(small_bank)
    change(data)
    with pytest.raises(InputError) as caught:
        read_bank(json.dumps(data).encode(), "--bank b.json", poacher)
    message = str(caught.value)
    assert words in message, message
    assert "\n" not in message and message.startswith("--bank b.json")


@pytest.mark.parametrize(
    "data",
    [b"{not json", gzip.compress(b"[1, 2]", mtime=0), b"\x1f\x8b\x08broken", b"\xff\xfe\x00"],
    ids=["not-json", "gzip-not-a-bank", "broken-gzip", "not-utf8"],  # the same on every worker
)
def test_bytes_that_are_no_bank_are_refused(poacher, data):
    with pytest.raises(InputError) as caught:
        read_bank(data, "--bank b.json", poacher)
    assert "\n" not in str(caught.value)


@pytest.mark.parametrize("name", ["poacher", "transport"])
def test_the_shipped_banks_are_big_enough_small_enough_and_precise(name):
    task = get_task(name)
    bank, _ = load_bank(task)
    assert len(bank.states) >= 200
    assert bank.max_stderr < 0.02
    assert bank.build.samples == task.reference_samples
    assert bank.build.seed >= BANK_SEED
    assert bank.build.command.startswith(f"gamellm probe build --task {name} --decisions 200")
    from importlib import resources

    package, resource = task.default_bank
    assert len(resources.files(package).joinpath(resource).read_bytes()) <= 2_000_000


@pytest.mark.slow
@pytest.mark.parametrize("name", ["poacher", "transport"])
def test_the_shipped_banks_rebuild_from_their_recorded_seed(name):
    task = get_task(name)
    bank, _ = load_bank(task)
    first = 3
    again = build_bank(task, first, bank.build.seed, bank.build.samples)
    assert [s.model_dump() for s in again.states] == [s.model_dump() for s in bank.states[:first]]


def test_probe_build_refuses_probe_flags_and_needs_out(capfd, tmp_path):
    done = run_cli(["probe", "build", "--task", "poacher", "--model", "null:first"], capfd)
    assert done.returncode == 2
    assert "--model: not an option of 'gamellm probe build'" in done.stderr
    done = run_cli(["probe", "build", "--task", "poacher"], capfd)
    assert done.returncode == 2 and "needs --out BANK" in done.stderr
    done = run_cli(["probe", "--task", "nowhere", "--noise", "0"], capfd)
    assert done.returncode == 2 and "'nowhere' has no decision banks" in done.stderr


def test_probe_build_writes_the_bank_it_reports(capfd, tmp_path):
    out = tmp_path / "b.json.gz"
    done = run_cli(
        [
            "probe",
            "build",
            "--task",
            "poacher",
            "--decisions",
            "2",
            "--samples",
            "8",
            "--out",
            out,
            "--json",
        ],
        capfd,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    bank, _ = load_bank(get_task("poacher"), out)
    assert report["content_hash"] == bank.content_hash and report["states"] == 2
    assert bank.build.command.startswith("gamellm probe build --task poacher --decisions 2")


def test_probe_build_sets_the_tasks_own_options_and_records_them(capfd, tmp_path):
    out = tmp_path / "b.json"
    argv = ["probe", "build", "--task", "poacher", "--decisions", "1", "--samples", "4"]
    done = run_cli([*argv, "--option", "samples=3", "--out", out], capfd)
    assert done.returncode == 0, done.stderr
    bank, _ = load_bank(get_task("poacher"), out)
    assert bank.build.options == {"rollout_samples": 3}
    assert "--option samples=3" in bank.build.command
    default = tmp_path / "d.json"
    assert run_cli([*argv, "--out", default], capfd).returncode == 0
    assert load_bank(get_task("poacher"), default)[0].build.options == {}


@pytest.mark.parametrize(
    ("option", "words"),
    [
        ("samples", "expected NAME=VALUE"),
        ("nowhere=1", "--option nowhere: not an option of the task poacher"),
        ("samples=zero", "--option samples:"),
    ],
    ids=["no-value", "unknown", "bad-value"],
)
def test_a_bad_task_option_is_one_line(capfd, tmp_path, option, words):
    argv = ["probe", "build", "--task", "poacher", "--option", option, "--out", tmp_path / "b"]
    done = run_cli(argv, capfd)
    assert done.returncode == 2 and words in done.stderr, done.stderr
    assert "Traceback" not in done.stderr


def test_probing_refuses_task_options(capfd):
    done = run_cli(["probe", "--task", "poacher", "--noise", "0", "--option", "samples=3"], capfd)
    assert done.returncode == 2 and "--option: only for 'gamellm probe build'" in done.stderr


def test_a_bad_bank_file_is_exit_2_and_one_line(capfd, tmp_path, small_bank):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json", encoding="utf-8")
    other = tmp_path / "other.json"
    other.write_text(json.dumps(_raw(small_bank)), encoding="utf-8")  # a poacher bank
    for path, words in (
        (bad, "not valid JSON"),
        (other, "a bank of task 'poacher', not 'transport'"),
    ):
        done = run_cli(["probe", "--task", "transport", "--noise", "0", "--bank", path], capfd)
        assert done.returncode == 2
        assert done.stderr.count("\n") == 1, done.stderr
        assert words in done.stderr, done.stderr
    missing = run_cli(
        ["probe", "--task", "poacher", "--noise", "0", "--bank", tmp_path / "x"], capfd
    )
    assert missing.returncode == 2 and "cannot read it" in missing.stderr
