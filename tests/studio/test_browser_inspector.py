"""The inspector's pictures in a real headless Chromium (issue 22): a tuning run's rounds drawn
on the road with Play, flagged rounds on both pages, a transport episode with its plot and
decision trace under its own row, reference rows labelled and counted alike in the list and
the run, and the summary chart with interval bars and the paper's marks.

With GAMELLM_STUDIO_SCREENSHOTS=DIR the guide's pictures are written there (docs/images).
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import pytest
from studio_helpers import SCENARIO, motion_reply, params_reply
from test_browser import (  # noqa: F401 - the browser fixture is used by name
    ADVANCE_CLOCK,
    FAKE_CLOCK,
    REAL_CLOCK,
    LiveStudio,
    browser,
    by_css,
    idle,
    one,
    open_page,
    severe_console_errors,
    wait_for,
)

from gamellm.cli import main
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.result import RETRY, Feedback
from gamellm.design.tuning.session import TuningSession
from gamellm.games.trajectory import load_scenario
from gamellm.harness import run_experiment
from gamellm.llm import make_client
from gamellm.tasks.poacher.task import TASK as POACHER
from gamellm.tasks.transport.task import TASK as TRANSPORT

# with the other browser tests, on one xdist worker
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("browser")]


@pytest.fixture
def studio(runs, models, browser):  # noqa: F811 - the imported fixture, by name
    live = LiveStudio(runs, models)
    yield live
    browser.get("about:blank")
    browser.get_log("browser")
    live.stop()


def picture(driver, element, tmp_path: Path, name: str, readme: str | None = None) -> Path:
    """A screenshot of one element (scrolled into view), kept for the guide when asked."""
    driver.execute_script("arguments[0].scrollIntoView({block: 'start'})", element)
    path = tmp_path / f"{name}.png"
    assert element.screenshot(str(path)), f"screenshot {name} failed"
    assert path.stat().st_size > 5_000
    target = os.environ.get("GAMELLM_STUDIO_SCREENSHOTS")
    if target and readme:
        Path(target).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(target) / readme)
    return path


def drawn(driver) -> str | None:
    """The round the inspector's road shows (None before the road is on the page)."""
    found = by_css(driver, "#inspect-road")
    return found[0].get_attribute("data-round") if found else None


def flagged_run(out: Path) -> None:
    """A two-round LLM tuning run whose rounds are flagged: round 1's parameters keep Green in
    the left lane its description sends right; round 2 repeats them after feedback."""
    scenario = load_scenario(SCENARIO)
    replies = [motion_reply("right"), params_reply("left")]
    replies += [motion_reply("right"), params_reply("left"), params_reply("left")]
    tuner = LLMTuner(make_client("scripted", replies=replies), scenario, "Green overtakes Red")
    session = TuningSession(
        scenario, tuner, out, goal="Green overtakes Red", rounds=4, feedback_mode="human"
    )
    session.play(session.propose())
    session.give_feedback(Feedback(RETRY, "Green must pass Red in the right lane"))
    session.play(session.propose())


def test_a_tuning_run_is_drawn_round_by_round_in_the_inspector(browser, studio, tmp_path):  # noqa: F811
    from selenium.webdriver.common.keys import Keys

    flagged_run(studio.runs / "flagged")
    open_page(browser, studio.url + "#/runs/flagged")
    road = lambda d: one(d, "#inspect-road")  # noqa: E731
    wait_for(browser, lambda d: drawn(d) == "2", "round 2 drawn")
    assert len(by_css(browser, "#inspect-road g.car")) == 2
    assert len(by_css(browser, "#inspect-road circle.path-dot")) == 100  # 2 cars x 50 knots
    assert "Round 2 of 2" in one(browser, "#inspect-round-title").text
    chips = by_css(browser, "#inspect-round-strip .round-chip")
    assert [c.get_attribute("data-round") for c in chips] == ["1", "2"]
    assert all("flagged" in c.get_attribute("class") for c in chips)
    kinds = [li.get_attribute("data-kind") for li in by_css(browser, "#inspect-flags li")]
    assert kinds == ["contradiction", "unchanged"]
    assert "stage 1 says Green drives in the right lane" in one(browser, "#inspect-flags").text
    assert "Rounds (2) · 2 flagged" in one(browser, "#run-body").text
    # Play runs the round on the page's clock (the test's: no sleep), and stops at its end
    browser.execute_script(FAKE_CLOCK)
    try:
        one(browser, "#inspect-play").click()
        assert one(browser, "#inspect-play").text == "Pause"
        assert browser.execute_script(ADVANCE_CLOCK, 500) == 1
        assert road(browser).get_attribute("data-t") == "0.500"
        assert browser.execute_script(ADVANCE_CLOCK, 10_000) == 1
        assert road(browser).get_attribute("data-t") == "4.900"
        assert one(browser, "#inspect-play").text == "Play"
    finally:
        browser.execute_script(REAL_CLOCK)
    green_end = float(
        one(browser, '#inspect-road g.car[data-player="Green"]').get_attribute("data-x")
    )
    # another round, from the strip and from the table
    chips[0].click()
    wait_for(browser, lambda d: drawn(d) == "1", "round 1 drawn")
    assert "Round 1 of 2" in one(browser, "#inspect-round-title").text
    assert [li.get_attribute("data-kind") for li in by_css(browser, "#inspect-flags li")] == [
        "contradiction"
    ]
    one(browser, '#tuning-history tr[data-round="2"]').click()
    wait_for(browser, lambda d: drawn(d) == "2", "round 2 again")
    assert "selected" in one(browser, '#tuning-history tr[data-round="2"]').get_attribute("class")
    assert green_end > 1.0
    one(browser, "#inspect-time").send_keys(Keys.END)  # the cars at the end of the round
    picture(browser, one(browser, "#run-detail"), tmp_path, "tuning", "studio-inspector-tuning.png")
    assert severe_console_errors(browser) == []


def test_the_tuning_page_shows_a_rounds_flags(browser, studio, models):  # noqa: F811
    models.queue([motion_reply("right"), params_reply("left")])
    open_page(browser, studio.url + "#/tune")
    one(browser, "#design").click()
    wait_for(browser, lambda d: one(d, "#road").get_attribute("data-round") == "1", "round 1")
    idle(browser)
    assert one(browser, "#round-flags").is_displayed()
    (flag,) = by_css(browser, "#round-flags li")
    assert flag.get_attribute("data-kind") == "contradiction"
    assert flag.get_attribute("data-player") == "Green" and "target_lane left" in flag.text
    assert "flagged" in one(browser, '#round-strip .round-chip[data-round="1"]').get_attribute(
        "class"
    )
    run = next(studio.runs.glob("tune-*"))
    assert json.loads((run / "round_01" / "flags.json").read_text())[0]["field"] == "target_lane"


@pytest.fixture(scope="module")
def transport_run(tmp_path_factory):
    """game-llm (null:random) on two test layouts with plots: the single agent runs beside it
    as the reference of EI, and its episodes are in the run too."""
    out = tmp_path_factory.mktemp("transport") / "table2"
    run_experiment(
        TRANSPORT,
        ["game-llm"],
        episodes=2,
        client=make_client("null:random"),
        model_spec="null:random",
        out_dir=out,
        max_decisions=4,
        plot=True,
        progress=False,
    )
    return out


def test_a_transport_episode_opens_under_its_row_with_plot_and_trace(
    browser,  # noqa: F811
    studio,
    transport_run,
    tmp_path,
):
    shutil.copytree(transport_run, studio.runs / "table2")
    open_page(browser, studio.url + "#/runs")
    wait_for(browser, lambda d: by_css(d, '#runs-table tr[data-path="table2"]'), "the list")
    listed = one(browser, '#runs-table tr[data-path="table2"] td.episode-count').text
    assert listed == "2/2 + 2 reference"
    one(browser, '#runs-table tr[data-path="table2"] a').click()
    wait_for(browser, lambda d: by_css(d, "#episodes-table tbody tr"), "the episodes")
    assert one(browser, "#episodes-title").text.startswith(f"Episodes ({listed})")
    rows = by_css(browser, "#episodes-table tbody tr")
    assert len(rows) == 4
    references = [r for r in rows if "reference" in r.get_attribute("class")]
    assert [r.get_attribute("data-planner") for r in references] == ["single", "single"]
    assert all(r.find_elements("css selector", ".badge.reference") for r in references)
    # the run's figures (one per episode) are attached to the rows, not stacked above them
    assert [i.get_attribute("alt") for i in by_css(browser, "img.run-plot")] == [
        "plots/transport_rate.png"
    ]
    stored = [json.loads(line) for line in (transport_run / "episodes.jsonl").open()]
    single = next(r for r in stored if (r["planner"], r["episode"]) == ("single", 0))
    references[0].click()
    wait_for(browser, lambda d: by_css(d, "#trace-table tbody tr"), "the trace")
    detail = one(browser, "#episode-detail-row")
    after = browser.execute_script("return arguments[0].nextElementSibling", references[0])
    assert after == detail  # right under its row
    assert len(by_css(browser, "#trace-table tbody tr")) == len(single["trace"]) > 0
    first = single["trace"][0]["joint"]["Alice"]
    assert first in one(browser, "#trace-table tbody tr").text
    image = one(browser, "#episode-detail img.episode-plot")
    wait_for(browser, lambda d: image.get_attribute("naturalWidth") not in ("0", None), "plot")
    assert "decides without a model" in one(browser, "#no-decisions").text
    # an LLM episode: its plot, its trace and its logged decisions, under its row
    llm_row = one(browser, '#episodes-table tr[data-planner="game-llm"][data-episode="0"]')
    llm_row.click()
    wait_for(browser, lambda d: by_css(d, "#decision-list .decision"), "the decisions")
    assert len(by_css(browser, "#episode-detail-row")) == 1
    after = browser.execute_script("return arguments[0].nextElementSibling", llm_row)
    assert after == one(browser, "#episode-detail-row")
    assert by_css(browser, "#trace-table tbody tr") and by_css(browser, "#heatmaps svg.heatmap")
    picture(browser, one(browser, "#episodes-scroll"), tmp_path, "episode", "studio-episode.png")
    llm_row.click()  # a second click closes it
    assert not by_css(browser, "#episode-detail-row")
    # the summary chart: TR per planner with its interval, the paper's mark for game-llm
    chart = one(browser, 'svg.summary-chart[data-figure="transport_rate"]')
    bars = chart.find_elements("css selector", "rect.summary-bar")
    assert [b.get_attribute("data-planner") for b in bars] == ["game-llm"]
    mark = chart.find_element("css selector", 'g.paper-mark[data-planner="game-llm"]')
    assert float(mark.get_attribute("data-value")) == 0.67
    assert "paper Table 2" in one(browser, "#summary-charts").text
    headers = [th.text for th in by_css(browser, "#summary-table th")]
    assert "transport rate (TR)" in headers and "95 % interval" in headers
    assert not {"ci95", "ei", "ei_ci95", "frames_mean"} & set(headers)
    assert not any("_" in text for text in headers)
    assert severe_console_errors(browser) == []


@pytest.fixture(scope="module")
def poacher_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("poacher") / "table1"
    run_experiment(
        POACHER,
        ["random", "heuristic", "direct-llm", "game-llm"],
        episodes=16,
        client=make_client("null:random"),
        model_spec="null:random",
        out_dir=out,
        progress=False,
    )
    return out


def test_the_summary_chart_has_interval_bars_and_the_papers_marks(
    browser,  # noqa: F811
    studio,
    poacher_table,
    tmp_path,
):
    shutil.copytree(poacher_table, studio.runs / "table1")
    open_page(browser, studio.url + "#/runs/table1")
    wait_for(browser, lambda d: by_css(d, "svg.summary-chart"), "the summary chart")
    summary = json.loads((poacher_table / "summary.json").read_text())["summaries"]
    chart = one(browser, 'svg.summary-chart[data-figure="success_rate"]')
    bars = chart.find_elements("css selector", "rect.summary-bar")
    assert [b.get_attribute("data-planner") for b in bars] == [s["planner"] for s in summary]
    for bar, row in zip(bars, summary, strict=True):
        assert float(bar.get_attribute("data-value")) == pytest.approx(row["success_rate"])
    intervals = chart.find_elements("css selector", "g.interval")
    assert [
        (float(g.get_attribute("data-lo")), float(g.get_attribute("data-hi"))) for g in intervals
    ] == [pytest.approx(tuple(s["ci95"])) for s in summary]
    marks = {
        m.get_attribute("data-planner"): float(m.get_attribute("data-value"))
        for m in chart.find_elements("css selector", "g.paper-mark")
    }
    assert marks == {"random": 0.14, "heuristic": 0.8125, "direct-llm": 0.687, "game-llm": 0.8594}
    headers = [th.text for th in by_css(browser, "#summary-table th")]
    assert headers[:2] == ["planner", "episodes"] and "success rate" in headers
    assert "95 % interval" in headers and "ci95" not in headers
    paired = [th.text for th in by_css(browser, "#paired-table th")]
    assert "McNemar p" in paired and "mcnemar_p" not in paired
    figure = one(browser, "#summary-charts")
    picture(browser, figure, tmp_path, "summary", "studio-summary.png")
    assert severe_console_errors(browser) == []


def test_a_cli_tuning_run_without_rounds_or_scene_still_opens(browser, studio):  # noqa: F811
    out = studio.runs / "cli"
    args = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    assert main([*args, "--out", str(out)]) == 1  # goal not met: exit 1
    stored = json.loads((out / "run.json").read_text())
    stored["arguments"]["scenario"] = "no-such-scenario"
    stored["scenario_source"] = "/elsewhere/no-such-scenario.yaml"
    (out / "run.json").write_text(json.dumps(stored))
    open_page(browser, studio.url + "#/runs/cli")
    wait_for(browser, lambda d: by_css(d, "#tuning-history tbody tr"), "the rounds' table")
    message = one(browser, "#run-body .message").text
    assert message.startswith("The rounds cannot be drawn here: scenario:")
    assert "/elsewhere" not in message and not one(browser, "#inspect-road").is_displayed()


def test_a_factored_design_is_drawn_part_by_part(browser, studio, tmp_path):  # noqa: F811
    out = studio.runs / "factored"
    run_experiment(
        POACHER,
        ["game-llm"],
        episodes=1,
        seed=200000,
        design=POACHER.default_design.replace(scores="factored"),
        client=make_client("null:random"),
        model_spec="null:random",
        out_dir=out,
        max_decisions=2,
    )
    first = json.loads((out / "decisions.jsonl").open().readline())
    open_page(browser, studio.url + "#/runs")
    wait_for(browser, lambda d: by_css(d, '#runs-table tr[data-path="factored"]'), "the list")
    one(browser, '#runs-table tr[data-path="factored"] a').click()
    wait_for(browser, lambda d: by_css(d, "#episodes-table tbody tr"), "the episodes")
    one(browser, '#episodes-table tr[data-planner="game-llm"]').click()
    wait_for(browser, lambda d: by_css(d, "#factored-parts svg.heatmap"), "the parts")
    # one map per agent on its own, one per interacting pair; no full-table heatmap
    captions = [c.text for c in by_css(browser, "#factored-parts figcaption")]
    agents = first["factored"]["players"]
    assert captions[: len(agents)] == [f"{a} on its own" for a in agents]
    assert captions[len(agents) :] == ["Responder with Drone"]
    assert not by_css(browser, "#heatmaps")
    assert severe_console_errors(browser) == []
