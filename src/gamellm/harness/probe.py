"""The probe: how good a model is as a game designer, from a decision bank, in minutes.

At each bank state the planners' own path runs once: game-llm designs the payoff table and
solves it, direct-llm names a joint action (or, in place of a model, the graded designer
`game-noisy` builds its table from the state's reference values). The same prompt adapter,
shuffled options, seeded tie-breaks, cache, usage and solver as in episodes; no episode is
played. Each answer is scored against the state's reference values (`probe_scores`), and the
run reports per figure the mean over decisions with a 95 % bootstrap interval.

A run folder keeps run.json (kind "probe"), every decision as in an episodes run
(decisions.jsonl: `planner`, `episode` = the bank state, `seed`), one scored line per state
(answers.jsonl) and summary.json; `--resume` continues it under the same model and bank.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import ConfigDict, Field, field_serializer

from gamellm.errors import GameLLMError, InputError
from gamellm.harness.bank import BankFile, ProbeState, prepare
from gamellm.harness.episode import STOPS_THE_RUN
from gamellm.harness.probe_scores import (
    DirectScore,
    Estimate,
    GameScore,
    designed_team,
    estimate,
    score_choice,
    score_table,
)
from gamellm.harness.runner import interruption
from gamellm.harness.store import DecisionRecord
from gamellm.harness.task import Task
from gamellm.planners import DesignOptions, DirectLLMPlanner, GameLLMPlanner
from gamellm.planners.deciding import Decision
from gamellm.planners.graded import GRADED, GradedPlanner
from gamellm.runfolder import (
    INTERRUPTED,
    RunFolder,
    RunRecord,
    append_jsonl,
    read_jsonl,
    write_json,
)
from gamellm.typed import Record, register_format

RUN_KIND = "probe"
ANSWERS_FILE = "answers.jsonl"
DECISIONS_FILE = "decisions.jsonl"
SUMMARY_FILE = "summary.json"


class ProbeArguments(Record):
    """Everything that changes a probe's results; a resume must repeat them."""

    task: str
    """The task of the bank."""
    bank: str
    """The bank's content hash."""
    decisions: int = Field(ge=1)
    """Bank states probed (the first N)."""
    model: str | None
    """The resolved model spec (null for the graded designer)."""
    design: DesignOptions
    """How the planners asked and decided (the graded designer's noise among them)."""

    @field_serializer("design")
    def _design_fingerprint(self, design: DesignOptions) -> dict[str, Any]:
        return design.fingerprint()


class ProbeRun(RunRecord[ProbeArguments]):
    """run.json of gamellm probe."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["probe"]
    """Which command's run this is."""
    arguments: ProbeArguments
    """The probe's fingerprint: task, bank, decisions, model and design."""


class ProbeAnswer(Record):
    """One line of a probe's answers.jsonl: one bank state, scored."""

    state: int = Field(ge=0)
    """The bank state."""
    game: GameScore
    """The designed table and the choice from it (game-llm, or game-noisy)."""
    direct: DirectScore | None
    """The direct choice (direct-llm; null for the graded designer)."""
    scores: int | None = Field(default=None, ge=0)
    """Numbers the game designer was asked for at this state (null in probes recorded before
    this field)."""
    calls: int = Field(ge=0)
    """Model calls this state took (both planners)."""
    prompt_tokens: int = Field(ge=0)
    """Their prompt tokens."""
    completion_tokens: int = Field(ge=0)
    """Their completion tokens."""
    seconds: float = Field(ge=0)
    """Wall time of the state."""


class ProbeSummary(Record):
    """summary.json of a probe, and its --json object (each figure as value and ci95)."""

    model_config = ConfigDict(title="Probe summary")

    task: str
    """The task of the bank."""
    bank: str
    """Where the bank came from."""
    bank_hash: str
    """Its content hash."""
    model: str | None
    """The model probed (null for the graded designer)."""
    designer: str
    """What designed the tables: game-llm, or game-noisy with its noise."""
    design: dict[str, Any]
    """The design options (fingerprint)."""
    decisions: int = Field(ge=0)
    """Bank states probed."""
    rank_agreement: Estimate | None
    """Mean Spearman ρ of the designed team table and the reference values."""
    game_regret: Estimate | None
    """Mean regret of the joint action game-llm (or game-noisy) would play."""
    direct_regret: Estimate | None
    """Mean regret of direct-llm's choice (null for the graded designer)."""
    game_minus_direct: Estimate | None
    """Mean paired difference of the two regrets (null for the graded designer)."""
    tied_fraction: Estimate | None
    """Mean share of a table's cells tied with its best."""
    position_bias: Estimate | None
    """Mean Spearman ρ of a cell's score and its shown position."""
    invalid_fraction: Estimate | None
    """Share of states whose table or direct choice was refused or never valid."""
    scores_per_decision: Estimate | None = None
    """Numbers asked of the game designer per state (its table's cells, or the factored
    parts; all votes)."""
    calls_per_decision: Estimate | None
    """Model calls per state."""
    tokens_per_decision: Estimate | None
    """Prompt plus completion tokens per state."""
    prompt_tokens_per_decision: Estimate | None
    """Prompt tokens per state."""
    completion_tokens_per_decision: Estimate | None
    """Completion tokens per state."""
    no_spread: int = Field(ge=0)
    """States left out of ρ and the regrets: every joint action is worth the same there."""
    invalid: dict[str, int]
    """Invalid answers by planner (game, direct)."""
    seconds: float = Field(ge=0)
    """Wall time of all states probed (this run and those resumed)."""
    seconds_per_decision: float = Field(ge=0)
    """Its mean per state."""
    note: str
    """What the figures can and cannot say for this model."""


register_format(
    "probe-answer", ProbeAnswer, "a probe answer", "one line of a probe's answers.jsonl"
)
register_format("probe-summary", ProbeSummary, "a probe summary", "summary.json of a probe")


@dataclass
class ProbeResult:
    """A finished probe: its summary and the scored states."""

    summary: ProbeSummary
    answers: list[ProbeAnswer] = field(default_factory=list)
    resumed: int = 0


def _state_seed(state: ProbeState) -> int:
    return state.state.seed * 1000 + state.state.decision


def _decide(planner: Any, state: ProbeState) -> Decision:
    """One decision of `planner` at `state`; its record (with the error when it failed)."""
    planner.reset(_state_seed(state))
    try:
        planner.act(state.observation, state.options)
    except STOPS_THE_RUN:
        raise
    except GameLLMError:
        pass  # the planner recorded the failure; the state counts as invalid
    if not planner.trace:
        raise InputError(f"bank state {state.state.state}: the planner recorded no decision")
    return planner.trace[-1]


def probe_state(
    state: ProbeState, game: Any, direct: Any | None
) -> tuple[ProbeAnswer, list[tuple[str, Decision]]]:
    """Score one bank state: the game designer's table and choice, and the direct choice."""
    started = time.perf_counter()
    designed = _decide(game, state)
    axes = designed.kept or designed.options
    game_score = score_table(
        state.reference,
        designed_team(designed.table, designed.factored),
        axes,
        designed.chosen,
        designed.tied_cells,
    )
    decisions = [(game.name, designed)]
    direct_score = None
    if direct is not None:
        chosen = _decide(direct, state)
        direct_score = score_choice(state.reference, chosen.chosen)
        decisions.append((direct.name, chosen))
    usage = [d.llm for _, d in decisions]
    answer = ProbeAnswer(
        state=state.state.state,
        game=game_score,
        direct=direct_score,
        scores=designed.scores,
        calls=sum(u.calls for u in usage),
        prompt_tokens=sum(u.prompt_tokens for u in usage),
        completion_tokens=sum(u.completion_tokens for u in usage),
        seconds=round(time.perf_counter() - started, 6),
    )
    return answer, decisions


def summarise_probe(
    answers: Sequence[ProbeAnswer],
    *,
    task: str,
    bank: str,
    bank_hash: str,
    model: str | None,
    design: DesignOptions,
    note: str = "",
) -> ProbeSummary:
    """The probe's figures over its scored states."""
    graded = model is None
    spread = [a for a in answers if a.game.valid and a.game.regret is not None]
    both = [
        a
        for a in answers
        if a.game.regret is not None and a.direct is not None and a.direct.regret is not None
    ]
    invalid_game = sum(1 for a in answers if not a.game.valid)
    invalid_direct = sum(1 for a in answers if a.direct is not None and not a.direct.valid)
    no_spread = sum(
        1
        for a in answers
        if (a.game.valid and a.game.regret is None)
        or (
            not a.game.valid and a.direct is not None and a.direct.valid and a.direct.regret is None
        )
    )
    seconds = sum(a.seconds for a in answers)
    designer = GRADED if graded else "game-llm"
    if graded:
        designer += f" (noise {design.noise:g}"
        designer += f", position bias {design.position_bias:g})" if design.position_bias else ")"
    return ProbeSummary(
        task=task,
        bank=bank,
        bank_hash=bank_hash,
        model=model,
        designer=designer,
        design=design.fingerprint(),
        decisions=len(answers),
        rank_agreement=estimate([a.game.rank_agreement for a in spread], seed=1),
        game_regret=estimate([a.game.regret for a in spread], seed=2),
        direct_regret=None
        if graded
        else estimate(
            [a.direct.regret for a in answers if a.direct is not None and a.direct.valid], seed=3
        ),
        game_minus_direct=None
        if graded
        else estimate([a.game.regret - a.direct.regret for a in both], seed=4),  # type: ignore[operator, union-attr]
        tied_fraction=estimate(
            [a.game.tied_cells / a.game.cells for a in answers if a.game.valid and a.game.cells],
            seed=5,
        ),
        position_bias=estimate([a.game.position_bias for a in answers if a.game.valid], seed=6),
        invalid_fraction=estimate(
            [
                float(not a.game.valid or (a.direct is not None and not a.direct.valid))
                for a in answers
            ],
            seed=7,
        ),
        scores_per_decision=estimate(
            [float(a.scores) for a in answers if a.scores is not None], seed=12
        ),
        calls_per_decision=estimate([float(a.calls) for a in answers], seed=8),
        tokens_per_decision=estimate(
            [float(a.prompt_tokens + a.completion_tokens) for a in answers], seed=9
        ),
        prompt_tokens_per_decision=estimate([float(a.prompt_tokens) for a in answers], seed=10),
        completion_tokens_per_decision=estimate(
            [float(a.completion_tokens) for a in answers], seed=11
        ),
        no_spread=no_spread,
        invalid={"game": invalid_game, "direct": invalid_direct},
        seconds=round(seconds, 3),
        seconds_per_decision=round(seconds / len(answers), 4) if answers else 0.0,
        note=note,
    )


class ProbeStore(RunFolder):
    """One probe's run folder."""

    def start(self, arguments: ProbeArguments, resume: bool) -> list[ProbeAnswer]:
        """Prepare the folder; the scored states already there (resume) or []."""
        stored = self.open(
            RUN_KIND,
            arguments.model_dump(mode="json"),
            resume,
            also=(ANSWERS_FILE,),
            grows=("decisions",),
        )
        if stored is None:
            return []
        self.parse_run(ProbeRun)
        self.update(status="running", message="")
        answers = []
        for line in read_jsonl(self.path(ANSWERS_FILE), key=lambda r: int(r["state"])):
            try:
                answers.append(ProbeAnswer.model_validate(line))
            except ValueError:
                continue
        done = {a.state for a in answers}
        self.keep_lines(DECISIONS_FILE, lambda d: int(d.get("episode", -1)) in done)
        return answers

    def append(
        self, state: ProbeState, answer: ProbeAnswer, decisions: Sequence[tuple[str, Decision]]
    ) -> None:
        """Write one scored state: its decisions first, then its answer line (which marks the
        state done)."""
        for planner, decision in decisions:
            line = DecisionRecord(
                planner=planner,
                episode=state.state.state,
                seed=_state_seed(state),
                **dict(decision),
            )
            append_jsonl(self.path(DECISIONS_FILE), line.to_json())
        append_jsonl(self.path(ANSWERS_FILE), answer.model_dump(mode="json"))


def run_probe(
    task: Task,
    bank: BankFile,
    *,
    bank_source: str,
    decisions: int | None = None,
    client: Any = None,
    model_spec: str | None = None,
    design: DesignOptions | None = None,
    out_dir: str | Path | None = None,
    resume: bool = False,
    on_answer: Callable[[ProbeAnswer, int, int], None] | None = None,
    note: str = "",
) -> ProbeResult:
    """Probe the first `decisions` states of `bank` with the model `client` (or, with no
    client, the graded designer at `design.noise`)."""
    design = design or task.default_design
    graded = client is None
    if graded and design.noise is None:
        raise InputError("probe: give --model SPEC, or --noise SIGMA for the graded designer")
    if not graded and design.noise is not None:
        raise InputError(f"--noise: only {GRADED} reads it; give --model or --noise, not both")
    states = prepare(task, bank)
    count = len(states) if decisions is None else decisions
    if not 1 <= count <= len(states):
        raise InputError(f"--decisions: expected 1..{len(states)} (the bank's states), got {count}")
    states = states[:count]
    arguments = ProbeArguments(
        task=task.name, bank=bank.content_hash, decisions=count, model=model_spec, design=design
    )
    store = ProbeStore(out_dir) if out_dir is not None else None
    if store is None and resume:
        raise InputError("--resume needs --out DIR (the folder of the probe to continue)")
    previous = store.start(arguments, resume) if store is not None else []
    by_state = {a.state: a for a in previous if a.state < count}
    adapter = task.adapter(design)
    tables = {id(s.observation): s.reference for s in states}  # the state probed: its values
    if graded:
        game: Any = GradedPlanner(lambda obs, _legal, _seeds: tables[id(obs)], adapter, design)
        direct = None
    else:
        game = GameLLMPlanner(client, adapter, design)
        direct = DirectLLMPlanner(client, adapter, design)
    try:
        for state in states:
            index = state.state.state
            if index in by_state:
                continue
            answer, made = probe_state(state, game, direct)
            by_state[index] = answer
            if store is not None:
                store.append(state, answer, made)
            if on_answer is not None:
                on_answer(answer, len(by_state), count)
    except STOPS_THE_RUN as exc:
        if store is not None:
            store.update(status="stopped", message=str(exc))
        raise
    except BaseException as exc:
        if store is not None:
            store.update(status=INTERRUPTED, message=interruption(exc))
        raise
    answers = [by_state[s.state.state] for s in states]
    summary = summarise_probe(
        answers,
        task=task.name,
        bank=bank_source,
        bank_hash=bank.content_hash,
        model=model_spec,
        design=design,
        note=note,
    )
    if store is not None:
        write_json(store.path(SUMMARY_FILE), summary.model_dump(mode="json"))
        store.update(status="done", message=f"{len(answers)} decision(s) probed")
    return ProbeResult(summary, answers, resumed=len(previous))
