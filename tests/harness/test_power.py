"""The detectable difference of the shipped paired comparisons (`gamellm.harness.power`): the
paired t-test against the noncentral t and a textbook value, McNemar's exact power and Connor's
formula against a seeded simulation of the project's own test, monotonicity in the episodes,
bad input, the strictly read data file, and the figure in a real run's summary.json and table."""

from __future__ import annotations

import functools
import itertools
import json
import math

import numpy as np
import pytest
from scipy import integrate, stats

from cli_run import run_cli
from gamellm.errors import InputError
from gamellm.harness import run_experiment
from gamellm.harness.power import (
    MCNEMAR,
    PAIRED_T,
    DetectableDifference,
    comparison_of,
    detectable_difference,
    mcnemar_difference,
    mcnemar_difference_approx,
    mcnemar_power,
    mcnemar_power_approx,
    paired_t_difference,
    paired_t_power,
    parse_inputs,
    read_inputs,
    sentence,
)
from gamellm.harness.statistics import mcnemar_exact
from gamellm.tasks.poacher.task import TASK as POACHER
from gamellm.tasks.transport.task import TASK as TRANSPORT
from gamellm.tasks.transport.task import TransportOptions

Z_ALPHA = stats.norm.ppf(0.975)
Z_POWER = stats.norm.ppf(0.8)


# --- the paired t-test ------------------------------------------------------------------------


def t_power_by_integration(n: int, sd: float, delta: float) -> float:
    """The paired t-test's power straight from its definition, T = (Z + λ) / √(V / df) with Z
    normal and V chi-square: the mean over V of P(|T| > t_crit), by quadrature (no nct)."""
    df = n - 1
    critical = stats.t.ppf(0.975, df)
    shift = delta * math.sqrt(n) / sd

    def given(v: float) -> float:
        scale = critical * math.sqrt(v / df)
        tails = stats.norm.cdf(shift - scale) + stats.norm.cdf(-shift - scale)
        return float(tails * stats.chi2.pdf(v, df))

    return integrate.quad(given, 0, stats.chi2.isf(1e-13, df), limit=500)[0]


def test_the_paired_t_difference_is_where_the_noncentral_t_power_reaches_80_percent():
    for n, sd in [(2, 1.0), (3, 0.5), (10, 0.3), (72, 0.12), (500, 2.0)]:
        delta = paired_t_difference(n, sd)
        assert paired_t_power(n, sd, delta) == pytest.approx(0.8, abs=1e-7)
        assert t_power_by_integration(n, sd, delta) == pytest.approx(0.8, abs=1e-6)
        if n > 2:  # scipy's nct gives nan for the lower tail at 1 degree of freedom
            critical = stats.t.ppf(0.975, n - 1)
            shift = delta * math.sqrt(n) / sd
            direct = stats.nct.sf(critical, n - 1, shift) + stats.nct.cdf(-critical, n - 1, shift)
            assert direct == pytest.approx(0.8, abs=1e-7)


def test_the_paired_t_test_matches_the_textbook_effect_size_of_one_half():
    # Cohen's d = 0.5, two-sided α = 0.05: 34 pairs give 80.8 % power, 33 fall short (G*Power)
    assert paired_t_power(34, 1.0, 0.5) == pytest.approx(0.8078, abs=1e-4)
    assert paired_t_power(33, 1.0, 0.5) < 0.8 < paired_t_power(34, 1.0, 0.5)
    assert paired_t_difference(34, 1.0) < 0.5 < paired_t_difference(33, 1.0)
    # the difference scales with the sd, and large samples approach the normal formula
    assert paired_t_difference(40, 0.2) == pytest.approx(0.2 * paired_t_difference(40, 1.0))
    normal = (Z_ALPHA + Z_POWER) / math.sqrt(5000)
    assert paired_t_difference(5000, 1.0) == pytest.approx(normal, rel=1e-3)


# --- McNemar ----------------------------------------------------------------------------------


def simulated_power(n: int, psi: float, delta: float, trials: int, seed: int) -> float:
    """How often `mcnemar_exact` rejects at 0.05 on `trials` simulated runs of n independent
    pairs, (psi + delta)/2 won only by A and (psi - delta)/2 only by B."""
    rng = np.random.default_rng(seed)
    draws = rng.multinomial(n, [(psi + delta) / 2, (psi - delta) / 2, 1 - psi], size=trials)
    rejected = sum(_rejects(int(only_a), int(only_b)) for only_a, only_b, _ in draws)
    return rejected / trials


@functools.cache
def _rejects(only_a: int, only_b: int) -> bool:
    """`mcnemar_exact` at 0.05, remembered across the simulations (each asks the same counts)."""
    return mcnemar_exact(only_a, only_b) <= 0.05


@pytest.mark.parametrize("n, psi", [(64, 0.26), (200, 0.26), (200, 0.5)])
def test_mcnemar_power_and_both_differences_against_a_seeded_simulation(n, psi):
    exact = mcnemar_difference(n, psi)
    approx = mcnemar_difference_approx(n, psi)
    assert exact is not None and approx is not None
    # the exact power is that of the project's own test: the simulation agrees within 3 SE
    trials = 4000
    se = math.sqrt(0.8 * 0.2 / trials)
    assert simulated_power(n, psi, exact, trials, seed=7) == pytest.approx(0.8, abs=3 * se)
    for delta in (0.0, approx, psi):
        got = simulated_power(n, psi, delta, trials, seed=11)
        assert mcnemar_power(n, psi, delta) == pytest.approx(got, abs=0.025)
    # Connor's normal approximation: its difference has about 80 % power in the simulation
    assert simulated_power(n, psi, approx, trials, seed=13) == pytest.approx(0.8, abs=0.05)
    # the exact test is conservative, so it needs a little more than the approximation
    assert approx < exact < approx + 0.015


def test_connor_s_formula_solved_for_the_difference_gives_back_the_episodes():
    for n, psi in [(64, 0.26), (200, 0.085), (1000, 0.9)]:
        delta = mcnemar_difference_approx(n, psi)
        assert delta is not None
        need = (Z_ALPHA * math.sqrt(psi) + Z_POWER * math.sqrt(psi - delta**2)) ** 2 / delta**2
        assert need == pytest.approx(n, rel=1e-8)
        assert mcnemar_power_approx(n, psi, delta) == pytest.approx(0.8, abs=1e-6)


def test_no_difference_is_detectable_when_even_all_discordant_episodes_one_way_are_too_few():
    # 8.5 % discordant of 64 episodes: about 5 discordant episodes, and 5 of 5 one way has
    # p = 0.0625
    assert mcnemar_difference(64, 0.085) is None
    assert mcnemar_difference_approx(64, 0.085) is None
    assert mcnemar_difference(1, 1.0) is None
    assert mcnemar_power(64, 0.085, 0.085) < 0.8
    assert mcnemar_difference(200, 0.085) is not None


@pytest.mark.slow
def test_the_detectable_difference_shrinks_as_the_episodes_grow():
    approx = [mcnemar_difference_approx(n, 0.3) for n in range(40, 400, 7)]
    assert all(a > b for a, b in itertools.pairwise(approx))
    # the exact test's power saw-tooths in n (discrete p-values), but not across these steps
    exact = [mcnemar_difference(n, 0.3) for n in (32, 64, 128, 200, 256, 512)]
    assert all(a > b for a, b in itertools.pairwise(exact))
    paired = [paired_t_difference(n, 0.1) for n in range(2, 200)]
    assert all(a > b for a, b in itertools.pairwise(paired))
    # and grows with the discordant rate at a fixed count
    by_rate = [mcnemar_difference(200, psi) for psi in (0.1, 0.2, 0.4, 0.8, 1.0)]
    assert all(a < b for a, b in itertools.pairwise(by_rate))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: mcnemar_difference(64, 0.0), r"discordant rate: .*\(0, 1\], got 0\.0"),
        (lambda: mcnemar_difference(64, 1.2), r"discordant rate: .*\(0, 1\], got 1\.2"),
        (lambda: mcnemar_difference_approx(64, -0.1), r"discordant rate: .*got -0\.1"),
        (lambda: mcnemar_power(64, math.nan, 0.1), r"discordant rate: .*got nan"),
        (lambda: mcnemar_difference(0, 0.3), r"episodes: expected .* at least 1, got 0"),
        (lambda: mcnemar_difference_approx(-5, 0.3), r"episodes: .* at least 1, got -5"),
        (lambda: mcnemar_difference(64.0, 0.3), r"episodes: expected a whole number"),
        (lambda: mcnemar_power(64, 0.3, 0.4), r"difference: .*the discordant rate 0\.3"),
        (lambda: paired_t_difference(1, 0.1), r"episodes: .* at least 2 \(the paired t-test"),
        (lambda: paired_t_difference(0, 0.1), r"episodes: .* at least 2"),
        (lambda: paired_t_difference(72, 0.0), r"difference sd: expected a number above 0"),
        (lambda: paired_t_power(72, -1.0, 0.1), r"difference sd: .*got -1\.0"),
        (lambda: mcnemar_difference(64, 0.3, alpha=1.5), r"alpha: expected a level in \(0, 1\)"),
        (lambda: paired_t_difference(64, 0.1, power=0.01), r"power: expected a probability"),
    ],
)
def test_bad_input_is_a_value_error_that_says_what_is_wrong(call, message):
    with pytest.raises(ValueError, match=message):
        call()


# --- the data file ----------------------------------------------------------------------------


def test_the_shipped_inputs_are_read_strictly_and_fit_the_shipped_tasks():
    inputs = read_inputs()
    assert (inputs.alpha, inputs.power) == (0.05, 0.8)
    poacher, transport = inputs.tasks["poacher"], inputs.tasks["transport"]
    assert poacher.test == comparison_of(POACHER) == MCNEMAR
    assert transport.test == comparison_of(TRANSPORT) == PAIRED_T
    assert 0 < poacher.discordant_rate <= 1 and poacher.pairs >= 200
    assert 0 < transport.difference_sd < 1 and transport.pairs == 72
    for given in (poacher, transport):
        assert "benchmarks/" in given.source and "--seed 200000" in given.source  # its command
    assert "benchmarks/probe.py calibrate" in poacher.source  # the graded designers' pairs


def shipped_text() -> str:
    from importlib import resources

    return resources.files("gamellm.harness").joinpath("data/power.json").read_text()


def test_an_unknown_key_in_the_data_file_is_an_error_that_names_it(tmp_path):
    data = json.loads(shipped_text())
    data["tasks"]["poacher"]["discordant_rates"] = data["tasks"]["poacher"].pop("discordant_rate")
    path = tmp_path / "power.json"
    path.write_text(json.dumps(data, indent=2))
    with pytest.raises(InputError) as caught:
        read_inputs(path)
    text = str(caught.value)
    assert text.startswith(f"{path}: unknown key 'discordant_rates' in tasks.poacher")
    assert "did you mean 'discordant_rate'?" in text and "line " in text


@pytest.mark.parametrize(
    "change, message",
    [
        ({"discordant_rate": 0}, r"tasks\.poacher\.discordant_rate: .*greater than 0"),
        ({"discordant_rate": "0.3"}, r"tasks\.poacher\.discordant_rate: .*valid number"),
        ({"test": "paired-t"}, r"tasks\.poacher\.difference_sd: missing: the paired-t test needs"),
        ({"difference_sd": 0.1}, r"tasks\.poacher\.difference_sd: not an input of the mcnemar"),
        ({"pairs": 0}, r"tasks\.poacher\.pairs: .*greater than or equal to 1"),
        ({"planners": ["heuristic"]}, r"tasks\.poacher\.planners: expected at least 2 items"),
    ],
)
def test_a_wrong_value_in_the_data_file_names_its_key(change, message):
    data = json.loads(shipped_text())
    data["tasks"]["poacher"].update(change)
    with pytest.raises(InputError, match=message):
        parse_inputs(json.dumps(data), "power.json")


def test_a_task_with_no_input_or_another_test_has_no_detectable_difference():
    inputs = read_inputs()
    assert detectable_difference(POACHER, 64, inputs.model_copy(update={"tasks": {}})) is None
    swapped = {"poacher": inputs.tasks["transport"], "transport": inputs.tasks["poacher"]}
    assert detectable_difference(POACHER, 64, inputs.model_copy(update={"tasks": swapped})) is None


# --- in runs ----------------------------------------------------------------------------------


def test_the_figure_of_a_task_and_an_episode_count():
    psi = read_inputs().tasks["poacher"].discordant_rate
    found = detectable_difference(POACHER, 64)
    assert isinstance(found, DetectableDifference)
    data = found.model_dump(mode="json")
    assert data["test"] == "mcnemar" and data["episodes"] == 64
    assert (data["alpha"], data["power"]) == (0.05, 0.8)
    assert data["difference"] == pytest.approx(mcnemar_difference(64, psi), abs=1e-6)
    assert data["approximate_difference"] == pytest.approx(
        mcnemar_difference_approx(64, psi), abs=1e-6
    )
    assert data["input"]["discordant_rate"] == psi
    line = sentence(data, "success rate")
    assert line.startswith(
        f"These paired comparisons detect a difference of {100 * data['difference']:.1f} "
        "points in success rate at 80 % power (McNemar, 64 episodes, α = 0.05"
    )
    sd = read_inputs().tasks["transport"].difference_sd
    moved = detectable_difference(TRANSPORT, 72).model_dump(mode="json")
    assert moved["test"] == "paired-t" and moved["approximate_difference"] is None
    assert moved["difference"] == pytest.approx(paired_t_difference(72, sd), abs=1e-6)
    assert detectable_difference(TRANSPORT, 1).difference is None  # no t-test on one pair


@pytest.mark.slow
def test_a_run_of_two_planners_stores_the_figure_for_its_episodes(tmp_path):
    result = run_experiment(
        POACHER, ["random", "heuristic"], episodes=64, seed=200_000, out_dir=tmp_path
    )
    expected = detectable_difference(POACHER, 64).model_dump(mode="json")
    assert result.detectable_difference == expected
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved["detectable_difference"] == expected
    assert result.to_json(as_all=True)["detectable_difference"] == expected


def test_a_transport_run_stores_the_paired_t_figure():
    result = run_experiment(
        TRANSPORT, ["single", "heuristic"], options=TransportOptions(generated=3), seed=200_000
    )
    found = result.detectable_difference
    assert found is not None and found["test"] == "paired-t" and found["episodes"] == 3
    assert found["difference"] == pytest.approx(
        paired_t_difference(3, read_inputs().tasks["transport"].difference_sd), abs=1e-6
    )


def test_a_run_of_one_planner_has_none(tmp_path):
    result = run_experiment(POACHER, ["heuristic"], episodes=3, out_dir=tmp_path)
    assert result.detectable_difference is None
    assert json.loads((tmp_path / "summary.json").read_text())["detectable_difference"] is None


@pytest.mark.slow
def test_the_episodes_command_prints_the_line_and_writes_the_key(tmp_path, capfd):
    out = tmp_path / "run"
    done = run_cli(
        [
            *("poacher", "--planner", "all", "--model", "null:random", "--episodes", "3"),
            *("--samples", "2", "--json", "--out", str(out)),
        ],
        capfd,
        env={"GAMELLM_MODEL": None},
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads((out / "summary.json").read_text())
    found = summary["detectable_difference"]
    assert found == detectable_difference(POACHER, 3).model_dump(mode="json")
    assert found["test"] == "mcnemar" and found["episodes"] == 3
    assert found["difference"] is None  # 3 episodes detect nothing
    assert json.loads(done.stdout)["detectable_difference"] == found
    lines = done.stderr.splitlines()
    table = lines.index("Paired on the same seeds (A vs B)")
    footer = next(line for line in lines[table:] if line.startswith("These paired"))
    assert footer.startswith(
        "These paired comparisons detect no difference in success rate at 80 % power "
        "(McNemar, 3 episodes, α = 0.05"
    )
