"""The household transport task's rollouts against their previous implementation; JSON lines.

The peer is a frozen private copy (below) of the rollout code as it was before the rollout
speed-up: the world's hot methods (`clone`, `step_actions`, `_start`, `_advance`, `_complete`,
`_see`, `unseen_targets`, as `OldWorld`) and the heuristic that drives them (`choose_action`,
`heuristic_actions`, `run_heuristic`) with the rollout entry points over them (`play_out`,
`rollout_rate`, `joint_rates`). Both run in this process on the same workloads, and every
output is compared for equality:

  reference  `joint_rates` over every joint action of the legal labels (what
             `reference_values`, `game-noisy` and the decision banks call) at real decision
             states of one heuristic episode (--seed, default 200000) on generated houses, on
             `task.reference_samples` belief samples
  episode    `run_heuristic` from the start of every test layout

Each line: the workload, `old_ms` / `new_ms` (median of --repeat runs), `ratio` (old/new) and
`equal`. The tests import the frozen copy (`OldWorld`, `old_play_out`, ...) to check the new
code against it.

    PYTHONPATH=src .venv/bin/python benchmarks/transport_rollout.py [--repeat 3] [--states 3]
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from gamellm.tasks.transport import heuristic, rollout
from gamellm.tasks.transport.env import TransportEnv
from gamellm.tasks.transport.houses import generate_layout
from gamellm.tasks.transport.layouts import Layout, Point, object_room_types
from gamellm.tasks.transport.observation import known_world
from gamellm.tasks.transport.task import TASK
from gamellm.tasks.transport.task import test_layouts as layouts
from gamellm.tasks.transport.world import (
    CONTAINER_CAPACITY,
    DELIVERED,
    FLOOR,
    HANDS,
    IN_CONTAINER,
    Action,
    TransportWorld,
)

# --- the frozen previous implementation (do not edit: it is the reference) ------------------


class OldWorld(TransportWorld):
    """`TransportWorld` with its previous hot methods (the state is the same attributes)."""

    def clone(self) -> OldWorld:
        twin = object.__new__(OldWorld)
        twin.layout = self.layout
        twin.frames_model = self.frames_model
        twin.view = self.view
        twin.full_information = self.full_information
        twin.paths = self.paths
        twin.seed = self.seed
        twin.n_agents = self.n_agents
        twin.possible_agents = self.possible_agents
        twin.items = self.items
        twin.n_targets = self.n_targets
        twin._room_index = self._room_index
        twin.item_room = self.item_room
        twin.bed_room = self.bed_room
        twin.frame = self.frame
        twin.loc = list(self.loc)
        twin.known = list(self.known)
        twin.explored = list(self.explored)
        twin.looks = list(self.looks)
        twin.viewpoints = list(self.viewpoints)
        twin.visibility = self.visibility
        twin.contents = {c: list(v) for c, v in self.contents.items()}
        twin.delivered = self.delivered
        twin.finish_frame = self.finish_frame
        twin.history = list(self.history)
        twin.agents = [a.copy() for a in self.agents]
        return twin

    def unseen_targets(self) -> int:
        return sum(1 for i in range(self.n_targets) if not self.known[i])

    def step_actions(self, actions: Sequence[Action]) -> None:
        for k, act in enumerate(actions):
            if act[0] != "continue" and self.agents[k].action is None:
                self._start(k, act)
        self._advance()

    def _start(self, k: int, act: Action) -> None:
        a = self.agents[k]
        fm = self.frames_model
        kind, x, _ = act
        room = self.layout.rooms[a.room]
        if kind == "goto":
            frames = self.travel(a.pos, a.room, self.layout.rooms[x].centre, x)
        elif kind == "explore":
            frames = self.travel(a.pos, a.room, room.centre, a.room) + fm.explore_frames
        elif kind == "grasp":
            frames = self.travel(a.pos, a.room, self.items[x].pos, self.item_room[x])
            frames += fm.grasp_frames
        elif kind == "put":
            frames = fm.put_frames
        elif kind == "transport":
            frames = self.travel(a.pos, a.room, self.layout.bed, self.bed_room)
            frames += fm.drop_frames * len(a.held)
        else:
            raise ValueError(f"unknown action kind {kind!r}")
        a.action = act
        a.finish = self.frame + max(1, frames)
        self.history.append((self.frame, self.possible_agents[k], self.label(act), "started"))

    def _advance(self) -> None:
        busy = [a.finish for a in self.agents if a.action is not None]
        if not busy:
            return
        nxt = min(busy)
        if nxt > self.frames_model.max_frames:
            self.frame = self.frames_model.max_frames
            return
        self.frame = nxt
        for k, a in enumerate(self.agents):
            if a.action is not None and a.finish == nxt:
                self._complete(k)

    def _complete(self, k: int) -> None:
        a = self.agents[k]
        kind, x, y = a.action  # type: ignore[misc]
        label = self.label(a.action)  # type: ignore[arg-type]
        a.action = None
        outcome = "done"
        if kind in ("goto", "grasp", "transport"):
            a.stand = -1
        if kind == "goto":
            a.pos, a.room = self.layout.rooms[x].centre, x
            outcome = self._glance_outcome(self._see(a.room, a.pos, look=False))
        elif kind == "explore":
            a.pos = self.layout.rooms[a.room].centre
            self.explored[a.room] = True
            if a.stand != a.room or not self.looks[a.room]:
                self.looks[a.room] += 1
            a.stand = a.room
            outcome = f"found {self._see(a.room, a.pos, look=True)} objects"
        elif kind == "grasp":
            a.pos, a.room = self.items[x].pos, self.item_room[x]
            seen = self._see(a.room, a.pos, look=False)
            has_container = any(not self.is_target(h) for h in a.held)
            if self.loc[x] != FLOOR:
                outcome = "failed: the object was already taken"
            elif len(a.held) >= HANDS or (not self.is_target(x) and has_container):
                outcome = "failed: no free hand"
            else:
                self.loc[x] = k
                a.held.append(x)
            if seen:
                outcome += f"; saw {seen} object{'s' if seen > 1 else ''}"
        elif kind == "put":
            box = self.contents.setdefault(y, [])
            if x in a.held and y in a.held and len(box) < CONTAINER_CAPACITY:
                a.held.remove(x)
                box.append(x)
                self.loc[x] = IN_CONTAINER + y
            else:
                outcome = "failed"
        elif kind == "transport":
            a.pos, a.room = self.layout.bed, self.bed_room
            before = self.delivered
            for h in a.held:
                for i in [h, *self.contents.get(h, [])]:
                    if self.is_target(i) and self.loc[i] != DELIVERED:
                        self.delivered += 1
                    self.loc[i] = DELIVERED
            a.held.clear()
            outcome = f"delivered {self.delivered - before}"
            if self.delivered > before:
                self.finish_frame = self.frame
        self.history.append((self.frame, self.possible_agents[k], label, outcome))

    def _see(self, room: int, at: Point, look: bool) -> int:
        self.viewpoints.append((room, at[0], at[1]))
        near2 = self.view.near_radius**2
        shown = self.view.seen_after(self.looks[room]) if look else 0.0
        found = 0
        for i, r in enumerate(self.item_room):
            if r != room or self.known[i]:
                continue
            p = self.items[i].pos
            if self.visibility[i] < shown or (p[0] - at[0]) ** 2 + (p[1] - at[1]) ** 2 <= near2:
                self.known[i] = True
                found += 1
        return found


def as_old(world: TransportWorld) -> OldWorld:
    """An `OldWorld` copy of `world` (the same state, run by the previous methods)."""
    return OldWorld.clone(world)  # type: ignore[arg-type]  # it reads only the shared state


def old_claims(act: Action | None) -> tuple[int | None, int | None]:
    if act is None:
        return None, None
    if act[0] == "grasp":
        return act[1], None
    if act[0] in ("goto", "explore"):
        return None, act[1]
    return None, None


def _object_rooms(env: TransportWorld) -> list[int]:
    kinds = object_room_types(env.layout.task)
    return [r for r, room in enumerate(env.layout.rooms) if room.type in kinds]


def old_choose_action(
    env: TransportWorld, k: int, taken_items: set[int], taken_rooms: set[int]
) -> Action:
    a = env.agents[k]
    travel = env.paths.frames
    fm = env.frames_model
    remaining = fm.max_frames - env.frame
    rooms = env.layout.rooms
    bed, bed_room = env.layout.bed, env.bed_room
    held_targets = [h for h in a.held if env.is_target(h)]
    container = next((h for h in a.held if not env.is_target(h)), None)
    inside = len(env.contents.get(container, ())) if container is not None else 0

    if container is not None and held_targets and inside < CONTAINER_CAPACITY:
        return ("put", held_targets[0], container)

    to_bed = travel(a.pos, a.room, bed, bed_room) + fm.drop_frames * len(a.held)
    if a.held and remaining <= to_bed + fm.grasp_frames + 2 * fm.drop_frames:
        return ("transport", 0, 0)

    free_hand = len(a.held) < HANDS
    if free_hand:
        targets: list[tuple[int, int]] = []
        boxes: list[tuple[int, int]] = []
        for i, where in enumerate(env.loc):
            if where != FLOOR or not env.known[i] or i in taken_items:
                continue
            pos, room = env.items[i].pos, env.item_room[i]
            cost = travel(a.pos, a.room, pos, room) + fm.grasp_frames
            back = travel(pos, room, bed, bed_room)
            if cost + back + fm.drop_frames * (len(a.held) + 1) > remaining:
                continue
            (targets if env.is_target(i) else boxes).append((cost, i))
        undelivered_free = sum(
            1 for i in range(env.n_targets) if env.loc[i] == FLOOR and i not in taken_items
        )
        if container is None and boxes and undelivered_free >= 3 and not held_targets:
            box_cost, box = min(boxes)
            near = min(targets)[0] if targets else None
            if near is None or box_cost <= 2 * near + fm.door_frames:
                return ("grasp", box, 0)
        if targets:
            return ("grasp", min(targets)[1], 0)

    if not free_hand:
        return ("transport", 0, 0)

    def affordable(r: int) -> bool:
        centre = rooms[r].centre
        there = travel(a.pos, a.room, centre, r) + fm.explore_frames
        return there + travel(centre, r, bed, bed_room) + fm.grasp_frames < remaining

    candidates = [r for r in _object_rooms(env) if r not in taken_rooms]
    unexplored = [r for r in candidates if not env.explored[r]]
    if held_targets or inside:
        unexplored = [r for r in unexplored if affordable(r)]
    if a.room in unexplored:
        return ("explore", a.room, 0)
    if unexplored:
        nearest = min(unexplored, key=lambda r: travel(a.pos, a.room, rooms[r].centre, r))
        return ("goto", nearest, 0)
    if env.unseen_targets() and not held_targets and not inside:
        searchable = [r for r in candidates if affordable(r)]
        if searchable:
            target = min(
                searchable,
                key=lambda r: (env.looks[r], travel(a.pos, a.room, rooms[r].centre, r)),
            )
            return ("explore", a.room, 0) if target == a.room else ("goto", target, 0)
    if a.held:
        return ("transport", 0, 0)
    waiting = [r for r in range(len(rooms)) if not env.explored[r] and r != a.room]
    if waiting:
        return ("goto", waiting[0], 0)
    if a.room != bed_room:
        return ("goto", bed_room, 0)
    return ("goto", (bed_room + 1) % len(rooms), 0)


def old_heuristic_actions(env: TransportWorld) -> list[Action]:
    taken_items: set[int] = set()
    taken_rooms: set[int] = set()
    for ag in env.agents:
        item, room = old_claims(ag.action)
        if item is not None:
            taken_items.add(item)
        if room is not None:
            taken_rooms.add(room)
    out: list[Action] = []
    for k, ag in enumerate(env.agents):
        if ag.action is not None:
            out.append(("continue", 0, 0))
            continue
        act = old_choose_action(env, k, taken_items, taken_rooms)
        item, room = old_claims(act)
        if item is not None:
            taken_items.add(item)
        if room is not None:
            taken_rooms.add(room)
        out.append(act)
    return out


def old_run_heuristic(env: TransportWorld, max_decisions: int = 10_000) -> int:
    n = 0
    while not env.done and n < max_decisions:
        env.step_actions(old_heuristic_actions(env))
        n += 1
    return n


def old_play_out(env: TransportWorld, joint: Sequence[Action]) -> OldWorld:
    sim = as_old(env)
    sim.step_actions(joint)
    old_run_heuristic(sim)
    return sim


def old_rollout_rate(env: TransportWorld, joint: Sequence[Action]) -> float:
    return old_play_out(env, joint).transport_rate


def old_joint_rates(
    worlds: Sequence[TransportWorld], per_agent: Sequence[Sequence[Action]]
) -> np.ndarray:
    shape = tuple(len(options) for options in per_agent)
    out = np.empty((*shape, len(worlds)))
    for cell in itertools.product(*(range(n) for n in shape)):
        joint = [per_agent[k][i] for k, i in enumerate(cell)]
        out[cell] = [old_rollout_rate(w, joint) for w in worlds]
    return out


# --- workloads --------------------------------------------------------------------------------


def decision_states(layout: Layout, seed: int, agents: int = 2) -> list[tuple[Any, Any]]:
    """(observation, legal labels) at every decision of one heuristic episode."""
    env = TransportEnv(layout, agents)
    planner = heuristic.TransportHeuristicPlanner()
    observations, infos = env.reset(seed=seed)
    out = []
    while env.agents:
        legal = {a: list(infos[a]["legal_actions"]) for a in env.agents}
        obs = observations[env.agents[0]]
        out.append((obs, legal))
        observations, _, _, _, infos = env.step(planner.act(obs, legal))
    return out


def reference_inputs(
    obs: Any, legal: Any, samples: int, seed: int
) -> tuple[list[TransportWorld], list[list[Action]]]:
    """The belief worlds and per-agent options a reference table of this decision scores."""
    worlds = rollout.belief_worlds(obs, samples, rollout.reference_rng(seed))
    _, per_agent = rollout.joint_options(known_world(obs), legal)
    return worlds, per_agent


def episode_signature(world: TransportWorld) -> tuple[Any, ...]:
    """Everything an episode's end shows: outcome, frames, history, knowledge, positions."""
    return (
        world.delivered,
        world.finish_frame,
        world.frame,
        tuple(world.loc),
        tuple(world.known),
        tuple(world.explored),
        tuple(world.looks),
        tuple(world.viewpoints),
        tuple(world.history),
        tuple((a.pos, a.room, tuple(a.held), a.action, a.finish, a.stand) for a in world.agents),
    )


def emit(obj: dict[str, Any]) -> None:
    print(json.dumps(obj), flush=True)


def timed(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """Median wall time of `fn` over `repeat` runs (ms) and its last result."""
    times = []
    result = None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append((time.perf_counter() - start) * 1000)
    return statistics.median(times), result


def compare(name: str, old: Callable[[], Any], new: Callable[[], Any], repeat: int) -> None:
    old_ms, old_out = timed(old, repeat)
    new_ms, new_out = timed(new, repeat)
    if isinstance(old_out, np.ndarray):
        equal = bool(np.array_equal(old_out, new_out))
    else:
        equal = old_out == new_out
    emit(
        {
            "workload": name,
            "old_ms": round(old_ms, 1),
            "new_ms": round(new_ms, 1),
            "ratio": round(old_ms / new_ms, 2),
            "equal": equal,
        }
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=200000)
    parser.add_argument("--states", type=int, default=3, help="decision states per house")
    args = parser.parse_args(argv)
    samples = TASK.reference_samples

    def episodes(run: Callable[[TransportWorld], Any], old: bool) -> list[tuple[Any, ...]]:
        out = []
        for layout in layouts():
            world = TransportWorld(layout, 2)
            world.reset(seed=args.seed)
            sim = as_old(world) if old else world
            run(sim)
            out.append(episode_signature(sim))
        return out

    compare(
        "episode",
        lambda: episodes(old_run_heuristic, True),
        lambda: episodes(heuristic.run_heuristic, False),
        args.repeat,
    )
    for house in (args.seed, args.seed + 1):
        states = decision_states(generate_layout(house), args.seed)
        step = max(1, len(states) // (args.states + 1))
        for n, (obs, legal) in enumerate(states[step::step][: args.states]):
            worlds, per_agent = reference_inputs(obs, legal, samples, args.seed + n)
            compare(
                f"reference/house-{house}/state-{n}",
                lambda w=worlds, p=per_agent: old_joint_rates(w, p),
                lambda w=worlds, p=per_agent: rollout.joint_rates(w, p),
                args.repeat,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
