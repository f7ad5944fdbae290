"""Game-rollout: payoffs from simulation instead of an LLM — the reference for good payoffs.

At each decision, hidden Rhino/Poacher positions are drawn from the belief (`belief.py`: only
what the team has perceived plus the public model). Joint actions are then rolled out on every
sample — the same batched dynamics as the environment — with the first joint action fixed
until the next decision and then a base policy: the heuristic, except that once both animals are
known each responder secures the Rhino whenever it gets there before the Poacher and chases the
Poacher otherwise (`continuation_actions`). Every joint action sees the same samples (common
random numbers). A joint action's payoff is its success frequency (minus a tiny time penalty
that prefers faster successes, plus a bonus on the heuristic's own joint action, so that ties
and gains within sampling noise fall back to it); re-sweeping searched regions is not
simulated.

How many joint actions are rolled out depends on the team (`--team`): with C candidate actions
per member and N members there are C^N. Up to `MAX_JOINT` (1331 = 11^3: every two- and
three-member decision) all of them are, and the identical-interest `NormalFormGame` is solved
with `gamellm.games.solve` (the exact optimum of the sampled game under the `team` concept).
Above it (four members with more than six candidates each) the planner does coordinate ascent
instead: from the heuristic's joint action, each member in turn switches to its best action
with the others fixed, until a whole round changes nothing (at most `ASCENT_ROUNDS` rounds).
That finds a joint action no single member can improve on the samples — a pure equilibrium of
the sampled identical-interest game, a local team optimum, not necessarily the global one.

In a full-information episode (`PoacherEnv(full_information=True)`, both animals known from the
start) the samples are the true positions and the rollouts exact: that is the `oracle`
reference, which no fair planner can beat (within the same search: for four members the
coordinate ascent's local optimum).
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass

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
    responder_mask,
)
from gamellm.tasks.poacher.dynamics import BatchState, Geometry, geometry, legal_mask, tick
from gamellm.tasks.poacher.heuristic import HeuristicPlanner, heuristic_actions, perceived_by
from gamellm.tasks.poacher.observation import PoacherObservation

HEURISTIC_MARGIN = 4.0  # in samples: another pair must win this many more rollouts
TIME_PENALTY = 1e-4  # per tick, only on successful rollouts: among sure wins, the quicker one
MAX_JOINT = 11**3  # joint actions enumerated exactly; above, coordinate ascent
ASCENT_ROUNDS = 3  # coordinate ascent: rounds over the members at most


def continuation_actions(
    state: BatchState, legal: np.ndarray, geo: Geometry, config: PoacherConfig
) -> np.ndarray:
    """(B, N) rollout base policy: the heuristic, with sharper responders once both are known.

    The heuristic sends each responder to whichever animal is closer; here a responder secures
    the Rhino whenever it gets there before the Poacher does (the Poacher walks straight at it),
    and otherwise chases the Poacher, its only remaining chance. Drones follow the first
    responder.
    """
    actions = heuristic_actions(state, legal, geo)
    both = state.detected[:, RHINO] & state.detected[:, POACHER]
    if both.any():
        cap = config.capture_radius
        team = state.team[both]  # (b, N, 2)
        rhino = state.rhino[both]
        to_rhino = (np.linalg.norm(rhino[:, None, :] - team, axis=2) - cap) / config.team_speed
        poacher_to_rhino = (
            np.linalg.norm(rhino - state.poacher[both], axis=1) - cap
        ) / config.poacher_speed
        choice = np.where(to_rhino < poacher_to_rhino[:, None], GO_RHINO, GO_POACHER)  # (b, N)
        roles = state.responder[both]
        lead = np.argmax(roles, axis=1)[:, None]
        actions[both] = np.where(roles, choice, np.take_along_axis(choice, lead, axis=1))
    return actions


def all_joints(codes: Sequence[int], members: int) -> np.ndarray:
    """(C^N, N) every joint action of `members` agents over `codes`, the last member fastest."""
    return np.array(list(itertools.product(codes, repeat=members)), dtype=np.int64)


def rollout_outcomes(
    obs: PoacherObservation,
    codes: Sequence[int],
    rhino: np.ndarray,
    poacher: np.ndarray,
    smart_continuation: bool = True,
    time_penalty: float = TIME_PENALTY,
    responders: np.ndarray | None = None,
) -> np.ndarray:
    """(len(codes),) * N + (k,) payoff of each first joint action on each of the k samples: 1
    for a success (less `time_penalty` per tick it took), 0 for a poach. `responders` (N,) bool
    gives the members' roles (default: the Responder + Drone team)."""
    responders = _responders(obs, responders)
    joints = all_joints(codes, len(responders))
    out = pair_outcomes(obs, joints, rhino, poacher, smart_continuation, time_penalty, responders)
    return out.reshape((len(codes),) * len(responders) + (rhino.shape[0],))


def _responders(obs: PoacherObservation, responders: np.ndarray | None) -> np.ndarray:
    if responders is None:
        if obs.team.shape[0] != len(AGENTS):
            raise ValueError("a team other than Responder + Drone needs its responder mask")
        return responder_mask(AGENTS)
    return np.asarray(responders, dtype=bool)


def pair_outcomes(
    obs: PoacherObservation,
    pairs: np.ndarray,
    rhino: np.ndarray,
    poacher: np.ndarray,
    smart_continuation: bool = True,
    time_penalty: float = TIME_PENALTY,
    responders: np.ndarray | None = None,
) -> np.ndarray:
    """(P, k) payoff of each first joint action of `pairs` (P, N) on each of the k samples."""
    responders = _responders(obs, responders)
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
    responders: np.ndarray | None = None,
) -> np.ndarray:
    """(len(codes),) * N mean payoff of each first joint action."""
    out = rollout_outcomes(obs, codes, rhino, poacher, smart_continuation, responders=responders)
    return out.mean(axis=-1)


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
    obs: PoacherObservation,
    labels: Sequence[str],
    rhino: np.ndarray,
    poacher: np.ndarray,
    responders: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Mean success and its standard error of every joint action of `labels` (each member
    choosing among them; `responders` gives the roles) over the given hidden positions, with
    the rollouts' continuation and no bonus or time term: arrays of shape (len(labels),) * N.

    Every joint action is rolled out on the first samples (the same ones: common random
    numbers); one whose standard error is still above `STOP_STDERR` gets the next samples, up
    to all. Every cell is computed, however many: 11^3 = 1331 for three members, 11^4 = 14641
    for four (give such tables few samples).
    """
    responders = _responders(obs, responders)
    codes = [ACTION_LABELS.index(label) for label in labels]
    pairs = all_joints(codes, len(responders))
    k = rhino.shape[0]
    total, squares, count = np.zeros(len(pairs)), np.zeros(len(pairs)), np.zeros(len(pairs))
    active = np.arange(len(pairs))
    start = 0
    for stop in (*(s for s in REFERENCE_STAGES if s < k), k):
        outcomes = pair_outcomes(
            obs,
            pairs[active],
            rhino[start:stop],
            poacher[start:stop],
            time_penalty=0.0,
            responders=responders,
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
    shape = (len(codes),) * len(responders)
    return mean.reshape(shape), stderr.reshape(shape)


def _mean_and_stderr(
    total: np.ndarray, squares: np.ndarray, count: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    mean = total / count
    if count.min() < 2:
        return mean, np.zeros_like(mean)
    variance = np.maximum(squares - count * mean * mean, 0.0) / (count - 1)
    return mean, np.sqrt(variance / count)


@dataclass(frozen=True)
class _Decision:
    """One game-rollout decision: what the team knows, the candidates, the heuristic's joint
    action with its tie-breaking bonus, the hidden positions sampled and who the responders are."""

    observation: PoacherObservation
    agents: tuple[str, ...]
    candidates: list[str]
    base: JointAction
    bonus: float
    rhino: np.ndarray
    poacher: np.ndarray
    responders: np.ndarray


class RolloutPlanner:
    """`game-rollout`: simulated payoffs for every joint action, solved as a normal-form game
    (coordinate ascent from the heuristic's joint action above `max_joint` joint actions)."""

    name = "game-rollout"

    def __init__(
        self,
        samples: int = 16,
        concept: str = "team",
        heuristic_margin: float = HEURISTIC_MARGIN,
        smart_continuation: bool = True,
        max_joint: int = MAX_JOINT,
    ) -> None:
        self.samples = samples
        self.smart_continuation = smart_continuation
        self.heuristic_margin = heuristic_margin
        self.concept = concept
        self.max_joint = max_joint
        self._rng = np.random.default_rng(0)
        self.decision_seconds: list[float] = []
        self.fallbacks = 0
        self.ascents = 0  # decisions taken by coordinate ascent

    def reset(self, seed: int) -> None:
        self._rng = np.random.default_rng([seed, 0xA11])
        self.decision_seconds = []
        self.fallbacks = 0
        self.ascents = 0

    def act(self, observation: PoacherObservation, legal_actions: LegalActions) -> JointAction:
        started = time.perf_counter()
        agents = tuple(legal_actions)
        labels = list(legal_actions[agents[0]])
        if any(list(legal_actions[a]) != labels for a in agents):
            raise RunError("game-rollout assumes every agent shares one action list")
        rhino, poacher = sample_hidden(observation, self._rng, self.samples)
        base = HeuristicPlanner().act(observation, legal_actions)
        if rhino.shape[0] == 0:  # nothing consistent found (vanishingly rare): be the heuristic
            self.fallbacks += 1
            action = base
        else:
            # Re-sweeping a searched region is never worth simulating; keep it only if needed.
            useful = [lab for lab in labels if lab.split()[-1] not in observation.searched]
            candidates = useful or labels
            # Ties, and gains smaller than the margin (sampling noise: the best of many noisy
            # estimates is biased upwards), go to the heuristic's joint action.
            # With both animals known the rollouts are exact: no margin then.
            exact = observation.rhino is not None and observation.poacher is not None
            bonus = 1e-6 + (0.0 if exact else self.heuristic_margin / rhino.shape[0])
            responders = responder_mask(agents)
            decision = _Decision(
                observation, agents, candidates, base, bonus, rhino, poacher, responders
            )
            if len(candidates) ** len(agents) <= self.max_joint:
                action = self._solve(decision)
            else:
                self.ascents += 1
                action = self._ascend(decision)
        self.decision_seconds.append(time.perf_counter() - started)
        return action

    def _solve(self, d: _Decision) -> JointAction:
        """Every joint action rolled out; the normal-form game solved under the concept."""
        observation, agents, candidates, base = d.observation, d.agents, d.candidates, d.base
        bonus, rhino, poacher, responders = d.bonus, d.rhino, d.poacher, d.responders
        codes = [ACTION_LABELS.index(lab) for lab in candidates]
        values = rollout_values(
            observation, codes, rhino, poacher, self.smart_continuation, responders
        )
        values[tuple(candidates.index(base[a]) for a in agents)] += bonus
        game = NormalFormGame(
            agents,
            [candidates] * len(agents),
            np.stack([values] * len(agents)),
            name="rollout",
        )
        result = solve(game, concept=self.concept)
        joint = result.joint_action()
        if not result.success or joint is None:
            raise RunError(
                f"game-rollout: solver found no {self.concept} solution: {result.message}"
            )
        return dict(joint)

    def _ascend(self, d: _Decision) -> JointAction:
        """Coordinate ascent over the joint action from the heuristic's (module docstring)."""
        observation, agents, candidates, base = d.observation, d.agents, d.candidates, d.base
        bonus, rhino, poacher, responders = d.bonus, d.rhino, d.poacher, d.responders
        codes = [ACTION_LABELS.index(lab) for lab in candidates]
        start = tuple(ACTION_LABELS.index(base[a]) for a in agents)
        current = start
        known: dict[tuple[int, ...], float] = {}

        def evaluate(joints: list[tuple[int, ...]]) -> None:
            fresh = [j for j in dict.fromkeys(joints) if j not in known]
            if not fresh:
                return
            out = pair_outcomes(
                observation,
                np.array(fresh, dtype=np.int64),
                rhino,
                poacher,
                self.smart_continuation,
                responders=responders,
            ).mean(axis=1)
            for joint, value in zip(fresh, out, strict=True):
                known[joint] = float(value) + (bonus if joint == start else 0.0)

        for _ in range(ASCENT_ROUNDS):
            changed = False
            for i in range(len(agents)):
                options = [(*current[:i], c, *current[i + 1 :]) for c in codes]
                evaluate([current, *options])
                best = max(options, key=lambda j: known[j])
                if known[best] > known[current]:
                    current, changed = best, True
            if not changed:
                break
        return {agent: ACTION_LABELS[code] for agent, code in zip(agents, current, strict=True)}


class OracleRolloutPlanner(RolloutPlanner):
    """`oracle`: the rollout planner of an omniscient team (`PoacherEnv(full_information=True)`:
    both animals are known from the first tick, so every rollout is exact). A reference for
    what any planner could reach in this simulator, not a competitor."""

    name = "oracle"
    privileged = True  # its episodes give full information (`Task.episode_options`)
