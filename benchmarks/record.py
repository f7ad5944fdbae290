"""Run a benchmark and keep what it printed, stamped, for the documentation's benchmarks page.

  python benchmarks/record.py NAME -- COMMAND [ARGS...]

runs COMMAND (e.g. `.venv/bin/python benchmarks/planning.py speed`), passes its output through,
and writes benchmarks/results/NAME.jsonl: a first line {"stamp": {date, commit, dirty, cpu,
cores, load_before, load_after, seconds, command}} and then every line of its stdout that is a
JSON object. The docs render these files (`gamellm-benchmarks NAME`), so the figures on the site
are the ones a benchmark printed, never copied by hand. A command that fails writes nothing.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def _git(*args: str) -> str:
    done = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=False)
    return done.stdout.strip()


def _cpu() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def _load() -> float:
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:
        return -1.0


def _shown(arg: str) -> str:
    """An argument as the stamp shows it: paths outside the repository (a peer's venv, say)
    name no machine, so they are written as OUTSIDE."""
    path = Path(arg)
    if path.is_absolute() and not path.resolve().is_relative_to(ROOT):
        return "OUTSIDE"
    return arg


def main(argv: list[str]) -> int:
    if len(argv) < 3 or argv[1] != "--":
        print(__doc__, file=sys.stderr)
        return 2
    name, command = argv[0], argv[2:]
    stamp = {
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": _git("rev-parse", "--short", "HEAD"),
        "dirty": bool(_git("status", "--porcelain", "--untracked-files=no")),
        "cpu": _cpu(),
        "cores": os.cpu_count(),
        "load_before": _load(),
        "command": shlex.join(_shown(arg) for arg in command),
    }
    started = time.perf_counter()
    lines: list[dict[str, object]] = []
    with subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, text=True) as process:
        assert process.stdout is not None
        for text in process.stdout:
            sys.stdout.write(text)
            try:
                value = json.loads(text)
            except json.JSONDecodeError:
                continue
            if isinstance(value, dict):
                lines.append(value)
    if process.returncode != 0:
        print(
            f"record: {stamp['command']} exited {process.returncode}; nothing written",
            file=sys.stderr,
        )
        return process.returncode
    stamp.update(load_after=_load(), seconds=round(time.perf_counter() - started, 1))
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"{name}.jsonl"
    with path.open("w", encoding="utf-8") as out:
        out.write(json.dumps({"stamp": stamp}) + "\n")
        for line in lines:
            out.write(json.dumps(line) + "\n")
    print(f"record: {len(lines)} lines -> {path.relative_to(ROOT)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
