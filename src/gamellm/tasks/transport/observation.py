"""What the transport team knows: the one observation type of every planner, and the known world.

`observe(world)` keeps exactly what the agents have perceived — the public house (rooms, doors,
the bed, the goal text, the frames and view models), every object once revealed (where it lies,
who holds it, what is inside a container), the agents' positions, loads and current actions, how
often each room was looked around and from where the team has looked, the recent events — and
nothing about objects nobody has found. (An omniscient team's observation, `full_information`,
holds every object: the `oracle` reference.) Known objects are listed in the layout's order and
identified by their object ids, never by their index in the simulator (which would tell how many
containers the house holds).

`known_world(observation, ...)` rebuilds a `TransportWorld` from an observation: known objects
exactly, and in place of each unseen target a slot on the floor that no exploring reveals —
unless the caller passes sampled positions for them (the belief of the rollout planner).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from gamellm.tasks.transport.frames import FramesModel
from gamellm.tasks.transport.layouts import Door, Item, Layout, Point, Room
from gamellm.tasks.transport.view import DEFAULT_VIEW, ViewModel
from gamellm.tasks.transport.world import (
    ABSENT_ROOM,
    CONTINUE,
    DELIVERED,
    FLOOR,
    IN_CONTAINER,
    TRANSPORT,
    Action,
    AgentState,
    TransportWorld,
)

FLOOR_, HELD, INSIDE, DELIVERED_ = "floor", "held", "inside", "delivered"


@dataclass(frozen=True)
class PublicHouse:
    """What everyone knows before looking: rooms, the bed, the goal and the clock."""

    name: str
    task: str
    rooms: tuple[Room, ...]
    bed: Point
    bed_room: int
    n_targets: int
    goal: str  # the goal text: "2 orange, 3 apple, ..."
    goal_names: tuple[str, ...]  # the name of every target, in the goal's order
    frames: FramesModel
    agents: tuple[str, ...]
    doors: tuple[Door, ...] = ()
    view: ViewModel = DEFAULT_VIEW


@dataclass(frozen=True)
class KnownItem:
    """A revealed target or container: where it is and, for a container, what is inside."""

    id: int
    name: str
    target: bool
    room: int
    pos: Point
    where: str  # "floor", "held", "inside" or "delivered"
    holder: int | None = None  # agent index, when held
    container: int | None = None  # container id, when inside one
    contents: tuple[int, ...] = ()  # ids of the objects inside (containers)


@dataclass(frozen=True)
class AgentView:
    """One agent: where it is, what it holds (object ids) and what it is doing."""

    name: str
    pos: Point
    room: int
    held: tuple[int, ...]
    action: tuple[str, int, int] | None  # ("grasp", object id, 0), ("put", target id, box id) ...
    finish: int
    stand: int = -1  # the room it last looked around from where it still stands (-1: moved)


@dataclass(frozen=True, eq=False)
class TransportObservation:
    """The team's knowledge at a decision (see the module docstring)."""

    house: PublicHouse
    frame: int
    delivered: int
    finish_frame: int
    explored: tuple[bool, ...]
    agents: tuple[AgentView, ...]
    items: tuple[KnownItem, ...]
    events: tuple[tuple[int, str, str, str], ...]  # (frame, agent, label, outcome)
    looks: tuple[int, ...] = ()  # how often the team has looked around each room
    viewpoints: tuple[tuple[int, float, float], ...] = ()  # (room, x, z) of each look or glance
    full_information: bool = False  # an omniscient team (the `oracle` reference): all is known

    def item(self, ident: int) -> KnownItem:
        """The known object with this id."""
        for it in self.items:
            if it.id == ident:
                return it
        raise KeyError(ident)

    def label(self, action: tuple[str, int, int] | None) -> str:
        """The option text of an action given in object ids (CoELA's wording)."""
        if action is None:
            return CONTINUE
        kind, x, y = action
        rooms = self.house.rooms
        if kind == "goto":
            return f"go to {rooms[x].name}"
        if kind == "explore":
            return f"explore current room {rooms[x].name}"
        if kind == "grasp":
            it = self.item(x)
            what = "target object" if it.target else "container"
            return f"go grasp {what} <{it.name}> ({it.id})"
        if kind == "put":
            t, c = self.item(x), self.item(y)
            return f"put <{t.name}> ({t.id}) into the container <{c.name}> ({c.id})"
        if kind == "transport":
            return TRANSPORT
        return CONTINUE


def _where(world: TransportWorld, i: int) -> tuple[str, int | None, int | None]:
    loc = world.loc[i]
    if loc == FLOOR:
        return FLOOR_, None, None
    if loc == DELIVERED:
        return DELIVERED_, None, None
    if loc >= IN_CONTAINER:
        return INSIDE, None, world.items[loc - IN_CONTAINER].id
    return HELD, loc, None


def _action_ids(world: TransportWorld, action: Action | None) -> tuple[str, int, int] | None:
    if action is None:
        return None
    kind, x, y = action
    if kind == "grasp":
        return (kind, world.items[x].id, 0)
    if kind == "put":
        return (kind, world.items[x].id, world.items[y].id)
    return (kind, x, y)


def public_house(world: TransportWorld) -> PublicHouse:
    """The public part of a world's house."""
    lay = world.layout
    return PublicHouse(
        name=lay.name,
        task=lay.task,
        rooms=lay.rooms,
        bed=lay.bed,
        bed_room=world.bed_room,
        n_targets=world.n_targets,
        goal=lay.goal_text(),
        goal_names=tuple(it.name for it in lay.targets),
        frames=world.frames_model,
        agents=tuple(world.possible_agents),
        doors=lay.doors,
        view=world.view,
    )


def observe(world: TransportWorld, house: PublicHouse | None = None) -> TransportObservation:
    """What the team knows about `world` now."""
    items = []
    for i, it in enumerate(world.items):
        if not world.known[i]:
            continue
        where, holder, container = _where(world, i)
        inside = tuple(world.items[j].id for j in world.contents.get(i, ()))
        items.append(
            KnownItem(
                id=it.id,
                name=it.name,
                target=world.is_target(i),
                room=world.item_room[i],
                pos=it.pos,
                where=where,
                holder=holder,
                container=container,
                contents=inside,
            )
        )
    agents = tuple(
        AgentView(
            name=world.possible_agents[k],
            pos=a.pos,
            room=a.room,
            held=tuple(world.items[h].id for h in a.held),
            action=_action_ids(world, a.action),
            finish=a.finish,
            stand=a.stand,
        )
        for k, a in enumerate(world.agents)
    )
    return TransportObservation(
        house=house or public_house(world),
        frame=world.frame,
        delivered=world.delivered,
        finish_frame=world.finish_frame,
        explored=tuple(world.explored),
        agents=agents,
        items=tuple(items),
        events=tuple(world.history),
        looks=tuple(world.looks),
        viewpoints=tuple(world.viewpoints),
        full_information=world.full_information,
    )


@dataclass(frozen=True)
class Placed:
    """An object a belief puts somewhere: its room (index), position, name and (optionally) its
    visibility (`view.ViewModel.visibility`; None: drawn from the world's seed)."""

    room: int
    pos: Point
    name: str
    visibility: float | None = None


def known_world(
    obs: TransportObservation,
    unseen_targets: Sequence[Placed | None] | None = None,
    unseen_containers: Sequence[Placed] = (),
    seed: int = 0,
) -> TransportWorld:
    """A world holding what `obs` knows, plus the given placements of unseen objects; `seed`
    drives what its future looks around see (a sample's own randomness, never the episode's).

    Indices: known targets (layout order), then one slot per unseen target (placed where given;
    otherwise on the floor of no known room, so that no exploring reveals it), then known
    containers, then the given unseen containers.
    """
    house = obs.house
    known_targets = [it for it in obs.items if it.target]
    known_boxes = [it for it in obs.items if not it.target]
    n_unseen = house.n_targets - len(known_targets)
    placements: list[Placed | None] = (
        list(unseen_targets) if unseen_targets is not None else [None] * n_unseen
    )
    if len(placements) != n_unseen:
        raise ValueError(f"{n_unseen} unseen targets, {len(placements)} placements given")
    remaining = list(house.goal_names)
    for it in known_targets:
        if it.name in remaining:
            remaining.remove(it.name)
    items: list[Item] = []
    rooms: list[int] = []
    for it in known_targets:
        items.append(Item(it.id, it.name, house.rooms[it.room].name, it.pos))
        rooms.append(it.room)
    for n, placed in enumerate(placements):
        name = remaining[n] if n < len(remaining) else "object"
        if placed is None:
            items.append(Item(-(n + 1), name, "", house.bed))
            rooms.append(ABSENT_ROOM)
        else:
            items.append(Item(-(n + 1), name, house.rooms[placed.room].name, placed.pos))
            rooms.append(placed.room)
    for it in known_boxes:
        items.append(Item(it.id, it.name, house.rooms[it.room].name, it.pos))
        rooms.append(it.room)
    for n, placed in enumerate(unseen_containers):
        items.append(Item(-(1000 + n), placed.name, house.rooms[placed.room].name, placed.pos))
        rooms.append(placed.room)
    layout = Layout(
        name=house.name,
        task=house.task,
        rooms=house.rooms,
        bed=house.bed,
        bed_room=house.rooms[house.bed_room].name,
        starts=tuple(a.pos for a in obs.agents),
        targets=tuple(items[: house.n_targets]),
        containers=tuple(items[house.n_targets :]),
        doors=house.doors,
    )
    world = TransportWorld.assemble(
        layout, len(obs.agents), house.frames, items, rooms, house.n_targets, house.view, seed
    )
    for n, placed in enumerate(placements):
        if placed is not None and placed.visibility is not None:
            world.visibility[len(known_targets) + n] = placed.visibility
    first_box = house.n_targets + len(known_boxes)
    for n, placed in enumerate(unseen_containers):
        if placed.visibility is not None:
            world.visibility[first_box + n] = placed.visibility
    index = {it.id: i for i, it in enumerate(items)}
    world.frame = obs.frame
    world.delivered = obs.delivered
    world.finish_frame = obs.finish_frame
    world.explored = list(obs.explored)
    world.looks = list(obs.looks) if obs.looks else [int(e) for e in obs.explored]
    world.viewpoints = list(obs.viewpoints)
    world.history = list(obs.events)
    for it in obs.items:
        i = index[it.id]
        world.known[i] = True
        if it.where == DELIVERED_:
            world.loc[i] = DELIVERED
        elif it.where == HELD:
            world.loc[i] = int(it.holder if it.holder is not None else 0)
        elif it.where == INSIDE and it.container is not None:
            world.loc[i] = IN_CONTAINER + index[it.container]
        if it.contents:
            world.contents[i] = [index[c] for c in it.contents]
    world.agents = [
        AgentState(
            pos=a.pos,
            room=a.room,
            held=[index[h] for h in a.held],
            action=_action_indices(index, a.action),
            finish=a.finish,
            stand=a.stand,
        )
        for a in obs.agents
    ]
    return world


def _action_indices(index: dict[int, int], action: tuple[str, int, int] | None) -> Action | None:
    if action is None:
        return None
    kind, x, y = action
    if kind == "grasp":
        return (kind, index[x], 0)
    if kind == "put":
        return (kind, index[x], index[y])
    return (kind, x, y)


def summary(obs: TransportObservation) -> dict[str, Any]:
    """A JSON-friendly digest of an observation (for decision logs)."""
    return {
        "frame": obs.frame,
        "delivered": obs.delivered,
        "targets": obs.house.n_targets,
        "known_objects": len(obs.items),
    }
