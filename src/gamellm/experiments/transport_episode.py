"""Run one transport episode with one planner and return its record (a JSON-friendly dict).

The loop is the paper's: while the episode runs, the planner sees the simulator (its perception
text comes from `TransportEnv.describe`) and every agent's legal options, and returns one option
per agent; the simulator runs to the next decision. A planner's answer that is not one of the
legal options is a bug in that planner and ends the episode as an error — it is never replaced
by another action. A planner that cannot reach a decision (the model never gave a valid answer,
the call budget ran out) raises a `GameLLMError`; the episode then ends with outcome `error`
and keeps what was delivered before (a spent `--max-calls` budget is re-raised: it stops the
run).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from gamellm.envs.transport import TransportEnv
from gamellm.envs.transport_episodes import Layout
from gamellm.envs.transport_frames import DEFAULT_FRAMES, FramesModel
from gamellm.errors import GameLLMError
from gamellm.llm import CallBudgetExceeded
from gamellm.planners.base import Planner

SINGLE_AGENT_PLANNERS = ("single",)


def agents_for(planner_name: str) -> int:
    """One agent for `single`, two for every other planner."""
    return 1 if planner_name in SINGLE_AGENT_PLANNERS else 2


def run_transport_episode(
    layout: Layout,
    planner: Planner,
    *,
    episode: int,
    seed: int,
    n_agents: int = 2,
    frames: FramesModel = DEFAULT_FRAMES,
    max_decisions: int | None = None,
    on_decision: Callable[[TransportEnv, dict[str, str]], None] | None = None,
) -> dict[str, Any]:
    """Play `layout` to its end (or `max_decisions`) and return the episode record."""
    env = TransportEnv(layout, n_agents, frames)
    env.reset(seed)
    planner.reset(seed)
    decisions = 0
    outcome = "done"
    message = ""
    think_s = 0.0
    trace: list[dict[str, Any]] = []
    while not env.done:
        if max_decisions is not None and decisions >= max_decisions:
            outcome = "capped"
            message = f"stopped after {max_decisions} decisions"
            break
        legal = env.legal_actions()
        t0 = time.perf_counter()
        try:
            joint = planner.act(env, legal)
        except CallBudgetExceeded:
            raise  # --max-calls: the harness stops the whole run cleanly
        except GameLLMError as exc:
            outcome, message = "error", f"decision {decisions}: {exc}"
            think_s += time.perf_counter() - t0
            break
        think_s += time.perf_counter() - t0
        bad = [n for n in env.possible_agents if joint.get(n) not in legal[n]]
        if bad:
            outcome = "error"
            message = (
                f"decision {decisions}: planner {planner.name} returned an illegal action for "
                + ", ".join(f"{n} ({joint.get(n)!r})" for n in bad)
            )
            break
        trace.append({"frame": env.frame, "joint": dict(joint)})
        env.step(joint)
        decisions += 1
        if on_decision is not None:
            on_decision(env, dict(joint))
    return {
        "episode": episode,
        "seed": seed,
        "layout": layout.name,
        "planner": planner.name,
        "agents": n_agents,
        "outcome": outcome,
        "message": message,
        "delivered": env.delivered,
        "targets": env.n_targets,
        "transport_rate": env.transport_rate,
        "frames": env.frame,
        "decisions": decisions,
        "decision_s": think_s / decisions if decisions else 0.0,
        "deliveries": delivery_curve(env),
        "trace": trace,
    }


def delivery_curve(env: TransportEnv) -> list[list[int]]:
    """[frame, delivered so far] at the start and after every delivery (for plots)."""
    curve = [[0, 0]]
    total = 0
    for frame, _, _, outcome in env.history:
        if outcome.startswith("delivered ") and outcome != "delivered 0":
            total += int(outcome.split()[1])
            curve.append([frame, total])
    return curve
