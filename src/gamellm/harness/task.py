"""The Task protocol: what a task tells the one harness, the one episodes command and the tables.

A task is a plug-in package (`gamellm.tasks.poacher`, `gamellm.tasks.transport`, or your own):
it subclasses `Task` once and registers the instance (`gamellm.harness.registry`). The harness
then runs its episodes with any planner, writes the run folder, summarises and prints the
table; `gamellm <task-name>` is the same episodes command for every task.

A task provides:

- `planners` (the `--planner all` set, in table order), `extra_planners` (selectable by name
  only, e.g. references such as `oracle`), `llm_planners` (those that need a model client);
- `make_env(options, episode, seed)`: an environment with the PettingZoo parallel API
  (`reset(seed=...)`, `step({agent: action})`, `agents`, `infos[agent]["legal_actions"]`);
- `make_planner(name, options, client, design)`: its own planners; the task-neutral ones
  (random, direct-llm, game-llm) come from `gamellm.planners` through `prompt`, the task's
  prompt adapter (observation + legal actions -> `DecisionPrompt`);
- `episode_figures(env)`: the task's own fields of the episode record;
- `summarise(planner, records, reference)`: the task's figures of one planner's row, and
  `summary_order` / `table_columns` / `table_title` for the JSON and the table;
- optionally `paper_figures` / `paper_source` (the paper's own figures, for comparison),
  `reference_planner` (run beside the others when a summary needs it, e.g. the
  single agent of transport's EI), `run_chunk` (a batched path for cheap planners),
  `plot_episode` and `plot_run`; its own options (`default_options`) as a `gamellm.knobs`
  model give its own flags, or `add_arguments` / `options_from_args` write them by hand;
- optionally, for decision banks, the probe and the graded designer (`game-noisy`):
  `reference_table` (every joint action's value from belief rollouts), `full_information_table`
  (the same on the true hidden state), `observation_type` (its observation dataclass, stored
  by `gamellm.harness.codec`), `bank_planners`, `reference_samples` and `default_bank`.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from dataclasses import asdict, is_dataclass, replace
from pathlib import Path
from typing import Any, ClassVar

from gamellm.design import DecisionPrompt
from gamellm.harness.records import EpisodeJob, EpisodeRecord
from gamellm.harness.statistics import wilson_interval
from gamellm.harness.tables import Column
from gamellm.knobs import Knobs, add_flags, from_flags
from gamellm.planners import LLM_PLANNERS, DesignOptions, Planner, is_privileged
from gamellm.planners.reference import ReferenceTable


class Task:
    """Base class of every task; see the module docstring for what to override."""

    name: ClassVar[str] = ""
    title: ClassVar[str] = ""
    help: ClassVar[str] = ""
    planners: ClassVar[tuple[str, ...]] = ()
    extra_planners: ClassVar[tuple[str, ...]] = ()
    llm_planners: ClassVar[frozenset[str]] = LLM_PLANNERS
    reference_planner: ClassVar[str | None] = None
    batch_planners: ClassVar[frozenset[str]] = frozenset()
    success_outcomes: ClassVar[tuple[str, ...]] = ()
    #: the per-episode figure two planners are compared by (None compares success, McNemar)
    paired_metric: ClassVar[str | None] = None
    summary_order: ClassVar[tuple[str, ...]] = ()
    default_episodes: ClassVar[int] = 64
    #: options whose number a `--resume` may raise to extend a run (as it may `--episodes`),
    #: e.g. transport's count of generated houses; the rest of the options must match
    growing_options: ClassVar[tuple[str, ...]] = ()
    default_design: ClassVar[DesignOptions] = DesignOptions()
    #: The paper's own figures, figure name (as in the summary, e.g. ``success_rate``) to
    #: planner to value, shown beside a run's as reference marks (empty when there are none).
    paper_figures: ClassVar[Mapping[str, Mapping[str, float]]] = {}
    paper_source: ClassVar[str] = ""  # where they come from, e.g. "paper Table 1 (GPT-4)"

    # --- configuration ------------------------------------------------------------------

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Add the task's own flags to its command: one per knob of its options model (see
        `gamellm.knobs`; default: none)."""
        defaults = self.default_options()
        if isinstance(defaults, Knobs):
            add_flags(parser, defaults)

    def default_options(self) -> Any:
        """The task's options when none are given (a `Knobs` model, a frozen picklable
        dataclass, or None)."""
        return None

    def options_from_args(self, args: argparse.Namespace) -> Any:
        """The task's options from its parsed flags (default: the defaults, with the flags of
        a `Knobs` model's knobs applied)."""
        defaults = self.default_options()
        if isinstance(defaults, Knobs):
            return from_flags(defaults, args)
        return defaults

    def fingerprint(self, options: Any) -> dict[str, Any]:
        """Everything in `options` that changes results (a resume must match it)."""
        if options is None:
            return {}
        if isinstance(options, Knobs):
            return options.fingerprint()
        if is_dataclass(options) and not isinstance(options, type):
            return asdict(options)
        raise TypeError(
            f"{self.name}: options must be a Knobs model or a dataclass, got "
            f"{type(options).__name__}"
        )

    def episode_count(self, options: Any, requested: int | None) -> int:
        """How many episodes a run has (`--episodes`, or a task-specific rule)."""
        return requested if requested is not None else self.default_episodes

    def all_planners(self) -> tuple[str, ...]:
        """Every planner a command accepts by name (the graded designer where the task has
        reference values)."""
        return (*self.planners, *self.reference_planners())

    def reference_planners(self) -> tuple[str, ...]:
        """The planners that are reference rows, selectable by name only (never in `all`)."""
        graded = ("game-noisy",) if self.has_reference else ()
        return (*self.extra_planners, *graded)

    # --- episodes -----------------------------------------------------------------------

    def make_env(self, options: Any, episode: int, seed: int, planner: str = "") -> Any:
        """The environment of episode `episode` for `planner` (PettingZoo parallel API; it has
        `outcome`, the episode's task outcome once it is over). What it lets the team see comes
        from `options` (`full_information`, see `episode_options`), never from the name."""
        raise NotImplementedError

    def episode_options(self, options: Any, planner: Planner) -> Any:
        """The options of one episode of `planner`: the run's, with `full_information` turned on
        for a privileged planner (a reference such as `oracle`, given what the team cannot
        see). A task whose planners include a privileged one has that boolean option."""
        if not is_privileged(planner) or getattr(options, "full_information", False):
            return options
        if not isinstance(options, Knobs) or "full_information" not in type(options).model_fields:
            raise TypeError(
                f"{self.name}: planner {planner.name!r} is privileged, but the task's options "
                "have no full_information field"
            )
        return options.replace(full_information=True)

    def prompt(
        self, observation: Any, legal_actions: Mapping[str, Sequence[str]]
    ) -> DecisionPrompt:
        """The prompt adapter: scene text, objective and options of one decision."""
        raise NotImplementedError

    def hints(self) -> str | None:
        """The task's strategy hints for `--hints` (None: the task has none)."""
        return None

    def interactions(self, agents: Sequence[str]) -> Sequence[tuple[str, str]] | None:
        """The pairs of `agents` whose choices interact: `--scores factored` asks the model one
        table per pair and none for the others (None, the default: every pair interacts)."""
        return None

    def adapter(self, design: DesignOptions) -> Any:
        """The prompt adapter the LLM planners use: `prompt`, with the task's interacting pairs
        and, when the design asks for them, the hints added to the objective."""
        hints = self.hints() if design.hints else None
        declares = type(self).interactions is not Task.interactions
        if hints is None and not declares:
            return self.prompt

        def adapted(observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> DecisionPrompt:
            prompt = self.prompt(observation, legal_actions)
            if declares:
                pairs = self.interactions(prompt.agents)
                if pairs is not None:
                    prompt = replace(prompt, interactions=tuple((a, b) for a, b in pairs))
            if hints is not None:
                objective = f"{prompt.objective.strip()}\nHints: {hints.strip()}"
                prompt = replace(prompt, objective=objective)
            return prompt

        return adapted

    def make_planner(
        self, name: str, options: Any, client: Any, design: DesignOptions
    ) -> Planner | None:
        """The task's own planner `name`, or None to use the task-neutral one of that name."""
        return None

    def episode_figures(self, env: Any) -> dict[str, Any]:
        """The task's own fields of an episode record, read off the finished environment."""
        return {}

    def run_chunk(
        self, options: Any, jobs: Sequence[EpisodeJob], max_decisions: int | None = None
    ) -> list[EpisodeRecord] | None:
        """Records of several episodes of `batch_planners` at once (None: not supported)."""
        return None

    # --- reference values: decision banks, the probe and the graded designer ------------

    #: the planners whose episodes a decision bank's states come from (good and bad play)
    bank_planners: ClassVar[tuple[str, ...]] = ()
    #: rollouts per reference value (R), enough to keep every standard error under 0.02
    reference_samples: ClassVar[int] = 0
    #: the observation's dataclass, which a bank stores field by field (`harness.codec`)
    observation_type: ClassVar[type | None] = None
    #: the shipped bank, as (package, resource) (None: the task ships none)
    default_bank: ClassVar[tuple[str, str] | None] = None
    #: the version of the task's banks: raise it when a change to the simulator, the belief or
    #: the continuation policy changes reference values (older banks are then refused)
    bank_version: ClassVar[int] = 1

    def bank_options(self) -> Any:
        """The options of the episodes a bank's states come from (default: the defaults)."""
        return self.default_options()

    @property
    def has_reference(self) -> bool:
        """Whether the task computes reference values (banks, the probe, `game-noisy`)."""
        return type(self).reference_table is not Task.reference_table

    def reference_table(
        self,
        observation: Any,
        legal_actions: Mapping[str, Sequence[str]],
        samples: int,
        seed: Sequence[int],
    ) -> ReferenceTable:
        """Every joint action's reference value: the mean outcome (0..1) of `samples` rollouts
        from belief samples of `observation` (seeded by `seed`), the joint action first and the
        task's continuation policy after, with no bonus for any action."""
        raise NotImplementedError(f"{self.name}: the task computes no reference values")

    def full_information_table(
        self,
        env: Any,
        legal_actions: Mapping[str, Sequence[str]],
        samples: int,
        seed: Sequence[int],
    ) -> ReferenceTable:
        """The same table on the true hidden state of `env` (what a team that saw everything
        would know); random only where the simulator itself is."""
        raise NotImplementedError(f"{self.name}: the task computes no reference values")

    # --- results ------------------------------------------------------------------------

    def summarise(
        self,
        planner: str,
        records: Sequence[EpisodeRecord],
        reference: Sequence[EpisodeRecord] | None = None,
    ) -> dict[str, Any]:
        """The task's figures of one planner. The default, for a task with `success_outcomes`:
        `success_rate` (errors count as failures) and its 95 % Wilson interval `ci95`; a task
        without them has no figures of its own."""
        if not self.success_outcomes:
            return {}
        n = len(records)
        wins = sum(1 for r in records if r.outcome in self.success_outcomes)
        lo, hi = wilson_interval(wins, n)
        return {"success_rate": wins / n if n else 0.0, "ci95": [lo, hi]}

    def table_columns(self) -> list[Column]:
        """The columns of the task's table."""
        return [Column("planner", "planner", left=True)]

    def table_title(self, episodes: int, seed: int) -> str:
        """The title line of the table."""
        return (
            f"{self.title or self.name}, {episodes} episodes, seeds {seed}..{seed + episodes - 1}"
        )

    def plot_episode(self, env: Any, record: EpisodeRecord, path: Path) -> None:
        """Draw one finished episode (optional)."""
        raise NotImplementedError

    def plot_run(self, records: Mapping[str, Sequence[EpisodeRecord]], out_dir: Path) -> list[Path]:
        """Draw a whole run (optional); returns the files written."""
        return []

    @property
    def plots_episodes(self) -> bool:
        """Whether the task draws single episodes."""
        return type(self).plot_episode is not Task.plot_episode
