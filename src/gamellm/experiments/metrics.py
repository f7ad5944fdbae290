"""Success rates with Wilson 95 % score intervals (fractions in [0, 1]) and outcome counts."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from gamellm.llm import STATS_KEYS

Z95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion; (0, 1) when n is 0."""
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def count_outcomes(records: Iterable[Mapping[str, Any]]) -> Counter[str]:
    """How many episodes ended in each outcome."""
    return Counter(str(r["outcome"]) for r in records)


def sum_llm(records: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """LLM totals over episode records, with the LLM layer's keys."""
    total: dict[str, Any] = {key: 0 for key in STATS_KEYS}
    for record in records:
        for key in STATS_KEYS:
            total[key] += (record.get("llm") or {}).get(key, 0)
    total["latency_s"] = round(float(total["latency_s"]), 6)
    return total


def success_summary(
    records: Sequence[Mapping[str, Any]],
    success_outcomes: Iterable[str],
) -> dict[str, Any]:
    """success_rate and ci95 over all episodes; episodes ending in `error` count as failures."""
    wins = sum(1 for r in records if r["outcome"] in set(success_outcomes))
    n = len(records)
    lo, hi = wilson_interval(wins, n)
    return {"success_rate": wins / n if n else 0.0, "ci95": [lo, hi]}
