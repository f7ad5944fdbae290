"""`game-rollout`: the no-LLM reference planner, payoffs from simulated rollouts over beliefs.

At each decision it builds the two-player team game the LLM planners build, but scores each
joint action by simulation instead of by a language model. The planner sees only what has been
perceived, so each joint action is played on `samples` sampled houses that agree with everything
known (`transport_belief.sample_world`: explored rooms' contents exact, unseen targets and
containers drawn over the unexplored rooms from the task's prior), the `heuristic` policy then
plays both agents to the end, and the payoff is the mean over the samples of

    delivered targets at the end − (frame of the last delivery) / (10 · max_frames)

(more targets first; among equal counts, sooner). The same sampled houses score every joint
action of a decision (common random numbers), drawn from a generator seeded by the episode seed
and the decision count, so a run is deterministic under its seed. The team optimum of that
table is executed; exact ties, and gains below `margin`, go to the heuristic's own joint action.
To stay under the per-decision budget each idle agent's options are pruned to the `width` most
promising ones (the heuristic's choice always among them).

`oracle=True` restores the former look-ahead on the true house (one rollout per joint action,
including objects not yet revealed): a reference bound, not a fair competitor, never the default.
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Mapping, Sequence
from typing import Any

from gamellm.envs.transport import Action, TransportEnv
from gamellm.planners.base import JointAction
from gamellm.planners.transport_belief import object_rooms, sample_world
from gamellm.planners.transport_heuristic import CONTINUE_ACTION, heuristic_actions, run_heuristic


def rollout_value(env: TransportEnv, joint: Sequence[Action]) -> float:
    """Team payoff of playing `joint` now and the heuristic afterwards on `env` as it is."""
    sim = env.clone()
    sim.step_actions(joint)
    run_heuristic(sim)
    return sim.delivered - sim.finish_frame / (10.0 * sim.frames_model.max_frames)


def expected_value(worlds: Sequence[TransportEnv], joint: Sequence[Action]) -> float:
    """Mean rollout payoff of `joint` over sampled houses."""
    return sum(rollout_value(w, joint) for w in worlds) / len(worlds)


def _priority(env: TransportEnv, k: int, act: Action) -> float:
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


def candidate_actions(env: TransportEnv, k: int, preferred: Action, width: int) -> list[Action]:
    """The heuristic's choice plus the `width - 1` best-ranked other legal options."""
    legal = env.legal(k)
    rest = sorted((act for act in legal if act != preferred), key=lambda a: _priority(env, k, a))
    return [preferred, *rest[: max(0, width - 1)]]


class TransportRolloutPlanner:
    """Team optimum of a rollout-scored joint-action table over sampled houses (deterministic)."""

    name = "game-rollout"

    def __init__(
        self, width: int = 6, samples: int = 32, margin: float = 0.0, oracle: bool = False
    ) -> None:
        if samples < 1:
            raise ValueError(f"samples: expected at least 1, got {samples}")
        self.width = width
        self.samples = samples
        self.margin = margin
        self.oracle = oracle
        self.seed = 0
        self.decisions = 0
        self.last_table: dict[str, Any] | None = None

    def reset(self, seed: int) -> None:
        self.seed = seed
        self.decisions = 0

    def worlds(self, env: TransportEnv) -> list[TransportEnv]:
        """The houses this decision's rollouts run on (the true one only when `oracle`)."""
        if self.oracle:
            return [env]
        if not object_rooms(env, containers=False):  # every room seen: nothing left to sample
            return [env]
        rng = random.Random(f"game-rollout/{self.seed}/{self.decisions}")
        return [sample_world(env, rng) for _ in range(self.samples)]

    def choose(self, env: TransportEnv) -> list[Action]:
        """The executed joint action (internal form)."""
        base = heuristic_actions(env)
        per_agent = [
            candidate_actions(env, k, base[k], self.width) if env.idle(k) else [CONTINUE_ACTION]
            for k in range(env.n_agents)
        ]
        worlds = self.worlds(env)
        self.decisions += 1
        base_value = expected_value(worlds, base)
        best, best_value = list(base), base_value
        scored = 1
        for joint in itertools.product(*per_agent):
            joint_list = list(joint)
            if joint_list == base:
                continue
            value = expected_value(worlds, joint_list)
            scored += 1
            if value > best_value + 1e-12 and value > base_value + self.margin:
                best, best_value = joint_list, value
        self.last_table = {
            "joint_actions": scored,
            "samples": len(worlds),
            "value": best_value,
            "heuristic_value": base_value,
        }
        return best

    def act(self, observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> JointAction:
        env: TransportEnv = observation
        chosen = self.choose(env)
        return {
            name: env.label(act)
            for name, act in zip(env.possible_agents, chosen, strict=True)
            if name in legal_actions
        }
