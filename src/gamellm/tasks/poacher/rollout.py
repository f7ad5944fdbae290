"""Game-rollout: payoffs from simulation instead of an LLM — the reference for good payoffs.

At each decision, hidden Rhino/Poacher positions are drawn from the belief (`belief.py`: only
what the team has perceived plus the public model). Every joint action is then rolled out on
every sample — the same batched dynamics as the environment — with the first action pair fixed
until the next decision and then a base policy: the heuristic, except that once both animals are
known the Responder secures the Rhino whenever it gets there before the Poacher and chases the
Poacher otherwise (`continuation_actions`). Every pair sees the same samples (common random
numbers). A pair's payoff is its success frequency (minus a tiny time penalty that prefers faster
successes, plus a bonus on the heuristic's own pair, so that ties and gains within sampling noise
fall back to it); re-sweeping searched regions is not simulated. The identical-interest
`NormalFormGame` is solved with `gamellm.games.solve`.

In a full-information episode (`PoacherEnv(full_information=True)`, both animals known from the
start) the samples are the true positions and the rollouts exact: that is the `oracle`
reference, which no fair planner can beat.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from gamellm.errors import RunError
from gamellm.games import NormalFormGame, solve
from gamellm.planners.base import JointAction, LegalActions
from gamellm.tasks.poacher.belief import sample_hidden
from gamellm.tasks.poacher.config import (
    ACTION_LABELS,
    AGENTS,
    GO_POACHER,
    GO_RHINO,
    POACHED,
    POACHER,
    RHINO,
    RUNNING,
    PoacherConfig,
)
from gamellm.tasks.poacher.dynamics import BatchState, Geometry, geometry, legal_mask, tick
from gamellm.tasks.poacher.heuristic import HeuristicPlanner, heuristic_actions, perceived_by
from gamellm.tasks.poacher.observation import PoacherObservation

HEURISTIC_MARGIN = 4.0  # in samples: another pair must win this many more rollouts
TIME_PENALTY = 1e-4  # per tick, only on successful rollouts: among sure wins, the quicker one


def continuation_actions(
    state: BatchState, legal: np.ndarray, geo: Geometry, config: PoacherConfig
) -> np.ndarray:
    """(B, 2) rollout base policy: the heuristic, with a sharper Responder once both are known.

    The heuristic sends the Responder to whichever animal is closer; here it secures the Rhino
    whenever it gets there before the Poacher does (the Poacher walks straight at it), and
    otherwise chases the Poacher, its only remaining chance. The Drone follows the Responder.
    """
    actions = heuristic_actions(state, legal, geo)
    both = state.detected[:, RHINO] & state.detected[:, POACHER]
    if both.any():
        cap = config.capture_radius
        responder = state.team[both, 0, :]
        rhino = state.rhino[both]
        to_rhino = (np.linalg.norm(rhino - responder, axis=1) - cap) / config.team_speed
        poacher_to_rhino = (
            np.linalg.norm(rhino - state.poacher[both], axis=1) - cap
        ) / config.poacher_speed
        actions[both] = np.where(to_rhino < poacher_to_rhino, GO_RHINO, GO_POACHER)[:, None]
    return actions


def rollout_outcomes(
    obs: PoacherObservation,
    codes: Sequence[int],
    rhino: np.ndarray,
    poacher: np.ndarray,
    smart_continuation: bool = True,
    time_penalty: float = TIME_PENALTY,
) -> np.ndarray:
    """(len(codes), len(codes), k) payoff of each (Responder, Drone) first action pair on each
    of the k samples: 1 for a success (less `time_penalty` per tick it took), 0 for a poach."""
    pairs = np.array([(a, b) for a in codes for b in codes], dtype=np.int64)  # (P, 2)
    out = pair_outcomes(obs, pairs, rhino, poacher, smart_continuation, time_penalty)
    return out.reshape(len(codes), len(codes), rhino.shape[0])


def pair_outcomes(
    obs: PoacherObservation,
    pairs: np.ndarray,
    rhino: np.ndarray,
    poacher: np.ndarray,
    smart_continuation: bool = True,
    time_penalty: float = TIME_PENALTY,
) -> np.ndarray:
    """(P, k) payoff of each first action pair of `pairs` (P, 2) on each of the k samples."""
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
    )
    payoff = np.zeros(n)
    index = np.arange(n)
    steps = 0
    while state.size:
        due = tick(state, cfg, geo)
        if due.any():
            at = np.flatnonzero(due)
            sub = state.take(at)
            legal = legal_mask(sub, geo)
            state.covered[at] = sub.covered
            if smart_continuation:
                state.actions[at] = continuation_actions(sub, legal, geo, cfg)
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


def rollout_values(
    obs: PoacherObservation,
    codes: Sequence[int],
    rhino: np.ndarray,
    poacher: np.ndarray,
    smart_continuation: bool = True,
) -> np.ndarray:
    """(len(codes), len(codes)) mean payoff of each (Responder, Drone) first action pair."""
    return rollout_outcomes(obs, codes, rhino, poacher, smart_continuation).mean(axis=2)


def belief_samples(
    obs: PoacherObservation, rng: np.random.Generator, want: int, tries: int = 16
) -> tuple[np.ndarray, np.ndarray]:
    """`want` hidden (rhino, poacher) positions from the belief, fewer only where the belief
    is all but ruled out (one exact sample when both animals are known)."""
    rhinos, poachers = [], []
    for _ in range(tries):
        rhino, poacher = sample_hidden(obs, rng, want)
        if obs.rhino is not None and obs.poacher is not None:
            return rhino, poacher
        rhinos.append(rhino)
        poachers.append(poacher)
        if sum(r.shape[0] for r in rhinos) >= want:
            break
    return np.concatenate(rhinos)[:want], np.concatenate(poachers)[:want]


#: the belief samples a reference value is first estimated on, then grown to where its standard
#: error is still above STOP_STDERR (binary outcomes near 0 or 1 settle early, those near 1/2
#: take every sample)
REFERENCE_STAGES = (160, 320)
STOP_STDERR = 0.018


def reference_outcomes(
    obs: PoacherObservation, labels: Sequence[str], rhino: np.ndarray, poacher: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Mean success and its standard error of every (Responder, Drone) pair of `labels` over
    the given hidden positions, with the rollouts' continuation and no bonus or time term.

    Every pair is rolled out on the first samples (the same ones: common random numbers); a
    pair whose standard error is still above `STOP_STDERR` gets the next samples, up to all.
    """
    codes = [ACTION_LABELS.index(label) for label in labels]
    pairs = np.array([(a, b) for a in codes for b in codes], dtype=np.int64)
    k = rhino.shape[0]
    total, squares, count = np.zeros(len(pairs)), np.zeros(len(pairs)), np.zeros(len(pairs))
    active = np.arange(len(pairs))
    start = 0
    for stop in (*(s for s in REFERENCE_STAGES if s < k), k):
        outcomes = pair_outcomes(
            obs, pairs[active], rhino[start:stop], poacher[start:stop], time_penalty=0.0
        )
        total[active] += outcomes.sum(axis=1)
        squares[active] += (outcomes * outcomes).sum(axis=1)
        count[active] += stop - start
        start = stop
        mean, stderr = _mean_and_stderr(total, squares, count)
        active = active[stderr[active] > STOP_STDERR]
        if not active.size:
            break
    mean, stderr = _mean_and_stderr(total, squares, count)
    size = len(codes)
    return mean.reshape(size, size), stderr.reshape(size, size)


def _mean_and_stderr(
    total: np.ndarray, squares: np.ndarray, count: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    mean = total / count
    if count.min() < 2:
        return mean, np.zeros_like(mean)
    variance = np.maximum(squares - count * mean * mean, 0.0) / (count - 1)
    return mean, np.sqrt(variance / count)


class RolloutPlanner:
    """`game-rollout`: simulated payoffs for every joint action, solved as a normal-form game."""

    name = "game-rollout"

    def __init__(
        self,
        samples: int = 16,
        concept: str = "team",
        heuristic_margin: float = HEURISTIC_MARGIN,
        smart_continuation: bool = True,
    ) -> None:
        self.samples = samples
        self.smart_continuation = smart_continuation
        self.heuristic_margin = heuristic_margin
        self.concept = concept
        self._rng = np.random.default_rng(0)
        self.decision_seconds: list[float] = []
        self.fallbacks = 0

    def reset(self, seed: int) -> None:
        self._rng = np.random.default_rng([seed, 0xA11])
        self.decision_seconds = []
        self.fallbacks = 0

    def act(self, observation: PoacherObservation, legal_actions: LegalActions) -> JointAction:
        started = time.perf_counter()
        labels = list(legal_actions[AGENTS[0]])
        if any(list(legal_actions[a]) != labels for a in AGENTS):
            raise RunError("game-rollout assumes both agents share one action list")
        rhino, poacher = sample_hidden(observation, self._rng, self.samples)
        base = HeuristicPlanner().act(observation, legal_actions)
        if rhino.shape[0] == 0:  # nothing consistent found (vanishingly rare): be the heuristic
            self.fallbacks += 1
            action = base
        else:
            # Re-sweeping a searched region is never worth simulating; keep it only if needed.
            useful = [lab for lab in labels if lab.split()[-1] not in observation.searched]
            candidates = useful or labels
            codes = [ACTION_LABELS.index(lab) for lab in candidates]
            values = rollout_values(observation, codes, rhino, poacher, self.smart_continuation)
            # Ties, and gains smaller than the margin (sampling noise: the best of many noisy
            # estimates is biased upwards), go to the heuristic's pair.
            # With both animals known the rollouts are exact: no margin then.
            exact = observation.rhino is not None and observation.poacher is not None
            bonus = 1e-6 + (0.0 if exact else self.heuristic_margin / rhino.shape[0])
            values[candidates.index(base[AGENTS[0]]), candidates.index(base[AGENTS[1]])] += bonus
            game = NormalFormGame(
                AGENTS, [candidates, candidates], np.stack([values, values]), name="rollout"
            )
            result = solve(game, concept=self.concept)
            joint = result.joint_action()
            if not result.success or joint is None:
                raise RunError(
                    f"game-rollout: solver found no {self.concept} solution: {result.message}"
                )
            action = dict(joint)
        self.decision_seconds.append(time.perf_counter() - started)
        return action


class OracleRolloutPlanner(RolloutPlanner):
    """`oracle`: the rollout planner of an omniscient team (`PoacherEnv(full_information=True)`:
    both animals are known from the first tick, so every rollout is exact). A reference for
    what any planner could reach in this simulator, not a competitor."""

    name = "oracle"
    privileged = True  # its episodes give full information (`Task.episode_options`)
