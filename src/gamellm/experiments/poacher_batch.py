"""Many Stop-the-Poacher episodes at once for the cheap planners (random, heuristic).

The environment's dynamics are batched; here a chunk of episodes runs as one batch, each episode
keeping its own seed, its own planner object (so the random planner draws exactly as it would
alone) and its own record. The records equal those of `poacher_task.run_episode` (only the
wall-clock field `decision_s` differs); a test checks it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from gamellm.envs.poacher import (
    ACTION_CODE,
    ACTION_LABELS,
    AGENTS,
    OUTCOME_NAMES,
    RUNNING,
    Geometry,
    initial_state,
    legal_mask,
    ordered_labels,
    region_done,
    run_until_decision,
    spawn,
)
from gamellm.experiments.runner import ERROR_OUTCOME, EpisodeJob
from gamellm.planners.poacher_heuristic import heuristic_actions
from gamellm.planners.random_planner import RandomPlanner

BATCH_PLANNERS = frozenset({"random", "heuristic"})


def run_episodes(
    options: Any, jobs: Sequence[EpisodeJob], client: Any = None
) -> list[dict[str, Any]]:
    """Records of `jobs` (all planners in BATCH_PLANNERS), simulated as one batch."""
    cfg = options.config
    geo = Geometry.of(cfg)
    starts = [spawn(cfg, np.random.default_rng(job.seed)) for job in jobs]
    state = initial_state(
        cfg, geo, np.concatenate([r for r, _ in starts]), np.concatenate([p for _, p in starts])
    )
    n = len(jobs)
    randoms: dict[int, RandomPlanner] = {}
    for i, job in enumerate(jobs):
        if job.planner == "random":
            randoms[i] = RandomPlanner()
            randoms[i].reset(job.seed)
    history: list[list[list[Any]]] = [[] for _ in range(n)]
    spent = np.zeros(n)
    stopped = np.zeros(n, dtype=bool)
    while True:
        deciding = np.flatnonzero((state.outcome == RUNNING) & ~stopped)
        if options.max_decisions is not None:
            over = [i for i in deciding if len(history[i]) >= options.max_decisions]
            stopped[over] = True
            deciding = np.array([i for i in deciding if not stopped[i]], dtype=np.int64)
        if deciding.size == 0:
            break
        started = time.perf_counter()
        sub = state.take(deciding)
        legal = legal_mask(sub, geo)
        state.covered[deciding] = sub.covered
        searched = region_done(sub, geo)
        heuristic = heuristic_actions(sub, legal, geo)
        for k, i in enumerate(deciding):
            if i in randoms:
                labels = ordered_labels(legal[k], searched[k])
                joint = randoms[i].act(None, {agent: labels for agent in AGENTS})
                codes = [ACTION_CODE[joint[a]] for a in AGENTS]
            else:
                codes = [int(c) for c in heuristic[k]]
            state.actions[i] = codes
            history[i].append([int(state.tick[i]), *(ACTION_LABELS[c] for c in codes)])
        spent[deciding] += (time.perf_counter() - started) / deciding.size
        run_until_decision(state, cfg, geo, active=~stopped)
    records = []
    for i, job in enumerate(jobs):
        decisions = len(history[i])
        record = {
            "planner": job.planner,
            "episode": job.episode,
            "seed": job.seed,
            "outcome": ERROR_OUTCOME if stopped[i] else OUTCOME_NAMES[int(state.outcome[i])],
            "decisions": decisions,
            "ticks": int(state.tick[i]),
            "llm": {},
            "decision_s": round(float(spent[i] / decisions), 6) if decisions else 0.0,
            "actions": history[i],
        }
        if stopped[i]:
            record["error"] = f"stopped after --max-decisions {options.max_decisions}"
        records.append(record)
    return records
