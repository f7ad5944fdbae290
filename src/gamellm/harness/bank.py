"""Decision banks: a fixed, versioned set of decision states of one task, with reference values.

A bank is built once (`gamellm probe build`) by playing episodes with a mix of the task's
planners (`Task.bank_planners`: good and bad play) from seeds no tuning has touched, and keeping
each decision where the team has a choice, once (a state that recurs, such as the first
decision of every Stop-the-Poacher episode, is kept the first time). Each state holds what the
planners saw (the observation, as `gamellm.harness.codec` stores it, and the legal options),
every joint action's
reference value with its standard error (`Task.reference_table`, computed on the stored
observation) and its full-information value (`Task.full_information_table`). The content hash
covers the states only, so the same command gives the same hash on every machine.

A bank file is JSON, gzip-compressed when its name ends in `.gz`, and strict: a file that is
malformed, of another task or of another bank version is refused with one line.
"""

from __future__ import annotations

import gzip
import hashlib
import json
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field

from gamellm.errors import InputError
from gamellm.harness.codec import from_data, to_data
from gamellm.harness.episode import build_planner
from gamellm.harness.reference import observation_seed, stored_key
from gamellm.harness.task import Task
from gamellm.planners.reference import ReferenceTable
from gamellm.readers import load_json
from gamellm.typed import Record, parse, register_format

BANK_FORMAT: Literal["gamellm.bank/1"] = "gamellm.bank/1"
#: the first seed of the episodes a bank is built from (no tuning has touched seeds this high)
BANK_SEED = 300000


class ReferenceValues(Record):
    """Every joint action's value at a state, one nested list level per agent (the options in
    the task's order)."""

    value: list[Any]
    """Mean outcome (0..1) of each joint action."""
    stderr: list[Any]
    """Its standard error over the rollouts (0 where they are exact)."""
    samples: int = Field(ge=1)
    """Rollouts per joint action (belief samples; 1 where nothing that matters is unseen)."""


class BankState(Record):
    """One decision state of a bank: what the planners saw, and what each joint action is worth."""

    state: int = Field(ge=0)
    """The state's index in the bank, from 0."""
    planner: str
    """The planner whose episode the state comes from."""
    seed: int = Field(ge=0)
    """That episode's seed."""
    decision: int = Field(ge=0)
    """The decision's index in that episode."""
    observation: dict[str, Any]
    """The team's observation, field by field (the task's observation type)."""
    options: dict[str, list[str]]
    """Each deciding agent's legal options, in the task's order."""
    reference: ReferenceValues
    """Values from belief rollouts: what an ideal observer of the observation could know."""
    full_information: ReferenceValues
    """The same on the true hidden state (what a team that saw everything would know)."""


class BankBuild(Record):
    """How a bank was built: rebuilding with these gives the same content hash."""

    command: str
    """The command line that built it."""
    decisions: int = Field(ge=1)
    """States asked for."""
    seed: int = Field(ge=0)
    """The seed of the first episode (episode i uses seed + i)."""
    samples: int = Field(ge=1)
    """R: rollouts per reference value."""
    planners: list[str] = Field(min_length=1)
    """The planners whose episodes the states come from, taken in turn."""
    options: dict[str, Any] = Field(default_factory=dict)
    """The task options those episodes played where they differ from the task's bank options
    (its fingerprint's changed keys; empty: the bank options, e.g. today's two-agent team)."""


class BankFile(Record):
    """A decision bank (`gamellm probe build`): states of one task with reference values."""

    format: Literal["gamellm.bank/1"]
    """The version of this layout."""
    task: str
    """The task the states belong to."""
    version: int = Field(ge=1)
    """The task's bank version: a simulator change that alters values raises it."""
    build: BankBuild
    """How the bank was built."""
    content_hash: str = Field(pattern=r"^sha256:[0-9a-f]{64}$")
    """sha256 of the states (canonical JSON): the same build gives the same hash."""
    max_stderr: float = Field(ge=0)
    """The largest standard error of any reference value in the bank."""
    states: list[BankState] = Field(min_length=1)
    """The decision states."""


register_format("bank", BankFile, "a decision bank", "a decision bank (gamellm probe build)")


def content_hash(states: Sequence[BankState]) -> str:
    """sha256 of the states as canonical JSON."""
    text = json.dumps(
        [s.model_dump(mode="json") for s in states], sort_keys=True, separators=(",", ":")
    )
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def _values(table: ReferenceTable) -> ReferenceValues:
    return ReferenceValues(
        value=np.round(table.value, 6).tolist(),
        stderr=np.round(table.stderr, 6).tolist(),
        samples=table.samples,
    )


@dataclass(frozen=True)
class ProbeState:
    """A bank state ready for planners: the rebuilt observation and its tables."""

    state: BankState
    observation: Any
    options: dict[str, list[str]]
    reference: ReferenceTable
    full_information: ReferenceTable


def _table(state: BankState, values: ReferenceValues) -> ReferenceTable:
    agents = tuple(state.options)
    return ReferenceTable(
        agents,
        state.options,
        np.asarray(values.value, dtype=float),
        np.asarray(values.stderr, dtype=float),
        values.samples,
    )


def prepare(task: Task, bank: BankFile) -> list[ProbeState]:
    """Each state of `bank` with its observation rebuilt as the task's type."""
    if task.observation_type is None:
        raise InputError(f"{task.name}: the task stores no observations (no banks)")
    out = []
    for state in bank.states:
        try:
            observation = from_data(task.observation_type, state.observation)
            reference = _table(state, state.reference)
            full = _table(state, state.full_information)
        except (TypeError, ValueError) as exc:
            raise InputError(f"bank state {state.state}: {exc}") from None
        out.append(ProbeState(state, observation, dict(state.options), reference, full))
    return out


def _states(
    task: Task, decisions: int, seed: int, samples: int, options: Any
) -> Iterator[BankState]:
    """States from episodes of the bank planners in turn, until `decisions` are kept."""
    if task.observation_type is None:
        raise InputError(f"{task.name}: the task stores no observations (no banks)")
    design = task.default_design
    kept, episode = 0, 0
    seen_keys: set[str] = set()
    while kept < decisions:
        name = task.bank_planners[episode % len(task.bank_planners)]
        episode_seed = seed + episode
        planner = build_planner(task, name, options, None, design)
        env = task.make_env(options, episode, episode_seed, name)
        planner.reset(episode_seed)
        observations, infos = env.reset(seed=episode_seed)
        decision = 0
        while env.agents and kept < decisions:
            legal = {agent: list(infos[agent]["legal_actions"]) for agent in env.agents}
            seen = observations[env.agents[0]]
            stored = to_data(seen)
            key = stored_key(stored, legal)
            if math.prod(len(v) for v in legal.values()) >= 2 and key not in seen_keys:
                seen_keys.add(key)
                rebuilt = from_data(task.observation_type, stored)
                where = observation_seed(key)
                reference = task.reference_table(rebuilt, legal, samples, where)
                full = task.full_information_table(env, legal, samples, where)
                yield BankState(
                    state=kept,
                    planner=name,
                    seed=episode_seed,
                    decision=decision,
                    observation=stored,
                    options=legal,
                    reference=_values(reference),
                    full_information=_values(full),
                )
                kept += 1
            joint = planner.act(seen, legal)
            observations, _, _, _, infos = env.step({agent: joint[agent] for agent in legal})
            decision += 1
        episode += 1


def changed_options(task: Task, options: Any) -> dict[str, Any]:
    """The keys of `options`' fingerprint that differ from the task's bank options'."""
    base, given = task.fingerprint(task.bank_options()), task.fingerprint(options)
    return {k: v for k, v in given.items() if base.get(k, object()) != v}


def build_bank(
    task: Task,
    decisions: int,
    seed: int = BANK_SEED,
    samples: int | None = None,
    command: str = "",
    on_state: Callable[[BankState], None] | None = None,
    options: Any = None,
) -> BankFile:
    """A bank of `decisions` states of `task` from episodes seeded `seed`, `seed + 1`, ...;
    `samples` rollouts per reference value (default: the task's R); the episodes play the
    task's `options` (default: its `bank_options()`), which the bank records."""
    if not task.has_reference or not task.bank_planners:
        raise InputError(f"--task {task.name}: the task has no reference values (no banks)")
    if decisions < 1:
        raise InputError(f"--decisions: expected at least 1, got {decisions}")
    samples = samples or task.reference_samples
    if options is None:
        options = task.bank_options()
    states = []
    for state in _states(task, decisions, seed, samples, options):
        states.append(state)
        if on_state is not None:
            on_state(state)
    worst = max(float(np.max(s.reference.stderr)) for s in states)
    return BankFile(
        format=BANK_FORMAT,
        task=task.name,
        version=task.bank_version,
        build=BankBuild(
            command=command
            or f"gamellm probe build --task {task.name} --decisions {decisions} --seed {seed}",
            decisions=decisions,
            seed=seed,
            samples=samples,
            planners=list(task.bank_planners),
            options=changed_options(task, options),
        ),
        content_hash=content_hash(states),
        max_stderr=round(worst, 6),
        states=states,
    )


def write_bank(bank: BankFile, path: str | Path) -> Path:
    """Write `bank` (gzip-compressed when the name ends in .gz, with a fixed mtime so the bytes
    repeat); returns the path."""
    path = Path(path)
    text = json.dumps(bank.model_dump(mode="json"), separators=(",", ":")) + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".gz":
        path.write_bytes(gzip.compress(text.encode(), mtime=0))
    else:
        path.write_text(text, encoding="utf-8")
    return path


def _read_text(data: bytes, where: str) -> str:
    if data[:2] == b"\x1f\x8b":
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError) as exc:
            raise InputError(f"{where}: not a readable gzip file ({exc})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{where}: not a bank (neither JSON nor gzip-compressed JSON)") from None


def read_bank(data: bytes, where: str, task: Task) -> BankFile:
    """The bank in `data` (JSON or gzip-compressed JSON) for `task`, or an InputError line."""
    raw = load_json(_read_text(data, where), where)
    if isinstance(raw, Mapping):
        if raw.get("format") != BANK_FORMAT:
            raise InputError(
                f"{where}: not a decision bank of this gamellm version (format "
                f"{raw.get('format')!r}, expected {BANK_FORMAT!r})"
            )
        if raw.get("task") != task.name:
            raise InputError(
                f"{where}: a bank of task {raw.get('task')!r}, not {task.name!r} (build one "
                f"with gamellm probe build --task {task.name})"
            )
        if raw.get("version") != task.bank_version:
            raise InputError(
                f"{where}: bank version {raw.get('version')!r}, but {task.name} is at version "
                f"{task.bank_version} (its values would not match this simulator; rebuild it)"
            )
    bank = parse(BankFile, raw, where, kind="a decision bank")
    if content_hash(bank.states) != bank.content_hash:
        raise InputError(f"{where}: its states do not match its content_hash (the file changed)")
    for index, state in enumerate(bank.states):
        if state.state != index:
            raise InputError(f"{where}: states[{index}] says state {state.state}")
    return bank


def load_bank(task: Task, path: str | Path | None = None) -> tuple[BankFile, str]:
    """The bank at `path`, or the task's shipped bank; and where it came from."""
    if path is not None:
        where = str(path)
        try:
            data = Path(path).read_bytes()
        except OSError as exc:
            raise InputError(f"--bank {where}: cannot read it ({exc.strerror})") from None
        return read_bank(data, f"--bank {where}", task), where
    if task.default_bank is None:
        raise InputError(f"--task {task.name}: the task ships no bank; give --bank FILE")
    package, name = task.default_bank
    try:
        data = resources.files(package).joinpath(name).read_bytes()
    except (OSError, ModuleNotFoundError):
        raise InputError(
            f"--task {task.name}: its shipped bank ({package}/{name}) is missing; give --bank FILE"
        ) from None
    where = f"the shipped {task.name} bank"
    return read_bank(data, where, task), f"{package}/{name}"
