"""`gamellm tune --suite`: the contract keys with intervals, the graded reference row and its
curve, the null models through the LLM tuner with the three stage figures, resume, the paired
comparison, and bad input as one line with exit 2 (the real solver throughout)."""

from __future__ import annotations

import json

import pytest

from cli_run import run_cli
from gamellm.design.tuning.suite import generate_suite, suite_yaml

CONTRACT = {
    "scenarios",
    "success_rate",
    "rounds_to_success",
    "stage1_accuracy",
    "stage2_consistency",
    "stage2_alone_success",
    "calls_per_scenario",
}


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A suite file of two held-out scenarios (merge, yield) and one tuning scenario."""
    suite = generate_suite(
        5, counts={"tuning": 1, "heldout": 1}, templates=("merge", "yield"), name="small"
    )
    suite["scenarios"] = suite["scenarios"][1:]  # one tuning, two held out
    path = tmp_path_factory.mktemp("suite") / "small.yaml"
    path.write_text(suite_yaml(suite), encoding="utf-8")
    return path


def _json(done):
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


@pytest.mark.slow
def test_the_graded_tuner_is_a_labelled_reference_row_and_its_curve_falls(tmp_path, capsys):
    rates = []
    for k in (0, 4):
        args = ["tune", "--suite", "drive-suite:tuning", "--tuner", "graded", "--corrupt", str(k)]
        payload = _json(run_cli([*args, "--out", tmp_path / f"k{k}", "--json"], capsys))
        assert set(payload) >= CONTRACT
        assert payload["reference"] is True and "reference row" in payload["note"]
        assert payload["scenarios"] == 16 and payload["rounds"] == 1
        low, high = payload["success_rate"]["ci95"]
        assert low <= payload["success_rate"]["value"] <= high
        assert payload["stage1_accuracy"]["value"] == 1.0  # stage 1 is the ground truth
        assert payload["stage2_alone_success"] is None
        rates.append(payload["success_rate"]["value"])
    assert rates[0] == 1.0 and rates[1] < 0.5
    compared = _json(
        run_cli(["tune", "--compare", tmp_path / "k0", tmp_path / "k4", "--json"], capsys)
    )
    assert compared["scenarios"] == 16 and compared["only_b"] == 0
    assert compared["only_a"] == 16 - compared["both"] and compared["mcnemar_p"] < 0.05


@pytest.mark.parametrize("model", ["null:first", "null:random"])
@pytest.mark.slow
def test_null_models_through_the_llm_tuner_report_every_stage(small, tmp_path, capsys, model):
    args = ["tune", "--suite", f"{small}:heldout", "--model", model, "--rounds", "1"]
    payload = _json(run_cli([*args, "--out", tmp_path / "run", "--json"], capsys))
    assert set(payload) >= CONTRACT and payload["scenarios"] == 2
    assert payload["reference"] is False and payload["model"] == model
    assert 0.0 <= payload["stage1_accuracy"]["value"] <= 1.0
    assert payload["stage1_accuracy"]["answers"] == 2
    assert set(payload["stage2_consistency"]) >= {"value", "ci95", "contradictions"}
    assert payload["stage2_alone_success"]["n"] == 2 and "ci95" in payload["stage2_alone_success"]
    assert payload["calls_per_scenario"]["mean"] >= 2  # stage 1 and stage 2 at least
    assert "tokens_per_scenario" in payload and "solver_failures" in payload
    for record in payload["per_scenario"]:
        assert record["stage2_alone"] is not None and record["answers"][0]["stage1"]["facts"]
    assert (tmp_path / "run" / "stage2-alone").is_dir()
    assert json.loads((tmp_path / "run" / "summary.json").read_text()) == payload


@pytest.mark.slow
def test_a_suite_run_resumes_and_raises_its_rounds(small, tmp_path, capsys):
    out = tmp_path / "run"
    args = ["tune", "--suite", str(small), "--tuner", "baseline", "--out", out, "--json"]
    first = _json(run_cli([*args, "--rounds", "1"], capsys))
    assert first["rounds_to_success"]["not_met"] == 3  # the untuned start meets none
    again = run_cli([*args, "--rounds", "1"], capsys)
    assert again.returncode == 2 and "--resume" in again.stderr
    other = run_cli([*args, "--rounds", "1", "--resume", "--tuner", "graded"], capsys)
    assert other.returncode == 2 and "different arguments" in other.stderr
    more = _json(run_cli([*args, "--rounds", "6", "--resume"], capsys))
    assert more["success_rate"]["successes"] >= 1
    for record in more["per_scenario"]:
        history = json.loads((out / "scenarios" / record["id"] / "history.json").read_text())
        assert len(history) == record["rounds"] >= 1
    assert json.loads((out / "run.json").read_text())["status"] == "done"


@pytest.mark.slow
def test_workers_give_the_serial_results(small, tmp_path, capsys):
    args = ["tune", "--suite", str(small), "--tuner", "baseline", "--rounds", "3", "--json"]
    serial = _json(run_cli([*args, "--out", tmp_path / "a"], capsys))
    threads = _json(run_cli([*args, "--out", tmp_path / "b", "--workers", "2"], capsys))
    strip = ("wall_s",)

    def outcomes(payload):
        return [{k: v for k, v in r.items() if k not in strip} for r in payload["per_scenario"]]

    assert outcomes(serial) == outcomes(threads)


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--suite", "no-such-suite"], "no file or shipped suite 'no-such-suite'"),
        (["--suite", "drive-suite:middle"], "unknown part 'middle'"),
        (["--suite", "drive-suite", "--corrupt", "2"], "--corrupt: only for --tuner graded"),
        (["tune_merge", "--tuner", "graded"], "use it with --suite"),
        (["tune_merge", "--suite", "drive-suite"], "exactly one of"),
        (["tune_merge", "--workers", "2"], "--workers: only with --suite"),
        (["--suite", "drive-suite", "--feedback", "human"], "automatically"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, extra, words):
    done = run_cli(["tune", *extra, "--out", tmp_path / "x"], capsys)
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()
    assert words in line and "Traceback" not in done.stderr


def test_a_suite_file_with_an_unknown_key_is_one_line_naming_it(small, tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(small.read_text().replace("heldout_from:", "heldout_frm:"), encoding="utf-8")
    done = run_cli(["tune", "--suite", bad, "--tuner", "baseline"], capsys)
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()
    assert "unknown key 'heldout_frm'" in line and "line" in line


@pytest.mark.slow
def test_one_scenario_one_round_with_the_embedded_model(small, tmp_path, capsys):
    """The whole suite pipeline with the real embedded model: it proves the pipeline only."""
    args = ["tune", "--suite", f"{small}:tuning", "--model", "local", "--rounds", "1"]
    payload = _json(run_cli([*args, "--out", tmp_path / "run", "--no-cache", "--json"], capsys))
    assert payload["scenarios"] == 1 and set(payload) >= CONTRACT
    assert payload["stage1_accuracy"]["answers"] == 1
    assert payload["stage2_alone_success"]["n"] == 1
    assert payload["calls_per_scenario"]["mean"] >= 2  # stage 1 and stage 2
    assert payload["per_scenario"][0]["stage2_alone"]["calls"] >= 1  # counted on its own
    assert payload["tokens_per_scenario"]["mean"] > 0
