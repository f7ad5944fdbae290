"""Run folders with any name open from the page (issue 22): `%`, `#`, `?`, `&`, spaces and
non-ASCII letters in links and routes, in the inspector and in the tuner, with no script error.
A run named `rate 50%` used to throw `URIError: URI malformed` in main.js."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from studio_helpers import SCENARIO
from test_browser import (  # noqa: F401 - the browser fixture is used by name
    LiveStudio,
    browser,
    by_css,
    one,
    open_page,
    severe_console_errors,
    wait_for,
)

from gamellm.cli import main

# with the other browser tests, on one xdist worker
# the run folders here are minimal hand-written ones (a name to show, not a full record)
pytestmark = [
    pytest.mark.slow,
    pytest.mark.xdist_group("browser"),
    pytest.mark.broken_run_folders,
]

NAMES = [
    "rate 50%",
    "50%25",  # decoded twice this would read "50%"
    "a#b?c=d&e",
    "Straße ünïcode 日本",
    "group 100%/run #1 ?",
]
RUN = {
    "format": "gamellm.run/1",
    "kind": "episodes",
    "status": "done",
    "created": "2026-01-01T00:00:00Z",
    "arguments": {"task": "poacher", "planners": ["p"], "episodes": 1},
}


@pytest.fixture
def studio(runs, models, browser):  # noqa: F811 - the imported fixture, by name
    live = LiveStudio(runs, models)
    yield live
    browser.get("about:blank")
    browser.get_log("browser")
    live.stop()


def write_run(folder: Path) -> None:
    folder.mkdir(parents=True)
    (folder / "run.json").write_text(json.dumps(RUN))
    episode = {"planner": "p", "episode": 0, "seed": 0, "outcome": "won", "decisions": 1}
    (folder / "episodes.jsonl").write_text(json.dumps(episode) + "\n")


def row_link(driver, name: str):
    for row in by_css(driver, "#runs-table tbody tr"):
        if row.get_attribute("data-path") == name:
            return row.find_element("css selector", "a")
    return None


def test_runs_with_any_name_open_from_the_list_and_by_address(browser, studio):  # noqa: F811
    for name in NAMES:
        write_run(studio.runs / name)
    open_page(browser, studio.url + "#/runs")
    for name in NAMES:
        browser.get(studio.url + "#/runs")
        wait_for(browser, lambda d, n=name: row_link(d, n) is not None, f"the row of {name}")
        row_link(browser, name).click()
        wait_for(browser, lambda d, n=name: one(d, "#run-title").text == n, f"run {name}")
        wait_for(browser, lambda d: by_css(d, "#episodes-table tbody tr"), "its episodes")
        assert one(browser, "#run-meta").text.startswith("poacher: p")
        # the address names the run and opens it again as it is (a reload, a bookmark)
        address = browser.current_url
        browser.get("about:blank")
        open_page(browser, address)
        wait_for(browser, lambda d, n=name: one(d, "#run-title").text == n, f"{name} again")
        assert not by_css(browser, "#run-body .message")
    assert severe_console_errors(browser) == []


def test_a_hand_typed_address_that_does_not_decode_is_not_a_crash(browser, studio):  # noqa: F811
    write_run(studio.runs / "rate%")
    for fragment, title in (("#/runs/rate%", "rate%"), ("#/runs/rate%25", "rate%")):
        open_page(browser, studio.url + fragment)
        wait_for(browser, lambda d, t=title: one(d, "#run-title").text == t, fragment)
    open_page(browser, studio.url + "#/runs/%E0%A4%A")  # a torn UTF-8 escape: taken as typed
    wait_for(browser, lambda d: by_css(d, "#run-body .message"), "the not-found message")
    assert "not found" in one(browser, "#run-body .message").text
    errors = [e for e in severe_console_errors(browser) if "status of 404" not in e]
    assert errors == []  # no URIError, nothing thrown


def test_a_tuning_run_with_an_odd_name_opens_in_the_tuner(browser, studio):  # noqa: F811
    name = "tune 50% #1 ?ü"
    args = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    assert main([*args, "--out", str(studio.runs / name)]) == 1  # goal not met: exit 1
    open_page(browser, studio.url + "#/runs")
    wait_for(browser, lambda d: row_link(d, name) is not None, "the tuning run's row")
    row_link(browser, name).click()
    wait_for(browser, lambda d: by_css(d, "#open-in-tuner"), "the tuning run")
    one(browser, "#open-in-tuner").click()
    wait_for(browser, lambda d: one(d, "#road").get_attribute("data-round") == "1", "round 1")
    assert f"run {name} ·" in one(browser, "#run-info").text
    assert "#/tune/" in browser.current_url and " " not in browser.current_url
    assert severe_console_errors(browser) == []
