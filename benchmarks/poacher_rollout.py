"""Stop-the-Poacher's batched simulator against its previous implementation; JSON lines.

The peer is a frozen private copy (below) of the simulator's tick as it was before the chunked
rewrite of `tasks/poacher/dynamics.py` (`tick`, `perceive`, `_targets`, `region_done`) and of
the rollout loop that drives it (`rollout.pair_outcomes`). Both run in this process on the same
workloads, and every output is compared for equality:

  reference  `rollout.reference_outcomes` (what `game-noisy` and the decision banks call) at
             real decision states of one episode (--seed, default 200000, the heuristic
             playing), on `task.reference_samples` belief samples
  rollout    one `game-rollout` decision (16 samples, every joint action) at the same states

Each line: the workload, `old_ms` / `new_ms` (median of --repeat runs), `ratio` (old/new) and
`equal`. The tests import the frozen copy (`old_tick`, `old_pair_outcomes`, ...) to check the
simulator against it on random batches.

    .venv/bin/python benchmarks/poacher_rollout.py [--repeat 3] [--seed 200000] [--states 3]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import statistics
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from gamellm.tasks.poacher import dynamics, heuristic, rollout
from gamellm.tasks.poacher.config import (
    GO_POACHER,
    GO_RHINO,
    INTERCEPTED,
    POACHED,
    REGIONS,
    RUNNING,
    SECURED,
    PoacherConfig,
)
from gamellm.tasks.poacher.dynamics import BatchState, Geometry, geometry, legal_mask
from gamellm.tasks.poacher.heuristic import heuristic_actions, perceived_by
from gamellm.tasks.poacher.observation import PoacherObservation

# --- the frozen previous implementation (do not edit: it is the reference) ------------------


def old_region_done(state: BatchState, geo: Geometry) -> np.ndarray:
    return np.asarray(state.covered[:, geo.region_cells].all(axis=2))


def old_perceive(state: BatchState, config: PoacherConfig, geo: Geometry) -> np.ndarray:
    r2 = config.perception_radius**2
    dx = geo.axis[None, None, :] - state.team[:, :, 0, None]
    dy = geo.axis[None, None, :] - state.team[:, :, 1, None]
    dx2, dy2 = dx * dx, dy * dy
    for agent in range(dx.shape[1]):
        within = dy2[:, agent, :, None] + dx2[:, agent, None, :] <= r2
        state.covered |= within.reshape(state.size, -1)
    in_view = np.stack(
        [
            _old_norm(state.team - state.rhino[:, None, :]) ** 2 <= r2,
            _old_norm(state.team - state.poacher[:, None, :]) ** 2 <= r2,
        ],
        axis=2,
    )
    new = in_view & ~state.seen_by
    state.seen_by |= in_view
    state.detected |= in_view.any(axis=1)
    return np.asarray(new.any(axis=(1, 2)))


def _old_targets(state: BatchState, geo: Geometry) -> np.ndarray:
    acts = state.actions
    regions = np.where(acts < len(REGIONS), acts, 0)
    cells = geo.region_cells[regions]
    covered = np.take_along_axis(state.covered, cells.reshape(state.size, -1), axis=1)
    covered = covered.reshape(cells.shape)
    cx, cy = geo.centres[:, 0][cells], geo.centres[:, 1][cells]
    dx = cx - state.team[:, :, None, 0]
    dy = cy - state.team[:, :, None, 1]
    d2 = np.where(covered, np.inf, dx * dx + dy * dy)
    nearest = d2.argmin(axis=2)[..., None]
    target = np.concatenate(
        [np.take_along_axis(cx, nearest, axis=2), np.take_along_axis(cy, nearest, axis=2)], axis=2
    )
    searched = np.asarray(covered.all(axis=2))
    target = np.where(searched[..., None], geo.region_centres[regions], target)
    target = np.where((acts == GO_RHINO)[..., None], state.rhino[:, None, :], target)
    return np.where((acts == GO_POACHER)[..., None], state.poacher[:, None, :], target)


def _old_norm(delta: np.ndarray) -> np.ndarray:
    return np.sqrt((delta * delta).sum(axis=-1))


def _old_move(pos: np.ndarray, target: np.ndarray, speed: float) -> np.ndarray:
    delta = target - pos
    scale = np.minimum(1.0, speed / np.maximum(_old_norm(delta), 1e-12))
    return pos + delta * scale[..., None]


def _old_reached(state: BatchState, config: PoacherConfig) -> tuple[np.ndarray, np.ndarray]:
    cap = config.capture_radius
    at_rhino = (_old_norm(state.team - state.rhino[:, None, :]) <= cap) & state.responder
    at_poacher = (_old_norm(state.team - state.poacher[:, None, :]) <= cap) & state.responder
    return at_rhino.any(axis=1), at_poacher.any(axis=1)


def old_tick(
    state: BatchState, config: PoacherConfig, geo: Geometry, active: np.ndarray | None = None
) -> np.ndarray:
    running = state.outcome == RUNNING
    if active is not None:
        running &= active
    if not running.any():
        return np.zeros(state.size, dtype=bool)
    before_done = old_region_done(state, geo)
    target = _old_targets(state, geo)
    state.team = np.where(
        running[:, None, None], _old_move(state.team, target, config.team_speed), state.team
    )
    state.poacher = np.where(
        running[:, None], _old_move(state.poacher, state.rhino, config.poacher_speed), state.poacher
    )
    state.tick = state.tick + running
    new_seen = old_perceive(state, config, geo) & running
    newly_done = old_region_done(state, geo) & ~before_done
    acts = state.actions
    exploring = acts < len(REGIONS)
    region = np.where(exploring, acts, 0)
    rows = np.arange(state.size)[:, None]
    at_centre = _old_norm(state.team - geo.region_centres[region]) < 1e-6
    revisited = exploring & before_done[rows, region] & at_centre
    completed = (newly_done.any(axis=1) | revisited.any(axis=1)) & running

    secured, intercepted = _old_reached(state, config)
    poached = _old_norm(state.poacher - state.rhino) <= config.capture_radius
    outcome = np.where(poached, POACHED, RUNNING)
    outcome = np.where(secured, SECURED, outcome)
    outcome = np.where(intercepted, INTERCEPTED, outcome)
    outcome = np.where((outcome == RUNNING) & (state.tick >= config.max_ticks), POACHED, outcome)
    state.outcome = np.where(running, outcome, state.outcome).astype(np.int8)
    return (new_seen | completed) & (state.outcome == RUNNING)


def old_run_until_decision(
    state: BatchState, config: PoacherConfig, geo: Geometry, active: np.ndarray | None = None
) -> np.ndarray:
    pending = state.outcome == RUNNING
    if active is not None:
        pending &= active
    due = np.zeros(state.size, dtype=bool)
    while pending.any():
        now_due = old_tick(state, config, geo, pending)
        due |= now_due
        pending &= ~now_due & (state.outcome == RUNNING)
    return due


def old_pair_outcomes(
    obs: PoacherObservation,
    pairs: np.ndarray,
    rhino: np.ndarray,
    poacher: np.ndarray,
    smart_continuation: bool = True,
    time_penalty: float = rollout.TIME_PENALTY,
    responders: np.ndarray | None = None,
) -> np.ndarray:
    responders = rollout._responders(obs, responders)
    cfg = obs.config
    geo = geometry(cfg)
    k = rhino.shape[0]
    n = pairs.shape[0] * k
    state = BatchState(
        team=np.repeat(obs.team[None], n, axis=0),
        rhino=np.tile(rhino, (pairs.shape[0], 1)),
        poacher=np.tile(poacher, (pairs.shape[0], 1)),
        covered=np.repeat(obs.covered[None], n, axis=0),
        detected=np.repeat(np.array([[obs.rhino is not None, obs.poacher is not None]]), n, 0),
        seen_by=np.repeat(perceived_by(obs)[None], n, axis=0),
        outcome=np.zeros(n, dtype=np.int8),
        tick=np.full(n, obs.tick, dtype=np.int64),
        actions=np.repeat(pairs, k, axis=0),
        responder=np.repeat(responders[None], n, axis=0),
    )
    payoff = np.zeros(n)
    index = np.arange(n)
    steps = 0
    while state.size:
        due = old_tick(state, cfg, geo)
        if due.any():
            at = np.flatnonzero(due)
            sub = state.take(at)
            legal = legal_mask(sub, geo)
            state.covered[at] = sub.covered
            if smart_continuation:
                state.actions[at] = rollout.continuation_actions(sub, legal, geo, cfg)
            else:
                state.actions[at] = heuristic_actions(sub, legal, geo)
        steps += 1
        if steps % 8 == 0 or not (state.outcome == RUNNING).any():
            ended = state.outcome != RUNNING
            if ended.any():
                win = state.outcome[ended] != POACHED
                elapsed = state.tick[ended] - obs.tick
                payoff[index[ended]] = win * (1.0 - time_penalty * elapsed)
                keep = ~ended
                state, index = state.take(keep), index[keep]
    return payoff.reshape(pairs.shape[0], k)


@contextlib.contextmanager
def peer() -> Iterator[None]:
    """Run the rollout code with the frozen simulator (and its region test in the heuristic and
    the legal mask) in place of today's."""
    swaps = [
        (rollout, "pair_outcomes", old_pair_outcomes),
        (dynamics, "region_done", old_region_done),
        (heuristic, "region_done", old_region_done),
    ]
    saved = [(module, name, getattr(module, name)) for module, name, _ in swaps]
    try:
        for module, name, value in swaps:
            setattr(module, name, value)
        yield
    finally:
        for module, name, value in saved:
            setattr(module, name, value)


# --- the workloads ---------------------------------------------------------------------------


def emit(obj: dict[str, Any]) -> None:
    print(json.dumps(obj), flush=True)


def decision_states(seed: int, count: int) -> list[tuple[PoacherObservation, dict[str, list[str]]]]:
    """The first `count` decisions (observation, legal actions) of the heuristic's episode."""
    from gamellm.tasks.poacher.env import PoacherEnv
    from gamellm.tasks.poacher.heuristic import HeuristicPlanner

    env = PoacherEnv()
    observations, infos = env.reset(seed=seed)
    planner = HeuristicPlanner()
    states: list[tuple[PoacherObservation, dict[str, list[str]]]] = []
    while env.agents and len(states) < count:
        legal = {agent: infos[agent]["legal_actions"] for agent in env.agents}
        obs = observations[env.agents[0]]
        states.append((obs, legal))
        observations, _, _, _, infos = env.step(planner.act(obs, legal))
    return states


def timed(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """Median milliseconds of `repeat` calls, and the last result."""
    times, result = [], None
    for _ in range(repeat):
        started = time.perf_counter()
        result = fn()
        times.append((time.perf_counter() - started) * 1000.0)
    return statistics.median(times), result


def compare(name: str, fn: Callable[[], Any], repeat: int, **fields: Any) -> tuple[float, float]:
    """Time `fn` with the peer and with today's simulator; one line; (old_ms, new_ms)."""
    with peer():
        old_ms, old = timed(fn, repeat)
    new_ms, new = timed(fn, repeat)
    equal = all(np.array_equal(a, b) for a, b in zip(_flat(old), _flat(new), strict=True))
    emit(
        {
            "workload": name,
            **fields,
            "old_ms": round(old_ms, 1),
            "new_ms": round(new_ms, 1),
            "ratio": round(old_ms / new_ms, 2),
            "equal": equal,
        }
    )
    if not equal:
        raise SystemExit(f"{name}: the new simulator's output differs from the peer's")
    return old_ms, new_ms


def _flat(value: Any) -> list[np.ndarray]:
    if isinstance(value, tuple | list):
        return [np.asarray(v) for v in value]
    if isinstance(value, dict):
        return [np.asarray(value[k]) for k in sorted(value)]
    return [np.asarray(value)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=200000)
    parser.add_argument("--states", type=int, default=2, help="decision states of the episode")
    parser.add_argument(
        "--samples", type=int, default=0, help="belief samples (default: the task's, 640)"
    )
    args = parser.parse_args(argv)

    from gamellm.tasks.poacher.config import responder_mask
    from gamellm.tasks.poacher.rollout import RolloutPlanner, belief_samples, reference_outcomes
    from gamellm.tasks.poacher.task import TASK

    totals: dict[str, list[float]] = {}
    for i, (obs, legal) in enumerate(decision_states(args.seed, args.states)):
        agents = tuple(legal)
        labels = list(legal[agents[0]])
        rng = np.random.default_rng([args.seed, i, 0xBA4C])
        rhino, poacher = belief_samples(obs, rng, args.samples or TASK.reference_samples)
        responders = responder_mask(agents)

        def reference(
            obs: PoacherObservation = obs,
            labels: list[str] = labels,
            rhino: np.ndarray = rhino,
            poacher: np.ndarray = poacher,
            responders: np.ndarray = responders,
        ) -> Any:
            return reference_outcomes(obs, labels, rhino, poacher, responders=responders)

        def decide(
            obs: PoacherObservation = obs, legal: dict[str, list[str]] = legal, seed: int = i
        ) -> Any:
            planner = RolloutPlanner()
            planner.reset(args.seed + seed)
            return planner.act(obs, legal)

        workloads = (
            ("reference", reference, int(rhino.shape[0])),
            ("rollout", decide, RolloutPlanner().samples),
        )
        for name, fn, samples in workloads:
            old_ms, new_ms = compare(
                name, fn, args.repeat, seed=args.seed, decision=i, tick=obs.tick, samples=samples
            )
            total = totals.setdefault(name, [0.0, 0.0])
            total[0] += old_ms
            total[1] += new_ms
    for name, (old_ms, new_ms) in totals.items():
        emit(
            {
                "workload": f"{name} total",
                "seed": args.seed,
                "old_ms": round(old_ms, 1),
                "new_ms": round(new_ms, 1),
                "ratio": round(old_ms / new_ms, 2),
            }
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
