"""Paired comparisons: McNemar's exact test and paired t-intervals, in the harness's outputs."""

from __future__ import annotations

import json

import pytest
from scipy import stats

from gamellm.harness import run_experiment
from gamellm.harness.statistics import mcnemar_exact, paired_difference
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.task import TASK as POACHER
from gamellm.tasks.transport.task import TASK as TRANSPORT
from gamellm.tasks.transport.task import TransportOptions


def test_mcnemar_exact_is_the_two_sided_binomial_test_of_the_discordant_episodes():
    assert mcnemar_exact(10, 2) == pytest.approx(2 * stats.binom.cdf(2, 12, 0.5))
    assert mcnemar_exact(3, 3) == pytest.approx(1.0)
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(0, 8) == pytest.approx(2 * 0.5**8)


def test_paired_difference_and_its_interval():
    mean, ci = paired_difference([0.9, 0.8, 1.0, 0.7], [0.6, 0.7, 0.8, 0.5])
    diffs = [0.3, 0.1, 0.2, 0.2]
    assert mean == pytest.approx(0.2)
    half = stats.t.ppf(0.975, 3) * stats.tstd(diffs) / 2
    assert ci == pytest.approx((0.2 - half, 0.2 + half))
    assert paired_difference([1.0], [0.5]) == (0.5, None)


@pytest.mark.slow
def test_a_poacher_run_carries_mcnemar_for_every_pair(tmp_path):
    # 16 episodes and 4 samples a decision for the oracle: what is checked is the pairing, and
    # random and heuristic still disagree on half of these episodes
    result = run_experiment(
        POACHER,
        ["random", "heuristic", "oracle"],
        episodes=16,
        seed=200_000,
        options=PoacherOptions(rollout_samples=4),
        out_dir=tmp_path,
        progress=False,
        workers=2,
    )
    pairs = {(p["a"], p["b"]): p for p in result.paired}
    assert set(pairs) == {("random", "heuristic"), ("random", "oracle"), ("heuristic", "oracle")}
    row = pairs[("random", "heuristic")]
    won = {
        name: {r.episode for r in result.records[name] if r.outcome != "poached"}
        for name in ("random", "heuristic")
    }
    assert row["won_only_by_a"] == len(won["random"] - won["heuristic"])
    assert row["won_only_by_b"] == len(won["heuristic"] - won["random"]) > 0  # it can fail
    assert row["mcnemar_p"] == pytest.approx(
        mcnemar_exact(row["won_only_by_a"], row["won_only_by_b"])
    )
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["paired"] == json.loads(json.dumps(result.paired))
    assert result.to_json(as_all=True)["paired"] == result.paired


def test_a_transport_run_carries_the_paired_transport_rate_difference():
    result = run_experiment(
        TRANSPORT,
        ["single", "heuristic"],
        options=TransportOptions(generated=4),
        seed=200_000,
        progress=False,
    )
    (row,) = result.paired
    assert row["metric"] == "transport_rate" and row["episodes"] == 4
    singles = [r["transport_rate"] for r in result.records["single"]]
    pairs = [r["transport_rate"] for r in result.records["heuristic"]]
    assert row["mean_difference"] == pytest.approx(sum(singles) / 4 - sum(pairs) / 4)


def test_expected_scoring_with_a_model_that_gives_no_probabilities_stops_the_run():
    import re

    from gamellm.llm import LLMConfigError, make_client
    from gamellm.planners import DesignOptions

    def table(messages):
        text = messages[-1]["content"]
        rows = int(re.search(r"(\d+) rows, one per", text).group(1))
        cols = int(re.search(r"(\d+) integers per row", text).group(1))
        return json.dumps({"scores": [[1] * cols] * rows})

    client = make_client("scripted", cache=False, replies=[table] * 5)
    with pytest.raises(LLMConfigError, match="--scoring greedy"):
        run_experiment(
            POACHER,
            ["game-llm"],
            episodes=1,
            client=client,
            progress=False,
            design=DesignOptions(scoring="expected"),
        )
