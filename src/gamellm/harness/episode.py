"""One episode of any task: the paper's decision loop over the PettingZoo parallel API.

While agents remain, the planner sees the team's observation and every live agent's legal
actions, and returns one action each; the environment runs to the next decision. A privileged
reference planner (`oracle`) plays in an environment that gives full information
(`Task.episode_options`); no planner sees the simulator itself. An action that is not legal
is the planner's bug and ends the episode as `error`; it is never replaced by another. A
planner that cannot decide raises a `GameLLMError` (also `error`); a spent `--max-calls`
budget, a model server that cannot be reached and user mistakes stop the whole run (no episode
is scored for them).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from gamellm.errors import GameLLMError, InputError
from gamellm.harness.records import CAPPED, ERROR, EpisodeJob, EpisodeRecord
from gamellm.harness.reference import cached_table, observation_key, observation_seed
from gamellm.harness.task import Task
from gamellm.llm import CallBudgetExceeded, LLMOutputError, LLMUnavailableError, Usage
from gamellm.planners import DesignOptions, LegalActions, Planner, make_generic_planner
from gamellm.planners.deciding import DecisionSeeds
from gamellm.planners.graded import GRADED, GradedPlanner, ValueSource
from gamellm.planners.reference import ReferenceTable

#: errors that end the whole run rather than one episode (a spent budget, a server that cannot be
#: reached, a user mistake); the episodes stored so far stay and --resume continues
STOPS_THE_RUN = (CallBudgetExceeded, LLMUnavailableError, InputError)


def online_values(task: Task, samples: int | None = None) -> ValueSource:
    """The graded designer's values in an episode: the task's reference table with `samples`
    rollouts (default: its R), seeded by the decision state itself (`observation_seed`), as a
    bank stores it."""

    samples = samples or task.reference_samples
    filed_as = f"{task.name}-v{task.bank_version}-r{samples}"

    def values(observation: Any, legal: LegalActions, seeds: DecisionSeeds) -> ReferenceTable:
        key = observation_key(observation, legal)
        seed = observation_seed(key)
        return cached_table(
            filed_as, key, lambda: task.reference_table(observation, legal, samples, seed)
        )

    return values


def build_planner(
    task: Task, name: str, options: Any, client: Any, design: DesignOptions
) -> Planner:
    """The task's planner `name`, else the task-neutral one (with the task's prompt adapter);
    the task's bank planners are built too (a bank's mix may hold one its command does not)."""
    if name not in task.all_planners() and name not in task.bank_planners:
        known = ", ".join(task.all_planners())
        raise InputError(
            f"--planner: unknown planner {name!r} for {task.name} (choose from {known})"
        )
    if name == GRADED and task.has_reference:
        values = online_values(task, design.reference_samples)
        return GradedPlanner(values, task.adapter(design), design)
    planner = task.make_planner(name, options, client, design)
    if planner is None:
        planner = make_generic_planner(name, client, task.adapter(design), design)
    return planner


def play_episode(
    task: Task,
    options: Any,
    design: DesignOptions,
    job: EpisodeJob,
    client: Any = None,
    max_decisions: int | None = None,
    plot_dir: str | None = None,
) -> EpisodeRecord:
    """Play episode `job` to its end and return its record."""
    started = time.perf_counter()
    planner = build_planner(task, job.planner, options, client, design)
    env = task.make_env(task.episode_options(options, planner), job.episode, job.seed, job.planner)
    planner.reset(job.seed)
    observations, infos = env.reset(seed=job.seed)
    decisions, think_s = 0, 0.0
    outcome, message, failures = "", "", 0
    while env.agents:
        if max_decisions is not None and decisions >= max_decisions:
            outcome, message = CAPPED, f"stopped after --max-decisions {max_decisions}"
            break
        legal = {agent: list(infos[agent]["legal_actions"]) for agent in env.agents}
        seen = observations[env.agents[0]]
        t0 = time.perf_counter()
        try:
            joint = planner.act(seen, legal)
        except STOPS_THE_RUN:
            raise  # no planner could decide, so no episode is scored
        except GameLLMError as exc:
            failures += int(isinstance(exc, LLMOutputError))
            outcome = ERROR
            message = f"decision {decisions + 1}: {type(exc).__name__}: {exc}"
            think_s += time.perf_counter() - t0
            break
        think_s += time.perf_counter() - t0
        bad = [agent for agent in legal if joint.get(agent) not in legal[agent]]
        if bad:
            outcome = ERROR
            message = (
                f"decision {decisions + 1}: planner {job.planner} returned an illegal action "
                + ", ".join(f"for {agent} ({joint.get(agent)!r})" for agent in bad)
            )
            break
        observations, _, _, _, infos = env.step({agent: joint[agent] for agent in legal})
        decisions += 1
    usage = Usage.from_dict(getattr(planner, "usage", Usage()).as_dict())
    usage.failures += failures
    figures = task.episode_figures(env)
    planner_figures = getattr(planner, "figures", None)
    if callable(planner_figures):
        figures.update(planner_figures())
    record = EpisodeRecord(
        planner=job.planner,
        episode=job.episode,
        seed=job.seed,
        outcome=outcome or str(env.outcome),
        decisions=decisions,
        message=message,
        llm=usage,
        decision_s=think_s / decisions if decisions else 0.0,
    )
    record.add_figures(figures)
    record.decision_log = list(getattr(planner, "trace", []))
    if plot_dir is not None and task.plots_episodes:
        path = Path(plot_dir) / f"{job.planner}-episode{job.episode:04d}.png"
        path.parent.mkdir(parents=True, exist_ok=True)
        task.plot_episode(env, record, path)
        record.plot = str(path)
    record.elapsed_s = time.perf_counter() - started
    return record
