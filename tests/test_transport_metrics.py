"""TR and EI on hand-computed cases, the calibration band, and the rollout's guarantee."""

from __future__ import annotations

import pytest

from gamellm.envs.transport import TransportEnv
from gamellm.envs.transport_episodes import load_layouts
from gamellm.experiments.transport_metrics import (
    efficiency_improvement,
    mean_interval,
    transport_summary,
    wilson_interval,
)
from gamellm.planners.transport_heuristic import run_heuristic
from gamellm.planners.transport_rollout import TransportRolloutPlanner


def rec(ep: int, delivered: int, frames: int = 3000, outcome: str = "done") -> dict:
    return {"episode": ep, "delivered": delivered, "targets": 10, "frames": frames,
            "outcome": outcome}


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


def test_single_heuristic_calibration_band():
    """The frames model is calibrated so one heuristic agent transports 0.5 ± 0.1."""
    trs = []
    for lay in load_layouts():
        env = TransportEnv(lay, 1)
        run_heuristic(env)
        trs.append(env.transport_rate)
    assert 0.4 <= sum(trs) / len(trs) <= 0.6


def play(planner: TransportRolloutPlanner, lay, seed: int) -> TransportEnv:
    env = TransportEnv(lay, 2)
    planner.reset(seed)
    while not env.done:
        env.step_actions(planner.choose(env))
    return env


def test_oracle_rollout_never_below_heuristic_on_test_episodes():
    """On the true house a rollout of the heuristic cannot do worse than the heuristic."""
    planner = TransportRolloutPlanner(oracle=True)
    for lay in load_layouts()[::6]:
        base = TransportEnv(lay, 2)
        run_heuristic(base)
        assert play(planner, lay, 0).delivered >= base.delivered


def heuristic_and_fair(layouts) -> tuple[float, float]:
    heuristic, fair = [], []
    for i, lay in enumerate(layouts):
        base = TransportEnv(lay, 2)
        run_heuristic(base)
        heuristic.append(base.transport_rate)
        fair.append(play(TransportRolloutPlanner(), lay, i).transport_rate)
    return sum(heuristic) / len(heuristic), sum(fair) / len(fair)


def test_fair_rollout_at_or_above_heuristic_on_some_episodes():
    heuristic, fair = heuristic_and_fair(load_layouts()[1::4])
    assert fair >= heuristic


@pytest.mark.slow
def test_fair_rollout_at_or_above_heuristic_on_all_24_episodes():
    heuristic, fair = heuristic_and_fair(load_layouts())
    assert fair >= heuristic and fair >= 0.97
