"""The cost tuner's suite benchmark: every row of the held-out drive-suite, paired; JSON lines.

Each row is one `gamellm tune --suite drive-suite:heldout ... --json` run in its own folder:
the baseline tuner, the graded reference tuner at k = 0 ... 4 corrupted fields, the null models
through the LLM tuner and, with --local, the embedded model (a pipeline check, not judgement).
A row's line carries its success with the Wilson interval, rounds to success, stage-1 accuracy,
stage-2 consistency, stage 2 alone, calls, tokens and wall time per scenario; then one line per
pair against the baseline (`gamellm tune --compare`, McNemar on the same scenarios) and the
detectable difference at 80 % power for the suite's size.

    .venv/bin/python benchmarks/tuning_suite.py [--suite drive-suite:heldout] [--rounds 8]
        [--local] [--local-rounds 1] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

KEYS = (
    "scenarios",
    "rounds",
    "success_rate",
    "rounds_to_success",
    "stage1_accuracy",
    "stage2_consistency",
    "stage2_alone_success",
    "calls_per_scenario",
    "tokens_per_scenario",
    "wall_s_per_scenario",
    "solver_failures",
    "reference",
    "note",
)


def emit(obj: dict) -> None:
    print(json.dumps(obj), flush=True)


def gamellm(*argv: str) -> dict:
    done = subprocess.run(
        [sys.executable, "-m", "gamellm", *argv], capture_output=True, text=True, check=False
    )
    if done.returncode not in (0, 1):
        raise SystemExit(f"gamellm {' '.join(argv)} failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout)


def rows(args: argparse.Namespace) -> list[tuple[str, list[str]]]:
    out = [("baseline", ["--tuner", "baseline"])]
    out += [(f"graded k={k}", ["--tuner", "graded", "--corrupt", str(k)]) for k in range(5)]
    out += [(spec, ["--tuner", "llm", "--model", spec]) for spec in ("null:first", "null:random")]
    if args.local:
        out.append(
            ("local", ["--tuner", "llm", "--model", "local", "--rounds", str(args.local_rounds)])
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", default="drive-suite:heldout")
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--local", action="store_true", help="add the embedded model's row")
    ap.add_argument("--local-rounds", type=int, default=1)
    ap.add_argument("--out", default=None, help="keep the run folders here (default: a temp dir)")
    args = ap.parse_args()
    root = Path(args.out or tempfile.mkdtemp(prefix="tuning-suite-"))
    folders: dict[str, Path] = {}
    for label, extra in rows(args):
        folder = root / label.replace(" ", "_").replace("=", "").replace(":", "_")
        argv = ["tune", "--suite", args.suite, "--rounds", str(args.rounds), *extra]
        argv += ["--out", str(folder), "--resume", "--json"]
        summary = gamellm(*argv)
        folders[label] = folder
        emit({"row": label, "suite": args.suite, **{k: summary.get(k) for k in KEYS}})
    for label, folder in folders.items():
        if label == "baseline":
            continue
        paired = gamellm("tune", "--compare", str(folders["baseline"]), str(folder), "--json")
        emit({"pair": ["baseline", label], **paired})


if __name__ == "__main__":
    main()
