"""`gamellm sweep SWEEP.yaml`: a grid of runs — models × planners × design options × seeds on
the tasks, and the cost tuner over scenarios — on this machine or a Ray cluster, resumably.

    gamellm sweep SWEEP.yaml [--out DIR] [--resume] [--workers N] [--ray [ADDRESS]] [--json]
        [--dry-run]

Every cell is a normal run folder under OUT/cells/ (what `gamellm poacher|transport|tune`
writes); OUT/sweep.json holds the file as loaded and every cell's status; at the end one table
over all cells (intervals, paired comparisons) goes to stderr and OUT/table.txt, with
OUT/summary.json and the figures in OUT/plots/. Progress: one bar on stderr. `--json` prints one
object on stdout. `--ray` starts a local Ray runtime, `--ray ADDRESS` joins a cluster (extra
gamellm[ray]). Exit 0 when every cell finished, 1 when some did not (a model's budget spent, a
failed cell; run again with --resume), 2 for a bad file or flag.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from gamellm.argtypes import int_at_least
from gamellm.cli._output import emit_json, note
from gamellm.errors import InputError
from gamellm.harness.tables import Column, print_table
from gamellm.sweep import expand, load_sweep, plan_sweep, run_sweep
from gamellm.sweep.engine import Engine, LocalEngine
from gamellm.sweep.plan import plan_rows
from gamellm.sweep.results import render

DESCRIPTION = """\
A grid of runs - models x planners x design options x seeds on the tasks, and the cost tuner
over scenarios - on this machine or a Ray cluster, resumably.

Every cell is a normal run folder under OUT/cells/ (what gamellm poacher, transport or tune
writes); OUT/sweep.json holds the file as loaded and every cell's status; at the end one table
over all cells (intervals, paired comparisons) goes to stderr and OUT/table.txt, with
OUT/summary.json and the figures in OUT/plots/. --ray starts a local Ray runtime, --ray ADDRESS
joins a cluster (extra gamellm[ray]). Exit 0 when every cell finished, 1 when some did not (a
model's budget spent, a failed cell; run again with --resume), 2 for a bad file or flag. The
file format: gamellm schema sweep."""


def register(subparsers: Any) -> None:
    """Add the `sweep` sub-command."""
    parser = subparsers.add_parser(
        "sweep",
        help="run a grid of episodes and tuning runs (models x planners x options x seeds)",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "file", metavar="SWEEP.yaml", help="the sweep file (YAML or JSON; gamellm schema sweep)"
    )
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="sweep folder (default: runs/sweep-NAME-TIME)"
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the sweep in --out (the same cells; cells the file adds run too)",
    )
    parser.add_argument(
        "--workers",
        type=int_at_least(1, "workers"),
        default=None,
        metavar="N",
        help="parallel episodes on this machine (default 1); with --ray: the local runtime's CPUs",
    )
    parser.add_argument(
        "--ray",
        nargs="?",
        const="local",
        default=None,
        metavar="ADDRESS",
        help="run on Ray: a local runtime, or join the cluster at ADDRESS (extra gamellm[ray])",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument(
        "--dry-run",
        action="store_true",
        help="print the cells and the episodes and model calls expected, then exit",
    )
    parser.set_defaults(func=handle)


@contextlib.contextmanager
def _terminate_as_interrupt() -> Iterator[None]:
    """SIGTERM stops the sweep like Ctrl-C (runtimes shut down, folders stay resumable)."""

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    try:
        previous = signal.signal(signal.SIGTERM, stop)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _engine(args: argparse.Namespace) -> Engine:
    if args.ray is None:
        return LocalEngine(args.workers or 1)
    from gamellm.sweep.ray_engine import RayEngine, require_ray

    require_ray()
    return RayEngine(None if args.ray == "local" else args.ray, workers=args.workers)


def _dry_run(args: argparse.Namespace) -> int:
    spec = load_sweep(args.file)
    plan = plan_sweep(spec, expand(spec))
    columns = [
        Column("cell", "id", left=True),
        Column("kind", "kind", left=True),
        Column("model", "model", left=True),
        Column("episodes", "episodes", lambda v: str(v or "")),
        Column("model calls expected", "calls"),
    ]
    print_table(plan_rows(plan), columns, f"sweep {spec.name}: {len(plan.cells)} cell(s)")
    calls = ", ".join(f"{m} ~{n}" for m, n in plan.model_calls.items()) or "none"
    note(
        f"{len(plan.cells)} cell(s): {plan.episodes} episode(s) (reference planners included), "
        f"{plan.tuning_runs} tuning run(s); model calls expected: {calls}; left out: "
        f"{plan.not_applicable} planner(s) a task does not have, {plan.excluded} excluded"
    )
    for line in plan.notes:
        note(f"note: {line}")
    if args.json:
        emit_json(plan.to_json())
    return 0


def handle(args: argparse.Namespace) -> int:
    """Run (or plan) the sweep the file describes."""
    if args.dry_run:
        return _dry_run(args)
    if args.resume and args.out is None:
        raise InputError("--resume needs --out DIR (the sweep folder to continue)")
    spec = load_sweep(args.file)
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    out = Path(args.out) if args.out is not None else Path("runs") / f"sweep-{spec.name}-{stamp}"
    engine = _engine(args)

    def started(info: dict[str, Any]) -> None:
        if info.get("name") == "ray":
            note(
                f"ray: {info['address']}, {info['cpus']:g} CPU(s), started in "
                f"{info['startup_s']:.1f} s"
            )

    try:
        # stdout holds the one JSON object only: whatever a library prints during the run
        # (Ray reports a dead worker on stdout) goes to stderr
        with _terminate_as_interrupt(), contextlib.redirect_stdout(sys.stderr):
            result = run_sweep(
                spec, out, engine, resume=args.resume, progress=True, on_start=started
            )
    except KeyboardInterrupt:
        note(f"sweep stopped; continue it with: gamellm sweep {args.file} --out {out} --resume")
        raise
    print(render(result.results), file=sys.stderr)
    for cell in result.cells:
        if cell["status"] != "done":
            note(
                f"cell {cell['id']}: {cell['status']}"
                + (f" ({cell['message']})" if cell["message"] else "")
            )
    errors = result.results.errors()
    if errors:
        note(f"{errors} episode(s) ended in an error (counted under errors)")
    for path in result.plots:
        note(f"plot: {path}")
    note(
        f"sweep folder: {result.out} (sweep.json, summary.json, table.txt, cells/, plots/); "
        f"{result.status} in {result.elapsed_s:.1f} s"
    )
    if args.json:
        emit_json(result.to_json(spec.name))
    if result.status == "done":
        return 0
    return 2 if result.input_errors else 1
