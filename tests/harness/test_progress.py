"""The progress bar's plain lines (what a log or CI shows) and its thread safety."""

from __future__ import annotations

import io
import threading

from gamellm.harness.progress import ProgressBar, duration


class Clock:
    """Time that passes only when the test says so."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_a_log_gets_a_line_per_tenth_with_the_counter_and_the_time_left():
    stream, clock = io.StringIO(), Clock()
    with ProgressBar("sweep", 20, stream=stream, counter="model calls", clock=clock) as bar:
        for _ in range(20):
            clock.now += 6.0  # slower than the shortest interval between lines
            bar.advance("success", count=3)
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("sweep: 0/20 episodes, 0 model calls, ")
    assert len(lines) == 11  # the start, then one per tenth; close adds nothing once done
    assert lines[5].startswith("sweep: 10/20 episodes, 30 model calls, 60 s elapsed")
    assert "left" in lines[5] and lines[-1].startswith("sweep: 20/20 episodes, 60 model calls")
    assert "left" not in lines[-1] and lines[-1].endswith("(success)")


def test_a_log_gets_at_most_one_line_every_few_seconds_and_the_last_one():
    stream, clock = io.StringIO(), Clock()
    with ProgressBar("poacher", 1000, stream=stream, clock=clock) as bar:
        for i in range(1000):
            clock.now = (i + 1) / 100  # 1000 episodes in 10 s: a tenth every second
            bar.advance("secured")
    lines = stream.getvalue().splitlines()
    assert [line.split(",")[0] for line in lines] == [
        "poacher: 0/1000 episodes",
        "poacher: 500/1000 episodes",  # the first tenth boundary 5 s after the start
        "poacher: 1000/1000 episodes",  # 10 s: 5 s later, and the end
    ]


def test_an_interrupted_run_says_where_it_stopped_when_closed():
    stream = io.StringIO()
    bar = ProgressBar("poacher", 10, done=4, stream=stream)
    bar.advance("poached")
    bar.close()
    bar.close()
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("poacher: 4/10 episodes")
    assert lines[-1].startswith("poacher: 5/10 episodes") and len(lines) == 2


def test_the_python_api_prints_no_progress_unless_asked(capfd):
    from gamellm.harness import run_experiment

    run_experiment("poacher", ["random"], episodes=3)
    assert capfd.readouterr().err == ""
    run_experiment("poacher", ["random"], episodes=3, progress=True)
    assert "poacher random: 3/3 episodes" in capfd.readouterr().err


def test_threads_advancing_together_lose_no_count():
    bar = ProgressBar("sweep", 8000, enabled=False, counter="model calls")

    def work() -> None:
        for _ in range(1000):
            bar.advance(count=2)

    threads = [threading.Thread(target=work) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert (bar.done, bar.count) == (8000, 16000)


def test_durations_read_as_people_say_them():
    assert [duration(s) for s in (5, 119.6, 600, 7300)] == ["5 s", "2 min", "10 min", "2.0 h"]


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_terminal_gets_the_rich_bar_with_the_counter():
    stream = _Terminal()
    with ProgressBar("sweep", 4, stream=stream, counter="model calls") as bar:
        for _ in range(4):
            bar.advance("done", count=2)
    text = stream.getvalue()
    assert "sweep" in text and "4/4" in text and "8 model calls" in text
