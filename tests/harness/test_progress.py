"""The progress bar's plain lines (what a log or CI shows) and its thread safety."""

from __future__ import annotations

import io
import threading

from gamellm.harness.progress import ProgressBar, duration


def test_a_log_gets_a_line_per_tenth_with_the_counter_and_the_time_left():
    stream = io.StringIO()
    with ProgressBar("sweep", 20, stream=stream, counter="model calls") as bar:
        for _ in range(20):
            bar.advance("success", count=3)
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("sweep: 0/20 episodes, 0 model calls, ")
    assert len(lines) == 11  # the start, then one per tenth; close adds nothing once done
    assert lines[5].startswith("sweep: 10/20 episodes, 30 model calls, ")
    assert "left" in lines[5] and lines[-1].startswith("sweep: 20/20 episodes, 60 model calls")
    assert "left" not in lines[-1] and lines[-1].endswith("(success)")


def test_an_interrupted_run_says_where_it_stopped_when_closed():
    stream = io.StringIO()
    bar = ProgressBar("poacher", 10, done=4, stream=stream)
    bar.advance("poached")
    bar.close()
    bar.close()
    lines = stream.getvalue().splitlines()
    assert lines[-1].startswith("poacher: 5/10 episodes") and len(lines) == 3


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
