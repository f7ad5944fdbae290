"""TR and EI on hand-computed cases, the calibration band, and the rollout's guarantee."""

from __future__ import annotations

import pytest

from gamellm.harness import run_experiment
from gamellm.harness.statistics import mean_interval, wilson_interval
from gamellm.tasks.transport.heuristic import run_heuristic
from gamellm.tasks.transport.layouts import load_layouts
from gamellm.tasks.transport.metrics import efficiency_improvement, transport_summary
from gamellm.tasks.transport.task import TASK, TransportOptions
from gamellm.tasks.transport.world import TransportWorld


def rec(ep: int, delivered: int, frames: int = 3000, outcome: str = "done") -> dict:
    return {
        "episode": ep,
        "delivered": delivered,
        "targets": 10,
        "frames": frames,
        "outcome": outcome,
    }


def test_transport_rate_and_ei_hand_computed():
    multi = [rec(0, 8, 2000), rec(1, 5), rec(2, 0), rec(3, 10, 1000, "error")]
    single = [rec(0, 4), rec(1, 5), rec(2, 3), rec(3, 6)]
    out = transport_summary(multi, single)
    assert out["transport_rate"] == pytest.approx((0.8 + 0.5 + 0.0 + 1.0) / 4)
    # EI over episodes 0, 1, 3: (0.8-0.4)/0.8 = 0.5, 0, (1.0-0.6)/1.0 = 0.4; episode 2 excluded
    assert out["ei"] == pytest.approx((0.5 + 0.0 + 0.4) / 3)
    assert out["ei_excluded"] == 1
    assert out["errors"] == 1
    assert out["frames_mean"] == pytest.approx((2000 + 3000 + 3000 + 1000) / 4)
    lo, hi = out["ci95"]
    assert 0.0 <= lo < out["transport_rate"] < hi <= 1.0
    assert out["ei_ci95"][0] < out["ei"] < out["ei_ci95"][1]


def test_ei_all_excluded_and_negative():
    ei = efficiency_improvement([0.0, 0.0], [0.2, 0.0])
    assert ei.value is None and ei.excluded == 2
    ei = efficiency_improvement([0.5], [1.0])
    assert ei.value == pytest.approx(-1.0) and ei.ci95 is None
    with pytest.raises(ValueError):
        transport_summary([rec(5, 3)], [rec(4, 3)])


def test_intervals():
    lo, hi = wilson_interval(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    lo, hi = mean_interval([0.4, 0.6])  # mean 0.5, s = 0.1414, t(0.975, 1) = 12.706
    assert hi - 0.5 == pytest.approx(12.7062 * 0.1, rel=1e-3)
    assert mean_interval([0.5]) is None
    assert transport_summary([rec(0, 10)])["ci95"][1] == pytest.approx(1.0)


@pytest.mark.regression_guard
@pytest.mark.slow
def test_calibration_bands_on_generated_tuning_houses():
    """Regression guard: the frames and view models were calibrated on generated houses (seeds
    0-199, these among them) so that one heuristic agent transports 0.5 ± 0.1, the pair
    heuristic 0.60-0.80 with EI 15-40 %, and the omniscient pair (`oracle`) at least 0.10 more."""
    result = run_experiment(
        TASK,
        ["heuristic", "oracle"],
        options=TransportOptions(generated=40),
        seed=0,
        progress=False,
    )
    single = [r["transport_rate"] for r in result.reference or []]
    heuristic = result.summary_json("heuristic")
    oracle = result.summary_json("oracle")
    assert 0.4 <= sum(single) / len(single) <= 0.6
    assert 0.6 <= heuristic["transport_rate"] <= 0.8
    assert 0.15 <= heuristic["ei"] <= 0.40
    assert oracle["transport_rate"] >= heuristic["transport_rate"] + 0.10


@pytest.mark.regression_guard
def test_single_agent_band_on_the_24_test_layouts():
    """Regression guard: not tuned on the 24 layouts, but one agent measured 0.52 there after
    the calibration on generated houses; this keeps it in the 0.5 ± 0.1 band."""
    trs = []
    for lay in load_layouts():
        world = TransportWorld(lay, 1)
        world.reset(seed=len(trs))
        run_heuristic(world)
        trs.append(world.transport_rate)
    assert 0.4 <= sum(trs) / len(trs) <= 0.6


def rates(planners: list[str], houses: int, seed: int) -> dict[str, list[float]]:
    """Per-house transport rates of each planner on generated houses seed..seed+houses-1."""
    result = run_experiment(
        TASK, planners, options=TransportOptions(generated=houses), seed=seed, progress=False
    )
    return {p: [r["transport_rate"] for r in result.records[p]] for p in planners}


@pytest.mark.regression_guard
def test_oracle_rollout_never_below_heuristic():
    """The omniscient pair (every object known) does at least as well as the heuristic.

    Regression guard: nothing makes the oracle win every house (it plans by rollouts, not
    exactly); the calibration on generated houses 0–199 put it 0.26 above the heuristic on
    average (docs/explanation/simulators.md), and on these four (seeds 100000–100003) it is at
    or above it house by house."""
    got = rates(["heuristic", "oracle"], 4, 100_000)
    assert all(o >= h for h, o in zip(got["heuristic"], got["oracle"], strict=True))


@pytest.mark.slow  # 32-sample rollouts on 24 houses: the shipped planner, about a minute
@pytest.mark.regression_guard
def test_fair_rollout_at_or_above_heuristic_on_24_unseen_houses():
    """Regression guard: the calibration on generated houses 0–199 put `game-rollout` about
    0.07 above the heuristic on average; on 24 houses not tuned on (seeds 100000–100023) it
    delivers at least as much in sum."""
    got = rates(["heuristic", "game-rollout"], 24, 100_000)
    assert sum(got["game-rollout"]) >= sum(got["heuristic"])
