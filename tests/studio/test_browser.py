"""The studio in a real headless Chromium (Debian's chromium + chromium-driver, via Selenium),
driven as a person would: pick a scenario, design, watch the cars move, correct a value, give
feedback, accept; open a Stop-the-Poacher run and read a decision's heatmap.

Each test saves screenshots under its temporary folder; with GAMELLM_STUDIO_SCREENSHOTS=DIR the
studio guide's pictures are written there too (docs/images).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import threading
import time
from pathlib import Path

import pytest
import uvicorn
from studio_helpers import (
    SCENARIO,
    ScriptedModels,
    motion_reply,
    params_reply,
    round_replies,
    write_poacher_run,
)

from gamellm.studio import StudioConfig, create_app
from gamellm.studio.server import listen

# one Chromium and one served studio (module fixtures), on one xdist worker
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("browser")]

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1400,1500",
)
WAIT_S = 30
# The page's clock and animation frames under the test's control: performance.now() reads
# window.__clock, requestAnimationFrame queues its callback until ADVANCE_CLOCK runs it.
FAKE_CLOCK = """
window.__clock = 1000;
window.__frames = new Map();
window.__nextFrame = 1;
window.__realFrame = window.requestAnimationFrame;
window.__realCancel = window.cancelAnimationFrame;
performance.now = () => window.__clock;
window.requestAnimationFrame = (callback) => {
  const id = window.__nextFrame++;
  window.__frames.set(id, callback);
  return id;
};
window.cancelAnimationFrame = (id) => window.__frames.delete(id);
"""
# Move the clock on by arguments[0] ms and run the frames that were due; how many there were.
ADVANCE_CLOCK = """
window.__clock += arguments[0];
const due = [...window.__frames.values()];
window.__frames.clear();
for (const callback of due) callback(window.__clock);
return due.length;
"""
REAL_CLOCK = """
delete performance.now;
window.requestAnimationFrame = window.__realFrame;
window.cancelAnimationFrame = window.__realCancel;
"""


@pytest.fixture(scope="module")
def browser():
    webdriver = pytest.importorskip("selenium.webdriver")
    for path in (CHROMIUM, CHROMEDRIVER):
        assert Path(path).exists(), f"{path} is missing: apt-get install chromium chromium-driver"
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="studio-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (*FLAGS, f"--user-data-dir={profile}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(WAIT_S)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


class LiveStudio:
    """A real uvicorn server on a free loopback port, in a thread."""

    def __init__(self, runs: Path, models: ScriptedModels) -> None:
        self.runs = runs
        sock = listen("127.0.0.1", 0)
        self.url = f"http://127.0.0.1:{sock.getsockname()[1]}/"
        app = create_app(StudioConfig(runs=runs, model="scripted", client_factory=models))
        # a long poll still open when the test ends is cut after a second, not waited out
        config = uvicorn.Config(
            app, log_level="warning", access_log=False, lifespan="off", timeout_graceful_shutdown=1
        )
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [sock]})
        self.thread.start()
        deadline = time.monotonic() + WAIT_S
        while not self.server.started:
            assert time.monotonic() < deadline and self.thread.is_alive(), "server did not start"
            time.sleep(0.02)

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=WAIT_S)


@pytest.fixture
def studio(runs, models, browser):
    live = LiveStudio(runs, models)
    yield live
    browser.get("about:blank")  # leave the page (its long polls) before the server goes
    browser.get_log("browser")  # and start the next test with an empty console
    live.stop()


def shot(driver, tmp_path: Path, name: str, readme: str | None = None, height: int = 0) -> Path:
    """Save a screenshot of the window (made `height` tall first, if given)."""
    path = tmp_path / f"{name}.png"
    if height:
        driver.set_window_size(1400, height)
        driver.execute_script("window.scrollTo(0, 0)")
        time.sleep(0.2)
    assert driver.save_screenshot(str(path)), f"screenshot {name} failed"
    if height:
        driver.set_window_size(1400, 1500)
    assert path.stat().st_size > 10_000
    target = os.environ.get("GAMELLM_STUDIO_SCREENSHOTS")
    if target and readme:
        Path(target).mkdir(parents=True, exist_ok=True)
        shutil.copy(path, Path(target) / readme)
    return path


def wait_for(driver, condition, what: str, timeout: float = WAIT_S):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.05).until(
        lambda d: condition(d), message=f"timed out waiting for {what}"
    )


def by_css(driver, selector):
    from selenium.webdriver.common.by import By

    return driver.find_elements(By.CSS_SELECTOR, selector)


def one(driver, selector):
    found = by_css(driver, selector)
    assert found, f"nothing matches {selector}"
    return found[0]


def open_page(driver, url: str) -> None:
    driver.get(url)
    wait_for(driver, lambda d: one(d, "body").get_attribute("data-ready") == "true", "the page")


def severe_console_errors(driver) -> list[str]:
    """Script errors and failed loads, less the 422 answers a test provoked on purpose."""
    return [
        e["message"]
        for e in driver.get_log("browser")
        if e["level"] == "SEVERE" and "status of 422" not in e["message"]
    ]


def idle(driver) -> None:
    """Wait until the page's job has finished (its figures drawn, the status line ready)."""
    wait_for(driver, lambda d: one(d, "#progress").get_attribute("data-busy") == "false", "idle")


def car_x(driver, player: str) -> float:
    return float(one(driver, f'#road g.car[data-player="{player}"]').get_attribute("data-x"))


def test_tuning_page_as_a_person(browser, studio, models, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select

    # Green's heading weight has more digits than the table shows at a glance: an edit of
    # another cell must send it back exactly (one change recorded, not two)
    first = [motion_reply("left"), params_reply("left", w_heading=0.123456789)]
    models.queue([*first, *round_replies("right")])
    open_page(browser, studio.url + "#/tune")
    scenario = Select(one(browser, "#scenario-select"))
    scenario.select_by_value("tune_no_overtake")
    wait_for(browser, lambda d: "slow" in one(d, "#goal").get_attribute("value"), "the goal")
    scenario.select_by_value(SCENARIO)
    wait_for(browser, lambda d: "overtakes Red" in one(d, "#goal").get_attribute("value"), "goal")
    # before any round: the road and the cars at their start are drawn
    assert len(by_css(browser, "#road polyline.road-edge")) == 2
    assert len(by_css(browser, "#road g.car")) == 2
    Select(one(browser, "#tuner")).select_by_value("llm")
    # the models are the server's (--model scripted here, and the null models): a choice
    model = Select(one(browser, "#model"))
    assert [o.text for o in model.options] == ["scripted", "null:first", "null:random"]
    model.select_by_value("scripted")

    one(browser, "#design").click()
    wait_for(browser, lambda d: one(d, "#road").get_attribute("data-round") == "1", "round 1")
    idle(browser)
    assert "Round 1 is ready" in one(browser, "#progress").text
    assert "Green aims to drive in the left lane" in one(browser, "#description").text
    assert "converged" in one(browser, "#solve-status").text
    assert "Nobody overtakes" in one(browser, "#behaviour").text
    assert len(by_css(browser, "#check li.bad")) == 1 and len(by_css(browser, "#check li.ok")) == 2
    assert len(by_css(browser, "#road circle.path-dot")) == 100  # 2 cars x 50 knots
    assert len(by_css(browser, "#params [data-field]")) == 16
    assert float(one(browser, "body").get_attribute("data-draw-ms")) > 0

    # the time slider moves the cars; Home and End are the first and last knot
    slider = one(browser, "#time")
    slider.send_keys(Keys.HOME)
    start = {p: car_x(browser, p) for p in ("Red", "Green")}
    assert start == {"Red": 0.5, "Green": 0.0}
    ActionChains(browser).move_to_element(slider).click().perform()  # the middle of the slider
    middle = {p: car_x(browser, p) for p in ("Red", "Green")}
    assert 1.0 < float(one(browser, "#road").get_attribute("data-t")) < 4.0
    slider.send_keys(Keys.END)
    end = {p: car_x(browser, p) for p in ("Red", "Green")}
    assert start["Green"] < middle["Green"] < end["Green"] and start["Red"] < end["Red"]
    assert one(browser, "#time-label").text == "t = 4.90 s"
    # play from the start: time advances by itself, as fast as the clock. The page's clock and
    # animation frames are the test's here (FAKE_CLOCK): a real clock made this depend on how
    # long the sleep and the browser's round trips took on a busy machine.
    slider.send_keys(Keys.HOME)
    browser.execute_script(FAKE_CLOCK)
    try:
        one(browser, "#play").click()
        assert one(browser, "#play").text == "Pause"
        assert browser.execute_script(ADVANCE_CLOCK, 600) == 1  # 0.6 s later: one frame due
        assert one(browser, "#road").get_attribute("data-t") == "0.600"
        assert browser.execute_script(ADVANCE_CLOCK, 400) == 1
        assert one(browser, "#road").get_attribute("data-t") == "1.000"
        one(browser, "#play").click()  # paused: no frame is asked for, the time stands
        assert one(browser, "#play").text == "Play"
        assert browser.execute_script(ADVANCE_CLOCK, 1000) == 0
        assert one(browser, "#road").get_attribute("data-t") == "1.000"
        assert 0.0 < car_x(browser, "Green") < end["Green"]
        # played on past the end, it stops there by itself
        one(browser, "#play").click()
        assert browser.execute_script(ADVANCE_CLOCK, 10_000) == 1
        assert one(browser, "#road").get_attribute("data-t") == "4.900"
        assert one(browser, "#play").text == "Play"
        assert browser.execute_script(ADVANCE_CLOCK, 1000) == 0
    finally:
        browser.execute_script(REAL_CLOCK)
    shot(browser, tmp_path, "round1")

    # a person's correction: out of range first (shown at the cell), then a valid value
    cell = one(browser, '#params input[data-player="Green"][data-field="w_lane"]')
    cell.clear()
    cell.send_keys("5000")
    one(browser, "#resolve").click()
    wait_for(browser, lambda d: one(d, "#params-error").is_displayed(), "the edit error")
    assert (
        "Green.w_lane: Input should be less than or equal to 1000, got 5000"
        in one(browser, "#params-error").text
    )
    assert "invalid" in cell.find_element("xpath", "..").get_attribute("class")
    cell.clear()
    cell.send_keys("0.05")
    one(browser, "#resolve").click()
    wait_for(browser, lambda d: "Corrected by a person" in one(d, "#edit-note").text, "the edit")
    idle(browser)
    assert "Green.w_lane 1 → 0.05" in one(browser, "#edit-note").text

    feedback = one(browser, "#feedback-text")
    feedback.send_keys("Green should pass Red in the right lane")
    one(browser, "#send-feedback").click()
    wait_for(browser, lambda d: one(d, "#road").get_attribute("data-round") == "2", "round 2")
    idle(browser)
    assert "expectation met" in one(browser, "#round-title").text
    assert len(by_css(browser, '#evolution rect.bar[data-round="2"]')) > 0
    assert len(by_css(browser, '#evolution rect.bar[data-round="1"]')) > 0
    assert len(by_css(browser, "#round-strip .round-chip")) == 2
    slider.send_keys(Keys.END)
    green, red = car_x(browser, "Green"), car_x(browser, "Red")
    assert green > red  # Green has overtaken
    shot(browser, tmp_path, "round2", readme="studio-tuning.png")

    one(browser, "#accept").click()
    wait_for(browser, lambda d: "· met" in one(d, "#run-info").text, "the accepted run")
    run = next(studio.runs.glob("tune-tune_force_overtake-*"))
    history = json.loads((run / "history.json").read_text())
    assert [h["decision"] for h in history] == ["retry", "accept"]
    assert history[0]["edit"]["changes"] == [
        {"player": "Green", "field": "w_lane", "from": 1.0, "to": 0.05}
    ]
    assert history[0]["params"]["Green"]["w_heading"] == 0.123456789
    assert history[0]["feedback"] == "Green should pass Red in the right lane"
    assert severe_console_errors(browser) == []


def slowly(text: str, seconds: float):
    """A scripted reply that takes `seconds` to come, as a real model's would."""

    def reply(messages):
        time.sleep(seconds)
        return text

    return reply


def test_the_page_shows_progress_and_stays_usable_while_the_model_works(
    browser, studio, models, tmp_path
):
    models.queue([slowly(text, 1.5) for text in round_replies("right")])
    open_page(browser, studio.url + "#/tune")
    one(browser, "#design").click()
    wait_for(browser, lambda d: "stage 1 of 2" in one(d, "#progress").text, "stage 1")
    first = one(browser, "#progress").text
    assert first.startswith("Round 1 · stage 1 of 2: the model describes the motion")
    assert one(browser, "#design").get_attribute("disabled") is not None
    time.sleep(0.5)
    assert one(browser, "#progress").text != first  # the seconds count up
    # the page stays usable: the run list opens while the model works, and the tuner comes back
    one(browser, "#nav-runs").click()
    wait_for(browser, lambda d: by_css(d, '#runs-table tr[data-path^="tune-"]'), "the list")
    assert "running" in one(browser, '#runs-table tr[data-path^="tune-"]').text
    one(browser, "#nav-tune").click()
    wait_for(browser, lambda d: "stage 2 of 2" in one(d, "#progress").text, "stage 2")
    assert "tokens in 1 call" in one(browser, "#progress").text
    wait_for(browser, lambda d: one(d, "#road").get_attribute("data-round") == "1", "round 1")
    idle(browser)
    shot(browser, tmp_path, "after-slow-model")


def test_a_cli_run_opens_from_the_inspector_in_the_tuner(browser, studio, models):
    from gamellm.cli import main

    out = studio.runs / "cli-run"
    args = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    assert main([*args, "--out", str(out)]) == 1  # goal not met: exit 1
    open_page(browser, studio.url + "#/runs/cli-run")
    wait_for(browser, lambda d: by_css(d, "#tuning-history tbody tr"), "the rounds")
    assert len(by_css(browser, "#run-body svg.evolution rect.bar")) > 0
    one(browser, "#open-in-tuner").click()
    wait_for(browser, lambda d: one(d, "#road").get_attribute("data-round") == "1", "round 1")
    assert "exhausted" in one(browser, "#run-info").text
    assert one(browser, "#tuner").get_attribute("value") == "baseline"
    rounds = one(browser, "#rounds")
    rounds.clear()
    rounds.send_keys("3")
    one(browser, "#design").click()
    wait_for(browser, lambda d: one(d, "#road").get_attribute("data-round") == "2", "round 2")
    idle(browser)
    assert json.loads((out / "run.json").read_text())["rounds"] == 3
    assert len(json.loads((out / "history.json").read_text())) == 2


def test_a_ramp_is_drawn_and_a_missing_goal_is_named(browser, studio, tmp_path):
    from selenium.webdriver.support.ui import Select

    open_page(browser, studio.url + "#/tune")
    Select(one(browser, "#scenario-select")).select_by_value("b3")
    wait_for(browser, lambda d: len(by_css(d, "#road g.car")) == 3, "three cars")
    lower = one(browser, '#road polyline.road-edge[data-edge="lower"]').get_attribute("points")
    ys = {round(float(point.split(",")[1]), 1) for point in lower.split()}
    assert len(lower.split()) >= 4 and len(ys) >= 2  # the ramp's edge rises: a polyline
    Select(one(browser, "#tuner")).select_by_value("baseline")
    one(browser, "#goal").clear()
    one(browser, "#design").click()  # b3 has no goal text and none was written
    wait_for(browser, lambda d: one(d, "#goal-error").is_displayed(), "the goal error")
    assert one(browser, "#goal-error").text.startswith("goal: say what the cars should do")
    assert not any(studio.runs.iterdir())  # nothing was started
    one(browser, "#goal").send_keys("Blue merges in front of Green")
    one(browser, "#design").click()
    wait_for(browser, lambda d: one(d, "#road").get_attribute("data-round") == "1", "round 1")
    assert "expect: block" in one(browser, "#check").text  # no automatic check: you judge
    idle(browser)
    shot(browser, tmp_path, "b3")


def test_a_yaml_error_is_shown_at_its_line(browser, studio, tmp_path):
    open_page(browser, studio.url + "#/tune")
    one(browser, "#yaml-toggle").click()
    editor = one(browser, "#yaml-text")
    wait_for(browser, lambda d: "players:" in editor.get_attribute("value"), "the YAML text")
    text = editor.get_attribute("value").replace("x0: [0.0, 0.1, 0.0, 0.9]", "x0: [0.0, 0.1]")
    browser.execute_script("arguments[0].value = arguments[1];", editor, "")
    editor.send_keys(text)
    assert one(browser, "#scenario-select").get_attribute("value") == "__custom__"
    one(browser, "#yaml-check").click()
    wait_for(browser, lambda d: one(d, "#yaml-error").is_displayed(), "the YAML error")
    message = one(browser, "#yaml-error").text
    line = text.splitlines().index("    x0: [0.0, 0.1]") + 1
    expected = "players[1].x0: expected 4 numbers [px, py, heading, speed], got [0.0, 0.1]"
    assert message == f"{expected} (line {line}, column 5)"
    assert one(browser, "#yaml-lines .bad").text == str(line)
    shot(browser, tmp_path, "yaml-error")


@pytest.fixture(scope="module")
def poacher_run(tmp_path_factory):
    return write_poacher_run(tmp_path_factory.mktemp("poacher") / "table1")


def test_a_poacher_run_in_the_inspector_with_a_heatmap(browser, studio, poacher_run, tmp_path):
    shutil.copytree(poacher_run, studio.runs / "table1")
    open_page(browser, studio.url + "#/runs")
    wait_for(browser, lambda d: by_css(d, '#runs-table tr[data-path="table1"] a'), "the run list")
    row = one(browser, '#runs-table tr[data-path="table1"]')
    assert "poacher" in row.text and "heuristic, game-llm" in row.text and "null:random" in row.text
    one(browser, '#runs-table tr[data-path="table1"] a').click()
    wait_for(browser, lambda d: by_css(d, "#summary-table tbody tr"), "the summary table")
    summary = one(browser, "#summary-table").text
    assert "heuristic" in summary and "game-llm" in summary and "%" in summary
    assert by_css(browser, "#paired-table tbody tr")
    one(browser, '#episodes-table tr[data-planner="game-llm"][data-episode="0"]').click()
    wait_for(browser, lambda d: by_css(d, "#heatmaps svg.heatmap"), "the heatmap")
    cells = by_css(browser, "#heatmaps rect.cell")
    chosen = by_css(browser, "#heatmaps rect.cell.chosen")
    options = [len(ol.find_elements("css selector", "li")) for ol in by_css(browser, ".options ol")]
    assert len(cells) == options[0] * options[1] and len(chosen) == 1
    assert by_css(browser, "#heatmaps rect.chosen-mark")
    assert one(browser, "#scene-text").text.startswith("Tick 0.")
    assert '"scores"' in one(browser, "pre.answer").text
    assert "call(s)" in one(browser, "#decision-cost").text
    assert one(browser, "img.episode-plot").get_attribute("naturalWidth") != "0"
    # one entry per decision the run stored for this episode (null:random: several of them)
    decisions = by_css(browser, "#decision-list .decision")
    lines = (poacher_run / "decisions.jsonl").read_text().splitlines()
    stored = [d for d in map(json.loads, lines) if (d["planner"], d["episode"]) == ("game-llm", 0)]
    assert len(decisions) == len(stored) > 1
    decisions[1].click()
    wait_for(
        browser,
        lambda d: one(d, "#decision-detail").get_attribute("data-decision") == "1",
        "decision 1",
    )
    shot(browser, tmp_path, "inspector", readme="studio-inspector.png", height=1900)
    assert severe_console_errors(browser) == []


@pytest.mark.broken_run_folders  # a hand-written run folder carrying markup in its fields
def test_markup_from_a_model_or_a_file_is_shown_as_text(browser, studio, tmp_path):
    folder = studio.runs / "canary"
    folder.mkdir()
    payload = '<img src=x onerror="window.__pwned=1"><script>window.__pwned=2</script>'
    run = {
        "format": "gamellm.run/1",
        "kind": "episodes",
        "status": "done",
        "created": "2026",
        "arguments": {"task": payload, "planners": ["game-llm"], "episodes": 1},
    }
    (folder / "run.json").write_text(json.dumps(run))
    episode = {"planner": "game-llm", "episode": 0, "seed": 0, "outcome": payload, "decisions": 1}
    (folder / "episodes.jsonl").write_text(json.dumps(episode) + "\n")
    decision = {
        "planner": "game-llm",
        "episode": 0,
        "seed": 0,
        "decision": 0,
        "scene": payload,
        "objective": payload,
        "options": {"A": [payload, "b"], "B": ["c", "d"]},
        "chosen": {"A": payload, "B": "d"},
        "answers": [payload],
        "table": {"A": [[1, 2], [3, 4]], "B": [[1, 2], [3, 4]]},
        "llm": {"calls": 1},
    }
    (folder / "decisions.jsonl").write_text(json.dumps(decision) + "\n")
    open_page(browser, studio.url + "#/runs/canary")
    wait_for(browser, lambda d: by_css(d, "#episodes-table tbody tr"), "the episodes")
    one(browser, "#episodes-table tbody tr").click()
    wait_for(browser, lambda d: by_css(d, "#scene-text"), "the decision")
    time.sleep(0.3)
    assert browser.execute_script("return window.__pwned === undefined")
    assert one(browser, "#scene-text").text == payload
    assert one(browser, "pre.answer").text == payload
    assert not by_css(browser, "#run-detail img[src='x']")
    assert not by_css(browser, "#run-body script")
    assert len(by_css(browser, "#heatmaps rect.cell.chosen")) == 1
    # the hand-written folder breaks its formats: the page says so, above what it could read
    problems = one(browser, "#run-problems")
    assert "do not fit their formats" in problems.text
    assert any(li.text.startswith("run.json: ") for li in by_css(browser, "#run-problems li"))


def test_a_running_run_updates_as_episodes_finish(browser, studio, poacher_run):
    folder = studio.runs / "growing"
    folder.mkdir()
    stored = json.loads((poacher_run / "run.json").read_text())
    (folder / "run.json").write_text(json.dumps({**stored, "status": "running"}))
    lines = (poacher_run / "episodes.jsonl").read_text().splitlines()
    (folder / "episodes.jsonl").write_text(lines[0] + "\n")
    open_page(browser, studio.url + "#/runs/growing")
    wait_for(browser, lambda d: len(by_css(d, "#episodes-table tbody tr")) == 1, "one episode")
    assert "still being written" in one(browser, "#run-body").text
    (folder / "episodes.jsonl").write_text("\n".join(lines[:3]) + "\n")
    wait_for(browser, lambda d: len(by_css(d, "#episodes-table tbody tr")) == 3, "three", 15)
