"""The statistics every comparison uses, built on `scipy.stats`: intervals and counts.

- `wilson_interval`: the Wilson score interval of a success proportion (episodes are the unit).
- `mean_interval`: the Student-t interval of a mean over episodes (for rates such as TR).
- `mcnemar_exact`: McNemar's exact test of two planners' successes on the same episodes (the
  two-sided binomial test of the episodes only one of them won).
- `paired_difference`: the mean of per-episode differences with its Student-t interval.
- `count_outcomes`: how many episodes ended in each outcome.
"""

from __future__ import annotations

import functools
import math
from collections import Counter
from collections.abc import Iterable, Sequence
from types import ModuleType

CONFIDENCE = 0.95


@functools.cache
def _stats() -> ModuleType:
    """`scipy.stats`, imported on first use: it takes over half a second, and every `gamellm`
    command imports this module whether or not it reports an interval."""
    from scipy import stats

    return stats


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of successes/n; (0, 1) when there are no trials."""
    if n < 0 or not 0 <= successes <= n:
        raise ValueError(f"need 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return 0.0, 1.0
    ci = (
        _stats()
        .binomtest(int(successes), int(n))
        .proportion_ci(confidence_level=confidence, method="wilson")
    )
    return max(0.0, float(ci.low)), min(1.0, float(ci.high))


def mean_interval(
    values: Sequence[float], confidence: float = CONFIDENCE
) -> tuple[float, float] | None:
    """Student-t interval of the mean of `values`; None with fewer than two values."""
    n = len(values)
    if n < 2:
        return None
    mean = sum(values) / n
    var = sum((v - mean) ** 2 for v in values) / (n - 1)
    half = float(_stats().t.ppf(0.5 + confidence / 2, n - 1)) * math.sqrt(var / n)
    return mean - half, mean + half


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact p-value that planners A and B succeed equally often, from the episodes
    only A won and only B won (1.0 when no episode tells them apart)."""
    if only_a < 0 or only_b < 0:
        raise ValueError("counts must be non-negative")
    discordant = only_a + only_b
    if discordant == 0 or only_a == only_b:
        return 1.0
    if discordant > _EXACT_UP_TO:
        return float(_stats().binomtest(only_a, discordant, 0.5).pvalue)
    # Binomial(d, 1/2) is symmetric, so the two-sided p-value is twice the smaller tail:
    # 2 * sum_{i <= k} C(d, i) / 2^d, summed in integers (the correctly rounded value; scipy's
    # binomtest agrees within 2e-13 relative, on every split of d <= 400 and on random splits up
    # to 2000, and takes 20 times longer)
    k = min(only_a, only_b)
    term = tail = 1
    for i in range(k):
        term = term * (discordant - i) // (i + 1)
        tail += term
    return min(1.0, tail / (1 << (discordant - 1)))


#: discordant episodes up to which `mcnemar_exact` sums in integers (beyond, scipy's binomtest)
_EXACT_UP_TO = 2000


def paired_difference(
    a: Sequence[float], b: Sequence[float], confidence: float = CONFIDENCE
) -> tuple[float, tuple[float, float] | None]:
    """Mean of a_i − b_i over paired episodes, and its Student-t interval (None below two)."""
    if len(a) != len(b):
        raise ValueError("paired values need the same episodes")
    if not a:
        raise ValueError("no paired episodes")
    diffs = [x - y for x, y in zip(a, b, strict=True)]
    return sum(diffs) / len(diffs), mean_interval(diffs, confidence)


def count_outcomes(outcomes: Iterable[str]) -> Counter[str]:
    """How many episodes ended in each outcome."""
    return Counter(outcomes)
