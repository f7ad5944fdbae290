"""Benchmark of the studio: Design to the drawn round, and the page's weight; JSON lines.

A studio server (uvicorn, in this process) runs with the scripted model (answers at once), so
what is timed is the studio itself: the request, the job thread, the solve, the round's files,
the long poll, the trajectory request and the SVG drawing. In headless Chromium (Debian's,
through Selenium) the page clicks Design, then "Send and design next" for each later round,
and reports the milliseconds from the click to the round on screen (after the next frame);
the solver's own time (`solve_ms`) is subtracted for the overhead (goal: ≤ 300 ms over the
solve). Round 1 includes starting the run. Without a browser (`--no-browser`, or none
installed) the same steps go through the API and the line says `"drawn": false`.

Page weight: the bytes of the shipped JS and CSS (goal: ≤ 300 KB) and, in the browser, every
resource the page loaded (all from the studio itself).

    .venv/bin/python benchmarks/studio.py [--rounds 4] [--no-browser]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import uvicorn

from gamellm.llm import make_client
from gamellm.studio import StudioConfig, create_app
from gamellm.studio.app import static_dir, warm_up
from gamellm.studio.server import listen

SCENARIO = "tune_force_overtake"
OVERHEAD_GOAL_MS = 300.0
WEIGHT_GOAL_KB = 300.0
CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"


def emit(obj: dict[str, Any]) -> None:
    print(json.dumps(obj), flush=True)


def replies(rounds: int) -> list[str]:
    """Stage 1 and 2 answers for `rounds` rounds (Green's weights change every round)."""
    out = []
    for k in range(rounds):
        lane = "right" if k % 2 else "left"
        car = {
            "speed": 0.6,
            "lane": "left",
            "lane_keeping": "very reluctant",
            "speed_keeping": "must hold",
            "heading": "mostly",
        }
        out.append(json.dumps({"Red": car, "Green": {**car, "speed": 0.9, "lane": lane}}))
        red = {
            "target_speed": 0.6,
            "target_lane": "left",
            "w_speed": 1.0,
            "w_lane": 1.0,
            "w_heading": 0.5,
        }
        green = {**red, "target_speed": 0.9, "target_lane": lane, "w_lane": 0.5 ** (k + 1)}
        out.append(json.dumps({"Red": red, "Green": green}))
    return out


class Server:
    """The studio on a free loopback port, served by uvicorn in a thread."""

    def __init__(self, runs: Path, rounds: int) -> None:
        def factory(spec: str | None, run_dir: Path) -> Any:
            transcript = str(run_dir / "transcript.jsonl")
            return make_client("scripted", replies=replies(rounds), transcript_path=transcript)

        config = StudioConfig(runs=runs, model="scripted", client_factory=factory)
        sock = listen("127.0.0.1", 0)
        self.url = f"http://127.0.0.1:{sock.getsockname()[1]}/"
        warm_up()
        uv = uvicorn.Config(create_app(config), log_level="warning", access_log=False)
        self.server = uvicorn.Server(uv)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [sock]})
        self.thread.start()
        while not self.server.started:
            time.sleep(0.01)

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=30)


def solve_ms(runs: Path, number: int) -> float:
    (run,) = runs.glob("tune-*")
    history = json.loads((run / "history.json").read_text())
    return float(history[number - 1]["solve"]["solve_ms"])


def browser_rounds(url: str, runs: Path, rounds: int) -> tuple[list[dict[str, Any]], Any]:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1400,1200",
        f"--user-data-dir={tempfile.mkdtemp(prefix='studio-bench-')}",
    ):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    wait = WebDriverWait(driver, 60, poll_frequency=0.01)
    body = lambda: driver.find_element(By.TAG_NAME, "body")  # noqa: E731
    out = []
    try:
        driver.get(url + "#/tune")
        wait.until(lambda d: body().get_attribute("data-ready") == "true")
        for number in range(1, rounds + 1):
            if number == 1:
                driver.find_element(By.ID, "design").click()
            else:
                driver.find_element(By.ID, "feedback-text").send_keys(f"try again ({number})")
                driver.find_element(By.ID, "send-feedback").click()
            wait.until(lambda d, n=number: body().get_attribute("data-drawn-round") == str(n))
            drawn = float(body().get_attribute("data-draw-ms"))
            wait.until(
                lambda d: d.find_element(By.ID, "progress").get_attribute("data-busy") == "false"
            )
            out.append({"drawn_ms": drawn, "solve_ms": solve_ms(runs, number)})
        resources = driver.execute_script(
            "return performance.getEntriesByType('resource').map(r => "
            "({name: r.name, size: r.encodedBodySize, type: r.initiatorType}))"
        )
        return out, resources
    finally:
        driver.quit()


def follow(client: Any, view: dict[str, Any]) -> dict[str, Any]:
    """The session's next view (long poll)."""
    params = {"since": view["version"], "wait": 10}
    answer: dict[str, Any] = client.get(f"/api/tuning/{view['id']}", params=params).json()
    return answer


def api_rounds(url: str, runs: Path, rounds: int) -> list[dict[str, Any]]:
    import httpx2

    out = []
    with httpx2.Client(base_url=url, timeout=60) as client:
        view: dict[str, Any] = {}
        for number in range(1, rounds + 1):
            started = time.perf_counter()
            if number == 1:
                view = client.post("/api/tuning", json={"scenario": SCENARIO}).json()
                view = client.post(f"/api/tuning/{view['id']}/design", json={}).json()
            else:
                body = {"decision": "retry", "text": f"try again ({number})"}
                view = client.post(f"/api/tuning/{view['id']}/feedback", json=body).json()
            while len(view["records"]) < number:  # the round is published
                view = follow(client, view)
            client.get(f"/api/tuning/{view['id']}/rounds/{number}").json()
            ready = (time.perf_counter() - started) * 1000
            while view["busy"]:  # its figures are drawn
                view = follow(client, view)
            out.append({"drawn_ms": ready, "solve_ms": solve_ms(runs, number)})
    return out


def page_weight(resources: list[dict[str, Any]] | None, url: str) -> dict[str, Any]:
    static = static_dir()
    js = sum(p.stat().st_size for p in (static / "js").glob("*.js"))
    css = sum(p.stat().st_size for p in static.glob("*.css"))
    html = sum(p.stat().st_size for p in static.glob("*.html"))
    line: dict[str, Any] = {
        "benchmark": "studio_page_weight",
        "js_bytes": js,
        "css_bytes": css,
        "html_bytes": html,
        "js_css_kb": round((js + css) / 1024, 1),
        "goal_kb": WEIGHT_GOAL_KB,
        "met": (js + css) / 1024 <= WEIGHT_GOAL_KB,
    }
    if resources is not None:
        static_loads = [r for r in resources if "/static/" in r["name"]]
        line["loaded_static_files"] = len(static_loads)
        line["loaded_static_kb"] = round(sum(r["size"] for r in static_loads) / 1024, 1)
        line["loaded_from_elsewhere"] = [
            r["name"] for r in resources if not r["name"].startswith(url)
        ]
    return line


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--no-browser", action="store_true")
    args = parser.parse_args(argv)
    browser = not args.no_browser and Path(CHROMIUM).exists() and Path(CHROMEDRIVER).exists()
    with tempfile.TemporaryDirectory(prefix="studio-bench-") as tmp:
        runs = Path(tmp)
        server = Server(runs, args.rounds)
        try:
            if browser:
                rows, resources = browser_rounds(server.url, runs, args.rounds)
            else:
                rows, resources = api_rounds(server.url, runs, args.rounds), None
        finally:
            server.stop()
    for number, row in enumerate(rows, start=1):
        overhead = row["drawn_ms"] - row["solve_ms"]
        emit(
            {
                "benchmark": "studio_design_to_drawn",
                "round": number,
                "drawn": browser,
                "design_to_drawn_ms": round(row["drawn_ms"], 1),
                "solve_ms": round(row["solve_ms"], 1),
                "overhead_ms": round(overhead, 1),
                "goal_overhead_ms": OVERHEAD_GOAL_MS,
                "met": overhead <= OVERHEAD_GOAL_MS,
                "note": "includes starting the run" if number == 1 else "after feedback",
            }
        )
    overheads = [r["drawn_ms"] - r["solve_ms"] for r in rows]
    emit(
        {
            "benchmark": "studio_design_to_drawn_summary",
            "rounds": len(rows),
            "drawn": browser,
            "overhead_ms_median": round(statistics.median(overheads), 1),
            "overhead_ms_max": round(max(overheads), 1),
            "met": max(overheads) <= OVERHEAD_GOAL_MS,
        }
    )
    emit(page_weight(resources, server.url))
    return 0


if __name__ == "__main__":
    sys.exit(main())
