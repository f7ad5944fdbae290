"""`game-rollout`: the no-LLM reference planner, payoffs from simulated rollouts.

At each decision it builds the two-player team game the LLM planners build, but scores each
joint action by simulation instead of by a language model: copy the simulator, apply the joint
action, let the `heuristic` policy play both agents to the end of the episode, and score

    payoff = delivered targets at the end − (frame of the last delivery) / (10 · max_frames)

(more targets first; among equal counts, sooner). The team optimum of that payoff table is
executed. Exact ties go to the heuristic's own joint action, so this is a rollout (one step of
policy improvement) of the heuristic: on a deterministic simulator it never does worse than the
heuristic from the same state.

The rollouts use the simulator itself as the model, including objects not yet revealed: an
oracle look-ahead, which is what makes it a reference, not a fair competitor to planners that
only see the perception text. To stay under the per-decision budget each idle agent's options are
pruned to the `width` most promising ones (the heuristic's choice always among them).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from typing import Any

from gamellm.envs.transport import Action, TransportEnv
from gamellm.planners.base import JointAction
from gamellm.planners.transport_heuristic import CONTINUE_ACTION, heuristic_actions, run_heuristic


def rollout_value(env: TransportEnv, joint: Sequence[Action]) -> float:
    """Team payoff of playing `joint` now and the heuristic afterwards (see module docstring)."""
    sim = env.clone()
    sim.step_actions(joint)
    run_heuristic(sim)
    return sim.delivered - sim.finish_frame / (10.0 * sim.frames_model.max_frames)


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
    """Team optimum of a rollout-scored joint-action table (deterministic)."""

    name = "game-rollout"

    def __init__(self, width: int = 6) -> None:
        self.width = width
        self.last_table: dict[str, Any] | None = None

    def reset(self, seed: int) -> None:
        del seed

    def choose(self, env: TransportEnv) -> list[Action]:
        """The executed joint action (internal form)."""
        base = heuristic_actions(env)
        per_agent = [
            candidate_actions(env, k, base[k], self.width) if env.idle(k) else [CONTINUE_ACTION]
            for k in range(env.n_agents)
        ]
        best, best_value = list(base), rollout_value(env, base)
        scored = 1
        for joint in itertools.product(*per_agent):
            joint_list = list(joint)
            if joint_list == base:
                continue
            value = rollout_value(env, joint_list)
            scored += 1
            if value > best_value + 1e-12:
                best, best_value = joint_list, value
        self.last_table = {"joint_actions": scored, "value": best_value}
        return best

    def act(self, observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> JointAction:
        env: TransportEnv = observation
        chosen = self.choose(env)
        return {
            name: env.label(act)
            for name, act in zip(env.possible_agents, chosen, strict=True)
            if name in legal_actions
        }
