"""The experiment harness: N episodes × planners on seeds seed..seed+N-1, for any task.

Episode `i` always uses seed `seed + i`, whatever the worker count or order. Episodes run in
this thread, in worker processes (planners without a model) or in threads sharing a model client
(LLM planners); tasks with a batched path run their cheap planners in chunks. Every finished
episode is appended to OUT/episodes.jsonl at once; a resume continues without duplicates and
refuses other arguments. The task's reference planner (e.g. transport's single agent, for EI)
runs beside the others when the task has one, and its records feed every summary.

Hooks for engines that run many runs at once (`gamellm sweep`): `executor` replaces the choice
of executor (e.g. Ray tasks), `on_record` hears of every record once it is stored. Each
episode's model calls are tagged with its planner and episode in the transcript.
"""

from __future__ import annotations

import contextlib
import functools
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.errors import GameLLMError, InputError
from gamellm.harness.episode import STOPS_THE_RUN, play_episode
from gamellm.harness.executors import ExecutorFactory, make_executor
from gamellm.harness.paired import compare_all
from gamellm.harness.power import for_pairs
from gamellm.harness.progress import ProgressBar
from gamellm.harness.records import CAPPED, ERROR, EpisodeJob, EpisodeRecord, Summary, error_record
from gamellm.harness.registry import get_task
from gamellm.harness.run_options import RunOptions
from gamellm.harness.store import EpisodesArguments, RunStore, RunSummary
from gamellm.harness.task import Task
from gamellm.llm import Usage
from gamellm.llm.transcript import tagged
from gamellm.planners import GAME_DESIGNERS, DesignOptions
from gamellm.runfolder import INTERRUPTED, json_safe

ClientFactory = Callable[[str], Any]


@dataclass(frozen=True)
class RunSpec:
    """What every episode of a run shares; picklable for worker processes (the task travels
    by reference to its class, so a task must be defined at module level)."""

    task: Task
    options: Any
    design: DesignOptions
    max_decisions: int | None = None
    plot_dir: str | None = None


@dataclass
class ExperimentResult:
    """Records per planner (by episode), one `Summary` per requested planner, the folder."""

    task: str
    records: dict[str, list[EpisodeRecord]]
    summaries: list[Summary]
    reference: list[EpisodeRecord] | None
    arguments: dict[str, Any]
    out_dir: Path | None
    resumed_episodes: int = 0
    elapsed_s: float = 0.0
    notes: list[str] = field(default_factory=list)
    paired: list[dict[str, Any]] = field(default_factory=list)
    #: the smallest difference the paired comparisons detect (`harness.power`); None without
    detectable_difference: dict[str, Any] | None = None

    def summary_json(self, planner: str) -> dict[str, Any]:
        """One planner's JSON summary."""
        return next(s.to_json() for s in self.summaries if s.planner == planner)

    def to_json(self, as_all: bool) -> dict[str, Any]:
        """The `--json` object: one planner's summary, or `{"planner": "all", ...}`."""
        if not as_all and len(self.summaries) == 1:
            return self.summaries[0].to_json()
        return {
            "planner": "all",
            "episodes": self.arguments["episodes"],
            "planners": [s.to_json() for s in self.summaries],
            "paired": self.paired,
            "detectable_difference": self.detectable_difference,
        }


def _run_job(spec: RunSpec, client: Any, job: EpisodeJob) -> list[EpisodeRecord]:
    """One episode, guarded: a model that never validated or a crash becomes outcome `error`."""
    started = time.perf_counter()
    task = spec.task
    try:
        with tagged(planner=job.planner, episode=job.episode):
            record = play_episode(
                task, spec.options, spec.design, job, client, spec.max_decisions, spec.plot_dir
            )
    except STOPS_THE_RUN:
        raise
    except GameLLMError as exc:
        record = error_record(job, f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # a bug: keep the run going but make it loud in the record
        record = error_record(job, f"unexpected {type(exc).__name__}: {exc}")
        record.traceback = traceback.format_exc(limit=5)
    record.elapsed_s = record.elapsed_s or time.perf_counter() - started
    return [record]


def _run_chunk(spec: RunSpec, client: Any, jobs: tuple[EpisodeJob, ...]) -> list[EpisodeRecord]:
    """A chunk of episodes through the task's batched path; one by one if that fails."""
    started = time.perf_counter()
    task = spec.task
    try:
        records = task.run_chunk(spec.options, list(jobs), spec.max_decisions)
    except STOPS_THE_RUN:
        raise
    except Exception:
        records = None
    if records is None:
        return [r for job in jobs for r in _run_job(spec, client, job)]
    share = (time.perf_counter() - started) / max(len(jobs), 1)
    for record in records:
        record.elapsed_s = record.elapsed_s or share
    return records


@contextlib.contextmanager
def _closed(results: Any) -> Any:
    """Close `results` (an executor's generator) when the block ends, however it ends."""
    try:
        yield results
    finally:
        close = getattr(results, "close", None)
        if callable(close):
            close()


def _chunks(jobs: list[EpisodeJob], workers: int) -> list[tuple[EpisodeJob, ...]]:
    """Several chunks per worker (progress, load balance), 16..256 episodes each."""
    size = max(16, min(256, -(-len(jobs) // (4 * workers))))
    return [tuple(jobs[i : i + size]) for i in range(0, len(jobs), size)]


def summarise(
    task: Task,
    planner: str,
    records: Sequence[EpisodeRecord],
    reference: Sequence[EpisodeRecord] | None,
) -> Summary:
    """One planner's `Summary`: the shared counts, the task's figures, and for planners that
    design tables the share of table cells tied with their table's best."""
    figures = task.summarise(planner, records, reference)
    cells = sum(r.cells or 0 for r in records)
    if cells:
        tied = sum(r.tied_cells or 0 for r in records)
        figures["tables"] = sum(r.tables or 0 for r in records)
        figures["tied_cell_fraction"] = tied / cells
    return Summary.laid_out(
        task.summary_order,
        figures,
        planner=planner,
        episodes=len(records),
        errors=sum(1 for r in records if r.outcome == ERROR),
        capped=sum(1 for r in records if r.outcome == CAPPED),
        llm=Usage.total(r.llm for r in records),
    )


def run_experiment(
    task: Task | str,
    planners: Sequence[str],
    *,
    episodes: int | None = None,
    seed: int = 0,
    options: Any = None,
    design: DesignOptions | None = None,
    client: Any = None,
    client_factory: ClientFactory | None = None,
    model_spec: str | None = None,
    workers: int = 1,
    out_dir: str | Path | None = None,
    resume: bool = False,
    progress: bool = False,
    max_decisions: int | None = None,
    plot: bool = False,
    executor: ExecutorFactory | None = None,
    on_record: Callable[[EpisodeRecord], None] | None = None,
) -> ExperimentResult:
    """Run every planner on the same seeds (the Python form of `gamellm <task>`).

    LLM planners use `client_factory(planner)` when given, else the shared `client`;
    `model_spec` is what the run records as its model (resolved, e.g. from $GAMELLM_MODEL).
    Without `out_dir` nothing is written and `resume` is an error. `executor(workers,
    uses_llm)` picks where items run (default: `make_executor`); `on_record(record)` is called
    once per new record, after it is stored. A record that comes back twice is stored once.
    `progress=True` draws the progress bar on stderr (off by default: a library stays quiet).
    """
    task = get_task(task) if isinstance(task, str) else task
    RunOptions(episodes=episodes, seed=seed, workers=workers, max_decisions=max_decisions)
    if out_dir is None and (resume or plot):
        name = "resume" if resume else "plot"
        raise InputError(f"{name}: needs out_dir, the run folder")
    design = design or task.default_design
    options = options if options is not None else task.default_options()
    count = task.episode_count(options, episodes)
    if count < 1:
        raise InputError(f"episodes: must be at least 1, got {count}")
    for name in planners:
        if name not in task.all_planners():
            known = ", ".join(task.all_planners())
            raise InputError(f"planners: unknown planner {name!r} (choose from {known})")
    uses_llm = [p for p in planners if p in task.llm_planners]
    if uses_llm and client is None and client_factory is None:
        raise InputError(f"planner {uses_llm[0]}: needs a language model client")
    model = model_spec or (getattr(client, "spec", None) if uses_llm else None)
    fingerprint = EpisodesArguments(
        task=task.name,
        planners=list(planners),
        episodes=count,
        seed=seed,
        model=model if uses_llm else None,
        max_decisions=max_decisions,
        design=design if uses_llm or GAME_DESIGNERS.intersection(planners) else None,
        options=json_safe(task.fingerprint(options)),
    )
    arguments = fingerprint.model_dump(mode="json")
    started = time.perf_counter()
    store = RunStore(out_dir) if out_dir is not None else None
    grows = ("episodes", *(f"options.{name}" for name in task.growing_options))
    previous = store.start(fingerprint, resume, grows) if store is not None else []
    plot_dir = str(store.plots_dir) if store is not None and plot else None
    spec = RunSpec(task, options, design, max_decisions, plot_dir)

    reference = task.reference_planner
    order = list(dict.fromkeys([*([reference] if reference else []), *planners]))
    done: dict[str, dict[int, EpisodeRecord]] = {p: {} for p in order}
    for record in previous:
        if record.planner in done and 0 <= record.episode < count:
            done[record.planner][record.episode] = record
    resumed = sum(len(v) for p, v in done.items() if p in planners)

    # a model that cannot be reached (or a spent --max-calls budget) stops the run: the
    # episodes stored so far stay, and --resume continues from them
    try:
        clients: dict[str, Any] = {}
        for planner in order:
            llm = planner in task.llm_planners
            if llm and planner not in clients:
                clients[planner] = client_factory(planner) if client_factory else client
            todo = [
                EpisodeJob(planner, i, seed + i) for i in range(count) if i not in done[planner]
            ]
            chunked = planner in task.batch_planners and plot_dir is None
            items: list[Any]
            if chunked:
                items = list(_chunks(todo, workers))
                fn: Callable[[Any], list[EpisodeRecord]] = functools.partial(_run_chunk, spec, None)
            else:
                items = list(todo)
                fn = functools.partial(_run_job, spec, clients.get(planner))
            pick = executor or make_executor
            runner = pick(min(workers, max(1, len(items))), llm)
            label = f"{task.name} {planner}" + (" (reference)" if planner not in planners else "")
            results = runner.map_unordered(fn, items)
            # an exception in this loop (Ctrl-C) closes the executor's generator at once, so its
            # pool cancels the items not started instead of running them at exit
            with (
                ProgressBar(label, count, done=count - len(todo), enabled=progress) as bar,
                _closed(results),
            ):
                for _, batch in results:
                    for record in batch:
                        if record.episode in done[planner]:
                            continue  # already stored (an item that came back twice)
                        if store is not None:
                            store.append(record)
                        done[planner][record.episode] = record
                        bar.advance(record.outcome)
                        if on_record is not None:
                            on_record(record)
    except GameLLMError as exc:  # a server down, a spent budget, a mistake found on the way
        if store is not None:
            store.update(status="stopped", message=str(exc))
        raise
    except BaseException as exc:  # Ctrl-C, SIGTERM (as the CLI raises it), or a bug
        if store is not None:
            store.update(status=INTERRUPTED, message=interruption(exc))
        raise

    records = {p: [done[p][i] for i in sorted(done[p])] for p in order}
    ref_records = records.get(reference) if reference else None
    summaries = [summarise(task, p, records[p], ref_records) for p in planners]
    paired = compare_all(task, records, planners)
    detectable = for_pairs(task, paired)
    result = ExperimentResult(
        task=task.name,
        records={p: records[p] for p in planners},
        summaries=summaries,
        reference=ref_records,
        arguments=arguments,
        out_dir=Path(out_dir) if out_dir is not None else None,
        resumed_episodes=resumed,
        elapsed_s=time.perf_counter() - started,
        paired=paired,
        detectable_difference=detectable,
    )
    if store is not None:
        store.write_summary(
            RunSummary.model_validate(
                {
                    "arguments": fingerprint,
                    "summaries": summaries,
                    "paired": paired,
                    "detectable_difference": detectable,
                    "reference": reference,
                }
            )
        )
        store.update(status="done", message=f"{count} episodes x {len(planners)} planner(s)")
        if plot:
            result.notes.extend(str(p) for p in task.plot_run(records, store.plots_dir))
    return result


def interruption(exc: BaseException) -> str:
    """run.json's message for a run that an exception ended: what ended it and how to go on."""
    if isinstance(exc, KeyboardInterrupt):
        what = str(exc) or "interrupted (Ctrl-C)"
    else:
        what = f"ended by {type(exc).__name__}: {exc}"
    return f"{what}; the finished episodes are kept and --resume continues"


def records_by_planner(records: Sequence[EpisodeRecord]) -> Mapping[str, list[EpisodeRecord]]:
    """Group records by planner, each list sorted by episode."""
    out: dict[str, list[EpisodeRecord]] = {}
    for record in sorted(records, key=lambda r: (r.planner, r.episode)):
        out.setdefault(record.planner, []).append(record)
    return out
