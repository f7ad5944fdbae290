"""Hand-written transport policies: `single` (one agent) and `heuristic` (the team: two agents,
or three or four with `--agents`).

One agent's rule, in priority order:

1. a held target and a held container with room: put the target in (cheap, frees a hand);
2. holding something and only just enough frames left to reach the bed: transport now;
3. a free hand and revealed targets nobody else is going for: if no container is held, a free
   container exists and at least three targets remain unclaimed, fetch the container first
   (a trip then carries four targets, not two) — unless a target is much nearer, then take that;
   otherwise go for the nearest target that can still reach the bed in time;
4. hands full (nothing more fits): transport;
5. nothing revealed to fetch: explore the current room if it may hold the task's objects and was
   never looked around, else go to the nearest such room nobody else is heading to;
6. every such room looked around but targets still unseen (the goal tells how many): search —
   go to the room looked around least often (nearest first) and look again, if there is time to
   bring a find to the bed;
7. otherwise transport what is held, or walk to an unexplored (or the bed's) room.

The rule reads only what the agents know (revealed objects, how often each room was looked
around, the goal's count of targets, the public house), so it runs unchanged on a world rebuilt
from an observation (`known_world`) and, in rollouts, on sampled worlds.

The team's `heuristic` divides the work by claims: the agents decide in turn (Alice, Bob, Carol,
Dave) and an object or room that another agent is going for (an ongoing action, or the choice of
an agent before it this step) is left to it, so they fetch and explore different things;
nearest-first then splits the house naturally. The same rule serves any team size; nothing in
it was tuned for three or four (on generated houses 1000–1059, tuning seeds, its transport rate
rose with the team: 0.715, 0.797, 0.822 for two, three, four agents).
"""

from __future__ import annotations

from gamellm.planners.base import JointAction, LegalActions
from gamellm.tasks.transport.observation import TransportObservation, known_world
from gamellm.tasks.transport.world import (
    CONTAINER_CAPACITY,
    FLOOR,
    HANDS,
    Action,
    TransportWorld,
)

CONTINUE_ACTION: Action = ("continue", 0, 0)


def _claims(act: Action | None) -> tuple[int | None, int | None]:
    """(item, room) that an action is going for."""
    if act is None:
        return None, None
    if act[0] == "grasp":
        return act[1], None
    if act[0] in ("goto", "explore"):
        return None, act[1]
    return None, None


def object_rooms_of(env: TransportWorld) -> list[int]:
    """Rooms that may hold the task's objects (public: `layouts.object_room_types`)."""
    return list(env._tables_now().object_rooms)


def choose_action(
    env: TransportWorld, k: int, taken_items: set[int], taken_rooms: set[int]
) -> Action:
    """The heuristic's action for idle agent `k`, leaving claimed items and rooms to others."""
    a = env.agents[k]
    pos, room = a.pos, a.room
    tables = env._tables_now()
    to_items, to_rooms, to_bed_walk = tables.row(pos, room)  # frames from where it stands
    fm = env.frames_model
    remaining = fm.max_frames - env.frame
    n_rooms = len(tables.centres)
    bed_room = env.bed_room
    n_targets = env.n_targets
    held = a.held
    held_targets: list[int] = []
    container: int | None = None
    for h in held:
        if h < n_targets:
            held_targets.append(h)
        elif container is None:
            container = h
    inside = len(env.contents.get(container, ())) if container is not None else 0

    if container is not None and held_targets and inside < CONTAINER_CAPACITY:
        return ("put", held_targets[0], container)

    to_bed = to_bed_walk + fm.drop_frames * len(held)
    if held and remaining <= to_bed + fm.grasp_frames + 2 * fm.drop_frames:
        return ("transport", 0, 0)

    free_hand = len(held) < HANDS
    if free_hand:
        targets: list[tuple[int, int]] = []
        boxes: list[tuple[int, int]] = []
        loc, known, back = env.loc, env.known, tables.back
        grasp = fm.grasp_frames
        drop = fm.drop_frames * (len(held) + 1)
        for i, where in enumerate(loc):
            if where != FLOOR or not known[i] or i in taken_items:
                continue
            walk = to_items[i]
            if walk is None:
                walk = tables.to_item(to_items, pos, room, i)
            cost = walk + grasp
            if cost + back[i] + drop > remaining:
                continue  # could not be delivered in time
            (targets if i < n_targets else boxes).append((cost, i))
        if container is None and boxes and not held_targets:
            undelivered_free = 0
            for i in range(n_targets):
                if loc[i] == FLOOR and i not in taken_items:
                    undelivered_free += 1
            if undelivered_free >= 3:
                box_cost, box = min(boxes)
                near = min(targets)[0] if targets else None
                if near is None or box_cost <= 2 * near + fm.door_frames:
                    return ("grasp", box, 0)
        if targets:
            return ("grasp", min(targets)[1], 0)

    if not free_hand:
        return ("transport", 0, 0)

    explore, grasp = fm.explore_frames, fm.grasp_frames
    centre_back = tables.centre_back

    def affordable(r: int) -> bool:
        """A look around room r, and a find brought back to the bed, fit in the time left."""
        return to_rooms[r] + explore + centre_back[r] + grasp < remaining

    explored = env.explored
    candidates = [r for r in tables.object_rooms if r not in taken_rooms]
    unexplored = [r for r in candidates if not explored[r]]
    if held_targets or inside:  # worth exploring on the way only when there is time to come back
        unexplored = [r for r in unexplored if affordable(r)]
    if a.room in unexplored:
        return ("explore", a.room, 0)
    if unexplored:
        nearest = min(unexplored, key=to_rooms.__getitem__)
        return ("goto", nearest, 0)
    if not held_targets and not inside and env.unseen_targets():
        searchable = [r for r in candidates if affordable(r)]
        if searchable:
            looks = env.looks
            target = min(searchable, key=lambda r: (looks[r], to_rooms[r]))
            return ("explore", a.room, 0) if target == a.room else ("goto", target, 0)
    if held:
        return ("transport", 0, 0)
    waiting = [r for r in range(n_rooms) if not explored[r] and r != a.room]
    if waiting:
        return ("goto", waiting[0], 0)
    if a.room != bed_room:
        return ("goto", bed_room, 0)
    return ("goto", (bed_room + 1) % n_rooms, 0)


def heuristic_actions(env: TransportWorld) -> list[Action]:
    """Every agent's heuristic action this decision (busy agents continue), with claims."""
    taken_items: set[int] = set()
    taken_rooms: set[int] = set()
    agents = env.agents
    for ag in agents:
        act = ag.action
        if act is not None:
            kind = act[0]
            if kind == "grasp":
                taken_items.add(act[1])
            elif kind == "goto" or kind == "explore":
                taken_rooms.add(act[1])
    out: list[Action] = []
    for k, ag in enumerate(agents):
        if ag.action is not None:
            out.append(CONTINUE_ACTION)
            continue
        act = choose_action(env, k, taken_items, taken_rooms)
        kind = act[0]
        if kind == "grasp":
            taken_items.add(act[1])
        elif kind == "goto" or kind == "explore":
            taken_rooms.add(act[1])
        out.append(act)
    return out


def run_heuristic(env: TransportWorld, max_decisions: int = 10_000) -> int:
    """Play the heuristic to the end of the episode from the current state; returns decisions."""
    n = 0
    max_frames = env.frames_model.max_frames
    step = env.step_actions
    while n < max_decisions and env.delivered < env.n_targets and env.frame < max_frames:
        step(heuristic_actions(env))
        n += 1
    return n


class TransportHeuristicPlanner:
    """`single` / `heuristic`: the rule above for every idle agent, on what the team knows."""

    def __init__(self, name: str = "heuristic") -> None:
        self.name = name

    def reset(self, seed: int) -> None:
        """Deterministic: nothing to reseed."""

    def act(self, observation: TransportObservation, legal_actions: LegalActions) -> JointAction:
        world = known_world(observation)
        actions = heuristic_actions(world)
        return {
            name: world.label(act)
            for name, act in zip(world.possible_agents, actions, strict=True)
            if name in legal_actions
        }
