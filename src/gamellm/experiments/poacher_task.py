"""Stop-the-Poacher plugged into the experiment harness: planners by name, one episode, the
Table-1 summary, and `run_poacher(...)`, the function behind `gamellm poacher`.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gamellm.design.payoff import SCORE_MODES, CallRecord, DecisionPrompt
from gamellm.envs.poacher import AGENTS, PoacherConfig, PoacherEnv, objective_text
from gamellm.errors import GameLLMError, InputError, RunError
from gamellm.experiments.metrics import count_outcomes, success_summary, sum_llm
from gamellm.experiments.poacher_batch import BATCH_PLANNERS, run_episodes
from gamellm.experiments.runner import ERROR_OUTCOME, EpisodeJob, ExperimentResult, run_experiment
from gamellm.experiments.tables import format_table, interval, percent
from gamellm.llm import CallBudgetExceeded
from gamellm.planners.llm_usage import usage_dict

PLANNERS: tuple[str, ...] = ("random", "heuristic", "direct-llm", "game-llm", "game-rollout")
LLM_PLANNERS: frozenset[str] = frozenset({"direct-llm", "game-llm"})
SUCCESS_OUTCOMES = ("intercepted", "secured")
TABLE_NAMES = {
    "random": "Random action",
    "heuristic": "Heuristic",
    "direct-llm": "Direct LLM",
    "game-llm": "Game LLM",
    "game-rollout": "Game rollout",
}


@dataclass(frozen=True)
class PoacherOptions:
    """Everything that changes a poacher run's results (the resume fingerprint), picklable."""

    config: PoacherConfig = field(default_factory=PoacherConfig)
    concept: str = "team"
    scores: str = "team"
    prune: int | None = None
    rollout_samples: int = 16
    max_decisions: int | None = None
    plot_dir: str | None = None

    def fingerprint(self) -> dict[str, Any]:
        out = asdict(self)
        out.pop("plot_dir")
        return out


def poacher_prompt(observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> DecisionPrompt:
    """The prompt adapter of the generic LLM planners: perception text, objective, options."""
    return DecisionPrompt(
        scene=observation.text,
        objective=objective_text(),
        options={agent: list(legal_actions[agent]) for agent in AGENTS},
    )


def make_planner(name: str, options: PoacherOptions, client: Any = None) -> Any:
    """A fresh planner for `name` (LLM planners need `client`)."""
    from gamellm.planners.direct_llm import DirectLLMPlanner
    from gamellm.planners.game_llm import GameLLMPlanner
    from gamellm.planners.poacher_heuristic import HeuristicPlanner
    from gamellm.planners.poacher_rollout import RolloutPlanner
    from gamellm.planners.random_planner import RandomPlanner

    if name in LLM_PLANNERS and client is None:
        raise InputError(f"--planner {name}: needs a language model client")
    if name == "random":
        return RandomPlanner()
    if name == "heuristic":
        return HeuristicPlanner()
    if name == "game-rollout":
        return RolloutPlanner(samples=options.rollout_samples, concept=options.concept)
    if name == "direct-llm":
        return DirectLLMPlanner(client, poacher_prompt)
    if name == "game-llm":
        return GameLLMPlanner(
            client,
            poacher_prompt,
            concept=options.concept,
            scores=options.scores,
            prune=options.prune,
        )
    raise InputError(f"--planner: unknown planner {name!r} (choose from {', '.join(PLANNERS)})")


def run_episode(options: PoacherOptions, job: EpisodeJob, client: Any) -> dict[str, Any]:
    """One episode of `job.planner` on `job.seed`; a decision that never validates -> `error`."""
    env = PoacherEnv(options.config)
    planner = make_planner(job.planner, options, client)
    planner.reset(job.seed)
    observation = env.reset(job.seed)
    decisions, decision_s = 0, []
    error: str | None = None
    failures = 0
    while not env.done:
        if options.max_decisions is not None and decisions >= options.max_decisions:
            error = f"stopped after --max-decisions {options.max_decisions}"
            break
        started = time.perf_counter()
        try:
            joint = planner.act(observation, env.legal_actions())
        except (CallBudgetExceeded, InputError):  # budget reached / a user mistake: stop the run
            raise
        except (GameLLMError, RunError) as exc:
            failures += int(type(exc).__name__ == "LLMOutputError")
            error = f"decision {decisions + 1}: {type(exc).__name__}: {exc}"
            break
        decision_s.append(time.perf_counter() - started)
        decisions += 1
        observation = env.step(joint)
    usage = getattr(planner, "usage", None)
    record: dict[str, Any] = {
        "planner": job.planner,
        "episode": job.episode,
        "seed": job.seed,
        "outcome": env.outcome if error is None else ERROR_OUTCOME,
        "decisions": decisions,
        "ticks": env.tick_count,
        "llm": usage_dict(usage, failures) if isinstance(usage, CallRecord) else {},
        "decision_s": round(float(np.mean(decision_s)), 6) if decision_s else 0.0,
        "actions": [[h["tick"], *(h["actions"][a] for a in AGENTS)] for h in env.history],
    }
    if error is not None:
        record["error"] = error
    if options.plot_dir is not None:
        from gamellm.experiments.poacher_plots import plot_episode

        path = Path(options.plot_dir) / f"{job.planner}-episode{job.episode:04d}.png"
        plot_episode(env.trajectories(), options.config, record, path)
        record["plot"] = str(path)
    return record


def summarise(planner: str, records: list[dict[str, Any]]) -> dict[str, Any]:
    """The JSON summary of one planner: Table 1's counts, success rate and Wilson interval."""
    counts = count_outcomes(records)
    rates = success_summary(records, SUCCESS_OUTCOMES)
    return {
        "planner": planner,
        "episodes": len(records),
        "poaches": counts.get("poached", 0),
        "interceptions": counts.get("intercepted", 0),
        "secured": counts.get("secured", 0),
        "errors": counts.get(ERROR_OUTCOME, 0),
        "success_rate": rates["success_rate"],
        "ci95": rates["ci95"],
        "llm": sum_llm(records),
    }


def table(summaries: Sequence[Mapping[str, Any]], title: str = "") -> str:
    """Table 1 of the paper, with errors and the 95 % Wilson interval added."""
    rows = [
        {
            "name": TABLE_NAMES.get(s["planner"], s["planner"]),
            "poaches": s["poaches"],
            "interceptions": s["interceptions"],
            "secured": s["secured"],
            "errors": s["errors"],
            "rate": percent(s["success_rate"]),
            "ci": interval(s["ci95"]),
            "calls": s["llm"]["calls"] or "",
        }
        for s in summaries
    ]
    columns = [
        ("ALGORITHM", "name"),
        ("POACHES", "poaches"),
        ("INTERCEPTIONS", "interceptions"),
        ("SECURED", "secured"),
        ("ERRORS", "errors"),
        ("SUCCESS RATE", "rate"),
        ("95% CI", "ci"),
        ("LLM CALLS", "calls"),
    ]
    return format_table(rows, columns, title)


def run_poacher(
    planners: Sequence[str],
    *,
    episodes: int = 64,
    seed: int = 0,
    options: PoacherOptions | None = None,
    client: Any = None,
    model_spec: str | None = None,
    workers: int = 1,
    out_dir: str | Path | None = None,
    resume: bool = False,
    progress: bool = True,
) -> ExperimentResult:
    """Run planners on seeds seed..seed+episodes-1 (the Python form of `gamellm poacher`)."""
    options = options or PoacherOptions()
    for name in planners:
        if name not in PLANNERS:
            raise InputError(
                f"--planner: unknown planner {name!r} (choose from {', '.join(PLANNERS)}, all)"
            )
    if options.scores not in SCORE_MODES:
        raise InputError(f"--scores: expected one of {', '.join(SCORE_MODES)}")
    if options.prune is not None and options.prune < 1:
        raise InputError(f"--prune: K must be at least 1, got {options.prune}")
    arguments = {
        "task": "poacher",
        "planners": list(planners),
        "episodes": episodes,
        "seed": seed,
        "model": model_spec if any(p in LLM_PLANNERS for p in planners) else None,
        **options.fingerprint(),
    }
    return run_experiment(
        planners=planners,
        episodes=episodes,
        seed=seed,
        run_episode=functools.partial(run_episode, options),
        summarise=summarise,
        arguments=arguments,
        uses_llm=lambda name: name in LLM_PLANNERS,
        client=client,
        workers=workers,
        out_dir=out_dir,
        resume=resume,
        progress=progress,
        label="poacher",
        run_chunk=functools.partial(run_episodes, options),
        # plots need each episode's trajectories: those runs go one episode at a time
        chunkable=lambda name: name in BATCH_PLANNERS and options.plot_dir is None,
    )
