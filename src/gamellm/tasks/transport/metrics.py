"""Transport metrics (paper §4.3.2): transport rate, efficiency improvement, frames, intervals.

- TR of an episode = delivered targets / targets; the run's TR is the plain mean over episodes
  (as TDW-MAT's `avg_finish`). An episode that ended in an error keeps what it delivered before
  the error (never more), and is counted in `errors`.
- EI = mean over episodes of (TR_multi − TR_single) / TR_multi, with TR_single from the `single`
  planner on the same episodes. Episodes with TR_multi = 0 have no defined ratio: they are left
  out and counted in `ei_excluded`.
- A record without figures (the harness's record of an episode that crashed) counts as
  TR 0 and 0 frames, and as an error.
- 95 % intervals are Student-t intervals over episodes (the episode is the unit that varies;
  targets within an episode are not independent), clipped to [0, 1] for TR. With one episode the
  TR interval is the Wilson interval of its delivered/targets count, and EI has none.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from gamellm.harness.statistics import mean_interval, wilson_interval


def episode_transport_rate(delivered: int, targets: int) -> float:
    """Delivered / targets for one episode."""
    if targets <= 0:
        raise ValueError("an episode needs at least one target")
    return delivered / targets


@dataclass(frozen=True)
class EfficiencyImprovement:
    """EI over the episodes where it is defined, with its interval and the exclusions."""

    value: float | None
    ci95: tuple[float, float] | None
    per_episode: tuple[float | None, ...]
    excluded: int


def efficiency_improvement(
    tr_multi: Sequence[float], tr_single: Sequence[float]
) -> EfficiencyImprovement:
    """EI = mean of (TR_multi − TR_single) / TR_multi over episodes with TR_multi > 0."""
    if len(tr_multi) != len(tr_single):
        raise ValueError("EI needs the same episodes for the multi- and single-agent runs")
    ratios: list[float | None] = [
        (m - s) / m if m > 0 else None for m, s in zip(tr_multi, tr_single, strict=True)
    ]
    kept = [r for r in ratios if r is not None]
    value = sum(kept) / len(kept) if kept else None
    return EfficiencyImprovement(value, mean_interval(kept), tuple(ratios), len(ratios) - len(kept))


def _with_figures(record: Mapping[str, Any]) -> Mapping[str, Any]:
    if "delivered" in record and "targets" in record:
        return record
    return {**record, "delivered": 0, "targets": 1, "frames": 0, "outcome": "error"}


def transport_summary(
    records: Sequence[Mapping[str, Any]],
    single_records: Sequence[Mapping[str, Any]] | None = None,
) -> dict[str, Any]:
    """Table-2 figures of one planner's episode records (keys `delivered`, `targets`, `frames`,
    `outcome`, `episode`), with EI against `single_records` matched by `episode`."""
    if not records:
        raise ValueError("no episodes to summarise")
    ordered = [_with_figures(r) for r in sorted(records, key=lambda r: r["episode"])]
    trs = [episode_transport_rate(r["delivered"], r["targets"]) for r in ordered]
    mean = sum(trs) / len(trs)
    if len(trs) == 1:
        ci = wilson_interval(ordered[0]["delivered"], ordered[0]["targets"])
    else:
        lo, hi = mean_interval(trs)  # type: ignore[misc]
        ci = (max(0.0, lo), min(1.0, hi))
    out: dict[str, Any] = {
        "episodes": len(ordered),
        "transport_rate": mean,
        "ci95": [ci[0], ci[1]],
        "ei": None,
        "ei_ci95": None,
        "ei_excluded": 0,
        "frames_mean": sum(r["frames"] for r in ordered) / len(ordered),
        "errors": sum(1 for r in ordered if r.get("outcome") == "error"),
        "per_episode": trs,
    }
    if single_records is not None:
        by_episode = {r["episode"]: r for r in single_records}
        missing = [r["episode"] for r in ordered if r["episode"] not in by_episode]
        if missing:
            raise ValueError(f"no single-agent run for episodes {missing}")
        singles = [
            episode_transport_rate(
                _with_figures(by_episode[r["episode"]])["delivered"],
                _with_figures(by_episode[r["episode"]])["targets"],
            )
            for r in ordered
        ]
        ei = efficiency_improvement(trs, singles)
        out["ei"] = ei.value
        out["ei_ci95"] = list(ei.ci95) if ei.ci95 else None
        out["ei_excluded"] = ei.excluded
    return out
