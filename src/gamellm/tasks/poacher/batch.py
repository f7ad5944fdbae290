"""Many Stop-the-Poacher episodes at once for the cheap planners (random, heuristic).

The simulator is batched; here a chunk of episodes runs as one batch, each episode keeping its
own seed, its own planner object (so the random planner draws exactly as it would alone) and its
own record; the team is the options' (`--team`, 2 to 4 members). The heuristic sees only what
the team knows (`heuristic.known_only`). The records equal those of the per-episode path (only
the wall-clock fields differ); a test checks it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from gamellm.harness.records import CAPPED, EpisodeJob, EpisodeRecord
from gamellm.llm import Usage
from gamellm.planners import RandomPlanner
from gamellm.tasks.poacher.config import ACTION_CODE, ACTION_LABELS, OUTCOME_NAMES, RUNNING
from gamellm.tasks.poacher.dynamics import (
    geometry,
    initial_state,
    legal_mask,
    ordered_labels,
    region_done,
    run_until_decision,
    spawn,
)
from gamellm.tasks.poacher.heuristic import heuristic_actions, known_only
from gamellm.tasks.poacher.options import PoacherOptions

BATCH_PLANNERS = frozenset({"random", "heuristic"})


def run_episodes(
    options: PoacherOptions, jobs: Sequence[EpisodeJob], max_decisions: int | None = None
) -> list[EpisodeRecord]:
    """Records of `jobs` (all planners in BATCH_PLANNERS), simulated as one batch."""
    cfg = options.config
    geo = geometry(cfg)
    agents = options.agents
    responders = np.array([role == "responder" for role in options.roles])
    starts = [spawn(cfg, np.random.default_rng(job.seed)) for job in jobs]
    state = initial_state(
        cfg,
        geo,
        np.concatenate([r for r, _ in starts]),
        np.concatenate([p for _, p in starts]),
        responders,
    )
    n = len(jobs)
    randoms: dict[int, RandomPlanner] = {}
    for i, job in enumerate(jobs):
        if job.planner == "random":
            randoms[i] = RandomPlanner()
            randoms[i].reset(job.seed)
    history: list[list[list[object]]] = [[] for _ in range(n)]
    spent = np.zeros(n)
    stopped = np.zeros(n, dtype=bool)
    while True:
        deciding = np.flatnonzero((state.outcome == RUNNING) & ~stopped)
        if max_decisions is not None:
            over = [i for i in deciding if len(history[i]) >= max_decisions]
            stopped[over] = True
            deciding = np.array([i for i in deciding if not stopped[i]], dtype=np.int64)
        if deciding.size == 0:
            break
        started = time.perf_counter()
        sub = state.take(deciding)
        legal = legal_mask(sub, geo)
        state.covered[deciding] = sub.covered
        searched = region_done(sub, geo)
        heuristic = heuristic_actions(known_only(sub), legal, geo)
        for k, i in enumerate(deciding.tolist()):
            if i in randoms:
                labels = ordered_labels(legal[k], searched[k])
                joint = randoms[i].act(None, dict.fromkeys(agents, labels))
                codes = [ACTION_CODE[joint[a]] for a in agents]
            else:
                codes = [int(c) for c in heuristic[k]]
            state.actions[i] = codes
            history[i].append([int(state.tick[i]), *(ACTION_LABELS[c] for c in codes)])
        spent[deciding] += (time.perf_counter() - started) / deciding.size
        run_until_decision(state, cfg, geo, active=~stopped)
    records = []
    for i, job in enumerate(jobs):
        decisions = len(history[i])
        record = EpisodeRecord(
            planner=job.planner,
            episode=job.episode,
            seed=job.seed,
            outcome=CAPPED if stopped[i] else OUTCOME_NAMES[int(state.outcome[i])],
            decisions=decisions,
            message=f"stopped after --max-decisions {max_decisions}" if stopped[i] else "",
            llm=Usage(),
            decision_s=float(spent[i] / decisions) if decisions else 0.0,
        )
        record.add_figures({"ticks": int(state.tick[i]), "actions": history[i]})
        records.append(record)
    return records
