"""`game-rollout`: the no-LLM reference planner, payoffs from simulated rollouts over beliefs.

At each decision it builds the N-player team game the LLM planners build (two players in the
paper's task; `--agents` 3 or 4), but scores each joint action by simulation instead of by a
language model. It is given the team's observation, so each joint action is played on `samples`
sampled houses that agree with everything known (`belief.sample_world`), the `heuristic` policy
then plays every agent to the end, and the payoff is the mean over the samples of

    delivered targets at the end − (frame of the last delivery) / (10 · max_frames)

(more targets first; among equal counts, sooner). The same sampled houses score every joint
action of a decision (common random numbers), drawn from a generator seeded by the episode seed
and the decision count, so a run is deterministic under its seed. The team optimum of that table
is executed; exact ties, and gains below `margin`, go to the heuristic's own joint action. To
stay under the per-decision budget each idle agent's options are pruned to the `width` most
promising ones (the heuristic's choice always among them).

Search. When the candidates' joint actions number at most `exact_limit` (36: every two-agent
decision, and a larger team's decisions where at most two agents are idle) every one is scored
and the table's optimum taken (exact). Beyond that (three or four idle agents: 6^3 = 216 or
6^4 = 1296 joint actions, e.g. the first decision of a team of three took 12 s exact on one core
against 1.4 s) it runs coordinate ascent from the heuristic's joint action: each agent in turn
switches to its best candidate with the others' actions held, while that beats the current joint
action, for at most `rounds` rounds or until no agent changes. That is a local optimum (no one
agent can improve it alone), not the table's optimum; `last_table["search"]` says which ran.

The reference values of the decision banks, the probe and `game-noisy`
(`TransportTask.reference_table`, `reference_values`) use the same belief samples and the same
rollouts, but score every joint action of the legal labels (no pruning, no margin, nothing tied
to the heuristic's choice) by the transport rate at the end (delivered / targets, 0..1, no time
term); when nothing that matters is unseen (`nothing_unseen`) the one known world is exact.

`OracleRolloutPlanner` (`oracle`) is the same planner in the episode of an omniscient team
(`TransportEnv(full_information=True)`: every object is known from the start, so its one
rollout world is the true house): a reference for what the team could reach in this
simulator, not a fair competitor.
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Sequence
from typing import Any

import numpy as np

from gamellm.planners.base import JointAction, LegalActions
from gamellm.planners.reference import ReferenceTable, mean_and_stderr
from gamellm.tasks.transport.belief import object_rooms, sample_world
from gamellm.tasks.transport.heuristic import CONTINUE_ACTION, heuristic_actions, run_heuristic
from gamellm.tasks.transport.observation import TransportObservation, known_world
from gamellm.tasks.transport.world import Action, TransportWorld


def play_out(env: TransportWorld, joint: Sequence[Action]) -> TransportWorld:
    """A copy of `env` after playing `joint` now and the heuristic to the end."""
    sim = env.clone()
    sim.step_actions(joint)
    run_heuristic(sim)
    return sim


def _played(env: TransportWorld, joint: Sequence[Action]) -> TransportWorld:
    """`play_out` on a copy that records no history or viewpoints: the same play, for callers
    that read only the outcome."""
    sim = env.clone(record=False)
    sim.step_actions(joint)
    run_heuristic(sim)
    return sim


def rollout_value(env: TransportWorld, joint: Sequence[Action]) -> float:
    """Team payoff of playing `joint` now and the heuristic afterwards on `env` as it is."""
    sim = _played(env, joint)
    return sim.delivered - sim.finish_frame / (10.0 * sim.frames_model.max_frames)


def rollout_rate(env: TransportWorld, joint: Sequence[Action]) -> float:
    """Transport rate (delivered / targets, 0..1) at the end of the same rollout: the outcome
    of a reference value, with no time term."""
    return _played(env, joint).transport_rate


def expected_value(worlds: Sequence[TransportWorld], joint: Sequence[Action]) -> float:
    """Mean rollout payoff of `joint` over sampled houses."""
    return sum(rollout_value(w, joint) for w in worlds) / len(worlds)


def _priority(env: TransportWorld, k: int, act: Action) -> float:
    """Cheap ranking of an option for pruning: frames to reach what it is about (lower first)."""
    a = env.agents[k]
    kind, x, _ = act
    if kind == "put":
        return -2.0
    if kind == "transport":
        return -1.0 if len(a.held) >= 2 else 1e4
    if kind == "explore":
        return 0.0
    p = env.items[x].pos if kind == "grasp" else env.layout.rooms[x].centre
    return math.hypot(p[0] - a.pos[0], p[1] - a.pos[1])


def candidate_actions(env: TransportWorld, k: int, preferred: Action, width: int) -> list[Action]:
    """The heuristic's choice plus the `width - 1` best-ranked other legal options."""
    legal = env.legal(k)
    rest = sorted((act for act in legal if act != preferred), key=lambda a: _priority(env, k, a))
    return [preferred, *rest[: max(0, width - 1)]]


DEFAULT_SAMPLES = 32  # sampled houses per decision: `gamellm transport --samples`
#: game-rollout enumerates every joint action of the candidates when they number at most this
#: (two deciding agents of `width` 6: every two-agent decision), else it ascends (teams of three
#: and four; see the module docstring)
EXACT_LIMIT = 36
ASCENT_ROUNDS = 3  # coordinate ascent: at most this many rounds over the agents


def nothing_unseen(obs: TransportObservation) -> bool:
    """Whether nothing that matters is left to sample: an omniscient team, every target seen,
    or no room where an unseen target could lie (the known world is then the only one)."""
    unseen = obs.house.n_targets - sum(1 for it in obs.items if it.target)
    return obs.full_information or not unseen or not object_rooms(obs, containers=False)


def belief_worlds(
    obs: TransportObservation, samples: int, rng: random.Random
) -> list[TransportWorld]:
    """`samples` houses drawn from the belief (`sample_world`), or the one known world when
    nothing that matters is unseen (`nothing_unseen`)."""
    if nothing_unseen(obs):
        return [known_world(obs)]
    return [sample_world(obs, rng) for _ in range(samples)]


def joint_options(
    world: TransportWorld, legal_actions: LegalActions
) -> tuple[tuple[str, ...], list[list[Action]]]:
    """The deciding agents (in the world's order) and, for every agent of the world, the internal
    actions of the given labels in their order; an agent without labels (not deciding now) must
    be busy and continues."""
    unknown = sorted(set(legal_actions) - set(world.possible_agents))
    if unknown:
        raise ValueError(f"legal actions for {unknown[0]!r}, who is not in this house")
    agents = tuple(name for name in world.possible_agents if name in legal_actions)
    per_agent: list[list[Action]] = []
    for k, name in enumerate(world.possible_agents):
        if name not in legal_actions:
            if world.idle(k):
                raise ValueError(f"{name} is idle but has no legal actions")
            per_agent.append([CONTINUE_ACTION])
            continue
        by_label = {world.label(act): act for act in world.legal(k)}
        missing = [label for label in legal_actions[name] if label not in by_label]
        if missing:
            raise ValueError(f"{name}: {missing[0]!r} is not legal now")
        per_agent.append([by_label[label] for label in legal_actions[name]])
    return agents, per_agent


def joint_rates(
    worlds: Sequence[TransportWorld], per_agent: Sequence[Sequence[Action]]
) -> np.ndarray:
    """(options of agent 0, options of agent 1, ..., len(worlds)) transport rates: every joint
    action of `per_agent` played then the heuristic, on every world (common random numbers).
    Agents with one option (busy) keep their axis of size 1."""
    shape = tuple(len(options) for options in per_agent)
    out = np.empty((*shape, len(worlds)))
    for cell in itertools.product(*(range(n) for n in shape)):
        joint = [per_agent[k][i] for k, i in enumerate(cell)]
        out[cell] = [rollout_rate(w, joint) for w in worlds]
    return out


def reference_rng(seed: int | Sequence[int]) -> random.Random:
    """The belief sampler of a reference table, from its seed (deterministic)."""
    key = "/".join(str(int(s)) for s in np.ravel(seed).tolist())
    return random.Random(f"reference/{key}")


def omniscient(world: TransportWorld) -> TransportWorld:
    """A copy of `world` whose team knows every object and counts every room as explored: the
    house of the `oracle`'s episodes (`TransportWorld(full_information=True)`), mid-episode."""
    sim = world.clone()
    sim.full_information = True
    sim.known = [True] * len(sim.items)
    sim.explored = [True] * len(sim.layout.rooms)
    return sim


def reference_values(
    world: TransportWorld, worlds: Sequence[TransportWorld], legal_actions: LegalActions
) -> ReferenceTable:
    """Every joint action of the labels in `legal_actions` (read in `world`) scored on each of
    `worlds` by the transport rate of game-rollout's rollout (the joint action, then the
    heuristic to the end): no pruning, no bonus, no time term. Mean and standard error over the
    worlds; stderr 0 for a single world (exact)."""
    agents, per_agent = joint_options(world, legal_actions)
    shape = tuple(len(legal_actions[a]) for a in agents)
    rates = joint_rates(worlds, per_agent).reshape(*shape, len(worlds))
    value, stderr = mean_and_stderr(rates)
    options = {a: list(legal_actions[a]) for a in agents}
    return ReferenceTable(agents, options, value, stderr, samples=len(worlds))


class TransportRolloutPlanner:
    """Team optimum of a rollout-scored joint-action table over sampled houses (deterministic)."""

    name = "game-rollout"

    def __init__(
        self,
        width: int = 6,
        samples: int = DEFAULT_SAMPLES,
        margin: float = 0.0,
        exact_limit: int = EXACT_LIMIT,
        rounds: int = ASCENT_ROUNDS,
    ) -> None:
        if samples < 1:
            raise ValueError(f"samples: expected at least 1, got {samples}")
        self.width = width
        self.samples = samples
        self.margin = margin
        self.exact_limit = exact_limit
        self.rounds = rounds
        self.seed = 0
        self.decisions = 0
        self.last_table: dict[str, Any] | None = None

    def reset(self, seed: int) -> None:
        self.seed = seed
        self.decisions = 0

    def worlds(self, obs: TransportObservation) -> list[TransportWorld]:
        """The houses this decision's rollouts run on."""
        rng = random.Random(f"game-rollout/{self.seed}/{self.decisions}")
        return belief_worlds(obs, self.samples, rng)

    def choose_in(self, world: TransportWorld, worlds: Sequence[TransportWorld]) -> list[Action]:
        """The executed joint action (internal form), chosen in `world` and scored on `worlds`."""
        base = heuristic_actions(world)
        per_agent = [
            candidate_actions(world, k, base[k], self.width) if world.idle(k) else [CONTINUE_ACTION]
            for k in range(world.n_agents)
        ]
        self.decisions += 1
        base_value = expected_value(worlds, base)
        exact = math.prod(len(options) for options in per_agent) <= self.exact_limit
        search = self._enumerate if exact else self._ascend
        best, best_value, scored = search(worlds, per_agent, base, base_value)
        self.last_table = {
            "joint_actions": scored,
            "samples": len(worlds),
            "value": best_value,
            "heuristic_value": base_value,
            "search": "exact" if exact else "coordinate ascent",
        }
        return best

    def _better(self, value: float, best_value: float, base_value: float) -> bool:
        return value > best_value + 1e-12 and value > base_value + self.margin

    def _enumerate(
        self,
        worlds: Sequence[TransportWorld],
        per_agent: Sequence[Sequence[Action]],
        base: list[Action],
        base_value: float,
    ) -> tuple[list[Action], float, int]:
        """The team optimum over every joint action of the candidates (exact)."""
        best, best_value = list(base), base_value
        scored = 1
        for joint in itertools.product(*per_agent):
            joint_list = list(joint)
            if joint_list == base:
                continue
            value = expected_value(worlds, joint_list)
            scored += 1
            if self._better(value, best_value, base_value):
                best, best_value = joint_list, value
        return best, best_value, scored

    def _ascend(
        self,
        worlds: Sequence[TransportWorld],
        per_agent: Sequence[Sequence[Action]],
        base: list[Action],
        base_value: float,
    ) -> tuple[list[Action], float, int]:
        """Coordinate ascent from the heuristic's joint action: agent by agent (in the world's
        order), the best of its candidates with the others' actions held, kept when it beats
        the current joint action (and the heuristic's by `margin`); rounds until no agent
        changes, at most `rounds`. A local optimum (no single agent can improve it), not the
        table's optimum; every joint action is scored once (cached)."""
        values = {tuple(base): base_value}
        best, best_value = list(base), base_value
        for _ in range(self.rounds):
            changed = False
            for k, options in enumerate(per_agent):
                for act in options:
                    if act == best[k]:
                        continue
                    trial = [*best[:k], act, *best[k + 1 :]]
                    key = tuple(trial)
                    if key not in values:
                        values[key] = expected_value(worlds, trial)
                    if self._better(values[key], best_value, base_value):
                        best, best_value, changed = trial, values[key], True
            if not changed:
                break
        return best, best_value, len(values)

    def choose(self, obs: TransportObservation) -> list[Action]:
        """The executed joint action for an observation (internal form of its known world)."""
        return self.choose_in(known_world(obs), self.worlds(obs))

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        world = known_world(observation)
        chosen = self.choose_in(world, self.worlds(observation))
        return _labels(world, chosen, legal_actions)


class OracleRolloutPlanner(TransportRolloutPlanner):
    """`oracle`: the rollout planner of an omniscient team — run it in a
    `TransportEnv(full_information=True)` episode (the task does), where the observation holds
    every object, so its single rollout world is the true house. A reference, not a competitor."""

    name = "oracle"
    privileged = True  # its episodes give full information (`Task.episode_options`)


def _labels(
    world: TransportWorld, chosen: Sequence[Action], legal_actions: LegalActions
) -> JointAction:
    return {
        name: world.label(act)
        for name, act in zip(world.possible_agents, chosen, strict=True)
        if name in legal_actions
    }
