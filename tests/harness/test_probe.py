"""`gamellm probe`: the contract, the controls at both ends, invalid answers and resumes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cli_run import run_cli
from gamellm.harness.bank import BANK_SEED, build_bank, write_bank
from gamellm.harness.registry import get_task
from gamellm.planners.graded import graded_scores
from gamellm.planners.reference import ReferenceTable, regret

ESTIMATES = (
    "rank_agreement",
    "game_regret",
    "direct_regret",
    "game_minus_direct",
    "tied_fraction",
    "position_bias",
    "invalid_fraction",
    "calls_per_decision",
    "tokens_per_decision",
)


@pytest.fixture(scope="module")
def bank_file(tmp_path_factory):
    bank = build_bank(get_task("poacher"), 8, BANK_SEED, 24)
    return write_bank(bank, tmp_path_factory.mktemp("bank") / "bank.json.gz")


@pytest.fixture
def probe(capfd, bank_file):
    def run(*args, **env):
        argv = ["probe", "--task", "poacher", "--bank", bank_file, "--json", *args]
        return run_cli(argv, capfd, env={"GAMELLM_MODEL": None, **env})

    return run


def _figures(done) -> dict:
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.slow
def test_the_json_object_holds_the_contract_keys(probe):
    out = _figures(probe("--model", "null:first"))
    assert out["task"] == "poacher" and out["decisions"] == 8
    for key in ESTIMATES:
        assert set(out[key]) >= {"value", "ci95"}, key
        low, high = out[key]["ci95"]
        assert low <= out[key]["value"] <= high
    # a null model answers the lowest score everywhere: no ranking, every cell tied
    assert out["rank_agreement"]["value"] == 0.0
    assert out["tied_fraction"]["value"] == 1.0
    assert out["invalid_fraction"]["value"] == 0.0
    assert out["calls_per_decision"]["value"] == 2.0
    assert "control with no judgement" in out["note"]


@pytest.mark.slow
def test_the_graded_designer_has_no_direct_choice_and_ranks_by_its_noise(probe):
    clean = _figures(probe("--noise", "0"))
    blind = _figures(probe("--noise", "1000"))
    for out in (clean, blind):
        assert out["direct_regret"] is None and out["game_minus_direct"] is None
        assert out["calls_per_decision"]["value"] == 0.0
    assert clean["rank_agreement"]["value"] > 0.5
    assert clean["rank_agreement"]["value"] > blind["rank_agreement"]["value"]
    assert clean["game_regret"]["value"] < blind["game_regret"]["value"]
    assert "noise 0" in clean["designer"]


def test_factored_scores_report_the_numbers_asked_beside_calls_and_tokens(probe):
    full = _figures(probe("--model", "null:random"))
    parts = _figures(probe("--model", "null:random", "--scores", "factored"))
    for out in (full, parts):
        assert {"scores_per_decision", "calls_per_decision", "tokens_per_decision"} <= set(out)
        assert out["invalid_fraction"]["value"] == 0.0
    # 11 options each at most: a full table asks A1 x A2 numbers, factored A1 + A2 + A1 x A2
    assert parts["scores_per_decision"]["value"] > full["scores_per_decision"]["value"]
    assert full["scores_per_decision"]["value"] <= 121
    assert parts["design"]["scores"] == "factored"


def test_the_graded_designer_in_parts_ranks_by_its_noise_too(probe):
    clean = _figures(probe("--noise", "0", "--scores", "factored"))
    blind = _figures(probe("--noise", "1000", "--scores", "factored"))
    assert clean["rank_agreement"]["value"] > 0.5
    assert clean["rank_agreement"]["value"] > blind["rank_agreement"]["value"]
    assert clean["game_regret"]["value"] < blind["game_regret"]["value"]


def test_the_position_bias_knob_shows_up_as_position_bias(probe):
    plain = _figures(probe("--noise", "0", "--option-order", "fixed"))
    # a tenth of a score per position spans the scale over a 10 x 10 table
    biased = _figures(probe("--noise", "0", "--position-bias", "0.1", "--option-order", "fixed"))
    assert biased["position_bias"]["value"] > plain["position_bias"]["value"] + 0.1


def test_invalid_answers_are_counted_never_scored(capfd, bank_file):
    from gamellm.harness.bank import load_bank
    from gamellm.harness.probe import run_probe
    from gamellm.llm import make_client

    task = get_task("poacher")
    bank, where = load_bank(task, bank_file)
    client = make_client("scripted", cache=False, replies=["junk"] * 200)
    result = run_probe(
        task, bank, bank_source=where, decisions=3, client=client, model_spec="scripted"
    )
    summary = result.summary
    assert summary.invalid == {"game": 3, "direct": 3}
    assert summary.invalid_fraction is not None and summary.invalid_fraction.value == 1.0
    assert summary.rank_agreement is None and summary.game_regret is None


@pytest.mark.slow
def test_resume_extends_and_refuses_another_model_or_bank(probe, tmp_path, capfd):
    out = tmp_path / "run"
    first = _figures(probe("--model", "null:random", "--decisions", "3", "--out", out))
    assert first["decisions"] == 3
    more = _figures(probe("--model", "null:random", "--decisions", "8", "--out", out, "--resume"))
    assert more["decisions"] == 8
    lines = (out / "answers.jsonl").read_text().splitlines()
    assert [json.loads(line)["state"] for line in lines] == list(range(8))
    other = probe("--model", "null:first", "--decisions", "8", "--out", out, "--resume")
    assert other.returncode == 2 and "model" in other.stderr and other.stderr.count("\n") == 1
    other_bank = build_bank(get_task("poacher"), 8, BANK_SEED + 1, 8)
    path = write_bank(other_bank, tmp_path / "other.json")
    argv = [
        "probe",
        "--task",
        "poacher",
        "--bank",
        path,
        "--model",
        "null:random",
        "--decisions",
        "8",
        "--out",
        out,
        "--resume",
    ]
    done = run_cli(argv, capfd, env={"GAMELLM_MODEL": None})
    assert done.returncode == 2 and "bank" in done.stderr


def test_noise_and_model_together_are_refused(probe):
    done = probe("--noise", "1", "--model", "null:first")
    assert done.returncode == 2 and "not both" in done.stderr


def _table(values) -> ReferenceTable:
    value = np.asarray(values, dtype=float)
    options = {"A": ["a0", "a1"], "B": ["b0", "b1"]}
    return ReferenceTable(("A", "B"), options, value, np.zeros_like(value), 1)


def test_graded_scores_map_worst_to_lowest_and_best_to_highest_in_the_order_shown():
    table = _table([[0.2, 0.6], [1.0, 0.4]])
    shown = {"A": ["a1", "a0"], "B": ["b0", "b1"]}
    scores = graded_scores(table, shown, 0.0, 0.0, np.random.default_rng(0))
    assert scores.tolist() == [[10.0, 2.0], [0.0, 5.0]]  # 2.5 rounds to even
    flat = graded_scores(
        _table([[0.5, 0.5], [0.5, 0.5]]), shown, 0.0, 0.0, np.random.default_rng(0)
    )
    assert flat.tolist() == [[5.0, 5.0], [5.0, 5.0]]
    noisy = graded_scores(table, shown, 1000.0, 0.0, np.random.default_rng(0))
    assert set(noisy.ravel()) <= {0.0, 10.0}


def test_regret_is_zero_for_the_best_one_for_the_mean_and_none_without_spread():
    table = _table([[0.0, 1.0], [0.5, 0.5]])
    assert regret(table, {"A": "a0", "B": "b1"}) == 0.0
    assert regret(table, {"A": "a1", "B": "b0"}) == pytest.approx(1.0)
    assert regret(table, {"A": "a0", "B": "b0"}) == pytest.approx(2.0)
    assert regret(_table([[0.3, 0.3], [0.3, 0.3]]), {"A": "a0", "B": "b0"}) is None
