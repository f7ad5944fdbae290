"""How small a difference the shipped paired comparisons detect, at 80 % power and α = 0.05.

A run's paired comparisons (`gamellm.harness.paired`) say whether two planners differ on the
episodes both played. This module says how large a difference those comparisons can be expected
to find: the smallest difference that a two-sided test at α = 0.05 detects with probability
0.8, for the run's number of episodes. It needs one figure about the planners that no run can
give about itself (power computed from the data it judges says nothing new), so the figure is
measured once per task on other episodes and shipped in `harness/data/power.json`:

- **McNemar** (tasks whose episodes succeed or fail, Stop-the-Poacher): the discordant rate ψ,
  the fraction of episodes won by exactly one of the two planners. With n episodes, each pair
  of outcomes independent, the episodes won only by A and only by B are multinomial with
  probabilities (ψ + δ)/2 and (ψ − δ)/2, where δ = p_A − p_B. Then

  - `mcnemar_power` is the **exact** power of the project's own test (`mcnemar_exact`, the
    two-sided binomial test of the discordant episodes): the number D of discordant episodes
    is Binomial(n, ψ), the episodes won only by A are Binomial(D, 1/2 + δ/(2ψ)) given D, and
    the test's rejection region is read off `mcnemar_exact` for every D;
  - `mcnemar_power_approx` is the usual normal approximation (Connor 1987, *Biometrics* 43,
    207–211): n = (z_{1−α/2} √ψ + z_{power} √(ψ − δ²))² / δ².

  `mcnemar_difference` (the headline, the `difference` of `detectable_difference`) solves the
  exact power for δ with `scipy.optimize.brentq`; `mcnemar_difference_approx` solves Connor's
  formula (its `approximate_difference`). The exact figure is the headline because it is the
  power of the test the tables print, with no approximation beyond the model of independent
  pairs at rate ψ; the exact test is conservative, so it is mostly the larger of the two (by
  about half a point at 64 episodes and ψ = 0.26 or the shipped 0.231). A difference can
  never exceed ψ: where even δ = ψ (every discordant episode won by the same planner) is not
  detected at 80 % power, no difference is, and both give None.
- **Paired t-test** (tasks compared by a figure per episode, transport's rate): the standard
  deviation σ of the per-episode difference. The test of the mean difference δ on n episodes
  rejects with probability P(abs(T) > t_{1−α/2, n−1}), T noncentral t with n − 1 degrees of
  freedom and noncentrality δ √n / σ (`scipy.stats.nct`); `paired_t_difference` solves it for
  δ with `brentq`. It is exact for normal differences.

`detectable_difference(task, episodes)` gives a run's figure as the `DetectableDifference`
record that summary.json stores; `sentence` is the line printed under the paired table.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Final, Literal, Self

from pydantic import Field, model_validator

from gamellm.errors import InputError
from gamellm.harness.statistics import mcnemar_exact
from gamellm.readers import load_json, positions_of
from gamellm.typed import (
    Name,
    Omitted,
    Positive,
    Problem,
    Record,
    Strict,
    Text,
    Whole,
    parse,
    register_format,
)

if TYPE_CHECKING:
    from gamellm.harness.task import Task

ALPHA = 0.05
"""The two-sided level of every shipped comparison."""
POWER = 0.8
"""The power the detectable difference is quoted at."""
DATA_FILE = "data/power.json"
"""The shipped inputs, inside the `gamellm.harness` package."""
MCNEMAR: Final = "mcnemar"
PAIRED_T: Final = "paired-t"

Rate = Annotated[float, Field(strict=True, gt=0, le=1, allow_inf_nan=False)]
"""A fraction of episodes in (0, 1]."""


# ---------------------------------------------------------------------------------------------
# The inputs: one figure per task, measured on paired episodes (harness/data/power.json)


class TaskInput(Strict):
    """One task's input: the figure its comparison's power needs (McNemar's `discordant_rate`,
    the paired t-test's `difference_sd`), measured on two planners' paired episodes."""

    test: Literal["mcnemar", "paired-t"]
    """The task's comparison: mcnemar (episodes that succeed or fail) or paired-t (a figure
    per episode)."""
    discordant_rate: Rate | Omitted = None
    """mcnemar: ψ, the fraction of episodes won by exactly one of the two planners, in (0, 1]."""
    difference_sd: Positive | Omitted = None
    """paired-t: σ, the standard deviation of the per-episode difference of the figure (with
    the n − 1 divisor)."""
    pairs: Annotated[Whole, Field(ge=1)]
    """How many paired episodes the figure was measured on."""
    planners: Annotated[list[Name], Field(min_length=2, max_length=2)]
    """The two planners whose paired episodes gave it."""
    source: Text
    """How the figure was measured: the commands that reproduce it."""

    @model_validator(mode="after")
    def _one_figure_of_its_test(self) -> Self:
        wanted, other = (
            ("discordant_rate", "difference_sd")
            if self.test == MCNEMAR
            else ("difference_sd", "discordant_rate")
        )
        if getattr(self, wanted) is None:
            raise Problem((wanted,), f"missing: the {self.test} test needs it")
        if getattr(self, other) is not None:
            raise Problem((other,), f"not an input of the {self.test} test (give {wanted})")
        if self.test == PAIRED_T and self.pairs < 2:
            raise Problem(("pairs",), "an sd needs at least 2 pairs")
        return self


class PowerFile(Strict):
    """The inputs of the detectable differences (`gamellm/harness/data/power.json`): per task,
    the one figure about two planners' paired outcomes that the power of its comparison needs,
    where it came from and how many pairs it was estimated on."""

    model_config = Strict.model_config | {"title": "Power inputs"}

    version: Literal[1]
    """The file's format version."""
    alpha: Annotated[float, Field(strict=True, gt=0, lt=1)]
    """The two-sided level the figures are quoted at."""
    power: Annotated[float, Field(strict=True, gt=0, lt=1)]
    """The power the figures are quoted at."""
    tasks: dict[str, TaskInput]
    """Per task name, its input: `mcnemar` with `discordant_rate`, or `paired-t` with
    `difference_sd`."""


register_format(
    "power",
    PowerFile,
    "a power input file",
    "the inputs of the detectable differences (gamellm/harness/data/power.json)",
)


def read_inputs(path: str | Path | None = None) -> PowerFile:
    """The power inputs of a file, strictly (an unknown key is an InputError naming it, with
    its line); without `path`, the shipped `harness/data/power.json`."""
    if path is None:
        return _shipped()
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    return parse_inputs(text, str(path))


def parse_inputs(text: str, where: str) -> PowerFile:
    """The power inputs in JSON `text` (`where` names it in errors)."""
    return parse(PowerFile, load_json(text, where), where, positions=positions_of(text))


@functools.cache
def _shipped() -> PowerFile:
    text = resources.files("gamellm.harness").joinpath(DATA_FILE).read_text(encoding="utf-8")
    return parse_inputs(text, f"gamellm/harness/{DATA_FILE}")


# ---------------------------------------------------------------------------------------------
# McNemar


def _check_mcnemar(episodes: int, discordant_rate: float) -> None:
    _check_episodes(episodes)
    if (
        isinstance(discordant_rate, bool)
        or not isinstance(discordant_rate, int | float)
        or not 0 < discordant_rate <= 1
    ):
        raise ValueError(
            f"discordant rate: expected a fraction of episodes in (0, 1], got {discordant_rate!r}"
        )


def _check_episodes(episodes: int, least: int = 1, why: str = "") -> None:
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < least:
        raise ValueError(
            f"episodes: expected a whole number of at least {least}{why}, got {episodes!r}"
        )


def _check_alpha(alpha: float) -> None:
    if not 0 < alpha < 1:
        raise ValueError(f"alpha: expected a level in (0, 1), got {alpha!r}")


def _check_levels(alpha: float, power: float) -> None:
    _check_alpha(alpha)
    if not alpha < power < 1:
        raise ValueError(f"power: expected a probability in (alpha, 1), got {power!r}")


def _check_difference(difference: float, discordant_rate: float) -> None:
    if not 0 <= difference <= discordant_rate:
        raise ValueError(
            f"difference: expected 0 <= difference <= the discordant rate {discordant_rate}, "
            f"got {difference!r}"
        )


@functools.cache
def _critical_counts(episodes: int, alpha: float) -> tuple[int, ...]:
    """For each number d = 0..episodes of discordant episodes, the largest k <= d/2 at which
    `mcnemar_exact(k, d - k)` rejects at `alpha` (-1: no split of d rejects). The test rejects
    exactly when the smaller of the two counts is at most that k."""
    out: list[int] = []
    k = -1
    for d in range(episodes + 1):
        while k + 1 <= d // 2 and mcnemar_exact(k + 1, d - k - 1) <= alpha:
            k += 1
        out.append(k)
    return tuple(out)


def mcnemar_power(
    episodes: int, discordant_rate: float, difference: float, alpha: float = ALPHA
) -> float:
    """The exact power of `mcnemar_exact` at level `alpha` on `episodes` independent pairs
    with discordant rate ψ and success difference δ = `difference` (0 <= δ <= ψ)."""
    _check_mcnemar(episodes, discordant_rate)
    _check_alpha(alpha)
    _check_difference(difference, discordant_rate)
    import numpy as np

    stats = _stats()
    critical = np.array(_critical_counts(episodes, alpha))
    d = np.arange(episodes + 1)
    q = min(1.0, 0.5 + difference / (2 * discordant_rate))
    # given d, the test rejects when the episodes won only by A are <= k or >= d - k (k < d/2,
    # so the two tails never overlap; k = -1 gives two empty tails)
    rejects = stats.binom.cdf(critical, d, q) + stats.binom.sf(d - critical - 1, d, q)
    weights = stats.binom.pmf(d, episodes, discordant_rate)
    return float(min(1.0, np.sum(weights * rejects)))


def mcnemar_power_approx(
    episodes: int, discordant_rate: float, difference: float, alpha: float = ALPHA
) -> float:
    """Connor's normal approximation of McNemar's power: Φ((δ √n − z_{1−α/2} √ψ) / √(ψ − δ²))."""
    _check_mcnemar(episodes, discordant_rate)
    _check_alpha(alpha)
    _check_difference(difference, discordant_rate)
    stats = _stats()
    z = float(stats.norm.ppf(1 - alpha / 2))
    spread = math.sqrt(max(discordant_rate - difference**2, 0.0))
    top = difference * math.sqrt(episodes) - z * math.sqrt(discordant_rate)
    if spread == 0.0:
        return 1.0 if top > 0 else 0.0
    return float(stats.norm.cdf(top / spread))


def mcnemar_difference(
    episodes: int, discordant_rate: float, alpha: float = ALPHA, power: float = POWER
) -> float | None:
    """The headline: the smallest difference abs(p_A − p_B) that `mcnemar_exact` detects with
    probability `power` on `episodes` pairs of discordant rate ψ (exact power, solved by
    brentq); None when no difference is (not even δ = ψ)."""
    _check_mcnemar(episodes, discordant_rate)
    _check_levels(alpha, power)
    if mcnemar_power(episodes, discordant_rate, discordant_rate, alpha) < power:
        return None
    return _solve(
        lambda delta: mcnemar_power(episodes, discordant_rate, delta, alpha) - power,
        0.0,
        discordant_rate,
    )


def mcnemar_difference_approx(
    episodes: int, discordant_rate: float, alpha: float = ALPHA, power: float = POWER
) -> float | None:
    """Connor's formula n = (z_{1−α/2} √ψ + z_{power} √(ψ − δ²))² / δ² solved for δ in (0, ψ]
    (brentq); None when even δ = ψ needs more than `episodes` pairs."""
    _check_mcnemar(episodes, discordant_rate)
    _check_levels(alpha, power)
    stats = _stats()
    z_alpha = float(stats.norm.ppf(1 - alpha / 2))
    z_power = float(stats.norm.ppf(power))
    psi = discordant_rate

    def excess(delta: float) -> float:  # increasing in delta; its root is the answer
        need = z_alpha * math.sqrt(psi) + z_power * math.sqrt(max(psi - delta**2, 0.0))
        return episodes * delta**2 - need**2

    if excess(psi) < 0:
        return None
    return _solve(excess, 0.0, psi)


# ---------------------------------------------------------------------------------------------
# Paired t-test


def _check_t(episodes: int, sd: float) -> None:
    _check_episodes(episodes, 2, " (the paired t-test estimates the sd from the episodes)")
    if isinstance(sd, bool) or not isinstance(sd, int | float) or not math.isfinite(sd) or sd <= 0:
        raise ValueError(f"difference sd: expected a number above 0, got {sd!r}")


def paired_t_power(episodes: int, sd: float, difference: float, alpha: float = ALPHA) -> float:
    """The power of the two-sided paired t-test at level `alpha` on `episodes` pairs whose
    differences have mean `difference` and standard deviation `sd` (noncentral t)."""
    _check_t(episodes, sd)
    _check_alpha(alpha)
    stats = _stats()
    df = episodes - 1
    critical = float(stats.t.ppf(1 - alpha / 2, df))
    shift = abs(difference) * math.sqrt(episodes) / sd
    upper = float(stats.nct.sf(critical, df, shift))
    # the wrong-sign tail: at most alpha / 2, and so small where scipy's nct gives nan (far
    # below 1e-9 at a shift of 5 or more) that 0 is its value to double precision
    lower = float(stats.nct.cdf(-critical, df, shift))
    if not math.isfinite(lower) and shift >= 5:
        lower = 0.0
    if not (math.isfinite(upper) and math.isfinite(lower)):
        raise ArithmeticError(f"noncentral t: no power at df {df}, shift {shift}")
    return upper + lower


def paired_t_difference(
    episodes: int, sd: float, alpha: float = ALPHA, power: float = POWER
) -> float:
    """The smallest mean difference that the paired t-test detects with probability `power`
    on `episodes` pairs whose differences have standard deviation `sd` (brentq on the
    noncentral t's power)."""
    _check_t(episodes, sd)
    _check_levels(alpha, power)

    def short(delta: float) -> float:
        return paired_t_power(episodes, sd, delta, alpha) - power

    high = sd
    while short(high) < 0:
        high *= 2
    return _solve(short, 0.0, high)


# ---------------------------------------------------------------------------------------------
# A run's figure


class DiscordantRate(Record):
    """McNemar's input: the discordant rate and the pairs it was estimated on."""

    discordant_rate: float = Field(gt=0, le=1)
    """ψ: the fraction of episodes won by exactly one of two planners."""
    pairs: int = Field(ge=1)
    """Paired episodes ψ was estimated on."""
    planners: list[str]
    """The two planners that gave it."""


class DifferenceSD(Record):
    """The paired t-test's input: the sd of the per-episode difference and its pairs."""

    difference_sd: float = Field(gt=0)
    """σ: the standard deviation of the per-episode difference."""
    pairs: int = Field(ge=2)
    """Paired episodes σ was estimated on."""
    planners: list[str]
    """The two planners that gave it."""


class DetectableDifference(Record):
    """The smallest difference a run's paired comparisons detect at `power` and two-sided
    `alpha`, for its number of episodes, from an input measured on other paired episodes."""

    test: Literal["mcnemar", "paired-t"]
    """The comparison: McNemar's exact test (success) or the paired t-test (a figure per
    episode)."""
    episodes: int = Field(ge=1)
    """The paired episodes it is computed for (the run's)."""
    alpha: float = Field(gt=0, lt=1)
    """The two-sided level."""
    power: float = Field(gt=0, lt=1)
    """The probability of detecting a difference of this size."""
    difference: float | None = Field(ge=0)
    """The smallest detectable difference: of success rates (a fraction, McNemar's exact power)
    or of the mean figure (paired t); null when no difference is detectable with so few
    episodes."""
    approximate_difference: float | None = Field(ge=0)
    """McNemar: the same from Connor's normal approximation (null where it finds none, and for
    the paired t-test, whose figure is exact)."""
    input: DiscordantRate | DifferenceSD
    """What the power was computed from."""
    source: str
    """How the input was measured."""


def comparison_of(task: Task) -> str | None:
    """The comparison a task's paired table uses: paired-t (a paired metric), mcnemar (success
    outcomes) or None."""
    if task.paired_metric is not None:
        return PAIRED_T
    if task.success_outcomes:
        return MCNEMAR
    return None


def detectable_difference(
    task: Task, episodes: int, inputs: PowerFile | None = None
) -> DetectableDifference | None:
    """The detectable difference of `task`'s paired comparisons on `episodes` episodes, from
    `inputs` (default: the shipped file); None for a task without paired comparisons or
    without an input of its test."""
    _check_episodes(episodes)
    test = comparison_of(task)
    inputs = inputs if inputs is not None else read_inputs()
    given = inputs.tasks.get(task.name)
    if test is None or given is None or given.test != test:
        return None
    alpha, power = inputs.alpha, inputs.power
    if given.discordant_rate is not None:
        psi = given.discordant_rate
        return DetectableDifference(
            test=MCNEMAR,
            episodes=episodes,
            alpha=alpha,
            power=power,
            difference=_rounded(mcnemar_difference(episodes, psi, alpha, power)),
            approximate_difference=_rounded(mcnemar_difference_approx(episodes, psi, alpha, power)),
            input=DiscordantRate(
                discordant_rate=psi, pairs=given.pairs, planners=list(given.planners)
            ),
            source=given.source,
        )
    sd = given.difference_sd
    assert sd is not None  # the file's check: each input has the figure of its test
    return DetectableDifference(
        test=PAIRED_T,
        episodes=episodes,
        alpha=alpha,
        power=power,
        difference=_rounded(paired_t_difference(episodes, sd, alpha, power))
        if episodes >= 2
        else None,
        approximate_difference=None,
        input=DifferenceSD(difference_sd=sd, pairs=given.pairs, planners=list(given.planners)),
        source=given.source,
    )


def for_pairs(task: Task, pairs: Sequence[Mapping[str, Any]]) -> dict[str, Any] | None:
    """The `detectable_difference` object of a run's paired comparisons (JSON), for the fewest
    episodes any pair shares; None without pairs."""
    if not pairs:
        return None
    found = detectable_difference(task, min(int(p["episodes"]) for p in pairs))
    return found.model_dump(mode="json") if found is not None else None


def sentence(found: Mapping[str, Any], words: str) -> str:
    """The line under a paired table: what its comparisons detect (`words` names the paired
    figure, e.g. "transport rate")."""
    level = f"{100 * found['power']:.0f} % power"
    alpha = f"α = {found['alpha']:g}"
    inputs = found["input"]
    if found["test"] == MCNEMAR:
        how = (
            f"McNemar, {found['episodes']} episodes, {alpha}, for planners that disagree on "
            f"{100 * inputs['discordant_rate']:.1f} % of episodes"
        )
        if found["difference"] is None:
            return (
                f"These paired comparisons detect no difference in success rate at {level} "
                f"({how}: too few discordant episodes)."
            )
        return (
            f"These paired comparisons detect a difference of "
            f"{100 * found['difference']:.1f} points in success rate at {level} ({how})."
        )
    how = (
        f"paired t-test, {found['episodes']} episodes, {alpha}, per-episode differences of "
        f"sd {inputs['difference_sd']:.3f}"
    )
    if found["difference"] is None:
        return f"These paired comparisons detect no difference in {words} ({how})."
    return (
        f"These paired comparisons detect a mean difference of {found['difference']:.3f} in "
        f"{words} at {level} ({how})."
    )


# ---------------------------------------------------------------------------------------------


def _solve(fn: Any, low: float, high: float) -> float:
    from scipy.optimize import brentq

    return float(brentq(fn, low, high, xtol=1e-10, rtol=1e-10))


def _rounded(value: float | None) -> float | None:
    return None if value is None else round(value, 6)


def _stats() -> Any:
    from scipy import stats

    return stats
