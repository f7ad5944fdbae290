"""The household transport simulator (after TDW-MAT): the full state and the rules.

One to four agents (Alice, Bob, Carol, Dave; two in the paper's task) carry target objects to the
bed, using containers. Information and decisions are centralised (paper §4.3): what one agent has
seen, all know; there are no messages. The rules follow the CoELA agent's high-level plans
(task_rules.md §4–6), in a house of separate rooms (the layout's regions) joined by doors
(`layouts`, `paths`):

- `go to <room>`: walk to the room's centre (along the doors).
- `explore current room <room>`: walk to the centre and look around; an object of the room not
  yet seen is seen if it shows from there (`view.py`: egocentric perception, objects are seen
  when in view, not every object of a room at once). Always offered, as in CoELA: exploring a
  room again after a walk is a search; looking again without having moved shows the same view.
- `go grasp target object <name> (id)` / `go grasp container <name> (id)`: walk to a revealed
  object on the floor and pick it up. Two hands: at most 2 things held, a container counts as
  one; at most one container held. If the object is gone on arrival (another agent took it),
  the action fails and the frames are spent.
- `put <obj> into the container <c>`: needs a held container with fewer than 3 objects and a
  held target.
- `transport objects I'm holding to the bed`: walk to the bed and drop everything; each target
  held, and each target inside a held container, is delivered (a delivered target counts once;
  the container is used up, as the CoELA prompt says).

At the end of every walk an agent also glances around where it stops: objects within the view
model's near radius, in that room, are seen.

Time: each action lasts the frames `FramesModel` gives it; its effect happens when it ends.
A decision is taken whenever at least one agent is idle; an agent still busy has the single
legal option `continue`, so an N-agent decision is always an N-player joint action. The episode
ends when every target is delivered or when `max_frames` (3000) have passed; an action that would
end after that has no effect. Simultaneous finishes resolve in agent order (Alice first).

`TransportWorld(..., full_information=True)` is the house of an omniscient team: every object is
known and every room counted as explored from the start (the `oracle` reference).

`TransportWorld` holds everything, unseen objects included: it is the simulator behind
`env.TransportEnv` and the world the rollout planners simulate, never what a planner is given.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from gamellm.errors import InputError
from gamellm.tasks.transport.frames import DEFAULT_FRAMES, FramesModel
from gamellm.tasks.transport.layouts import (
    AGENT_NAMES,
    MAX_AGENTS,
    Item,
    Layout,
    Point,
    object_room_types,
)
from gamellm.tasks.transport.paths import Paths, paths_for
from gamellm.tasks.transport.view import DEFAULT_VIEW, ViewModel

CONTAINER_CAPACITY = 3
HANDS = 2
CONTINUE = "continue"
TRANSPORT = "transport objects I'm holding to the bed"

# item locations (TransportWorld.loc)
FLOOR = -1
DELIVERED = -2
IN_CONTAINER = 100  # loc = IN_CONTAINER + container item index
ABSENT_ROOM = -1  # item_room of a slot whose room nobody knows (never revealed by exploring)

Action = tuple[str, int, int]  # (kind, a, b): goto room | explore | grasp item | put t c | ...


@dataclass
class AgentState:
    """One agent: where it is, what it holds (item indices) and what it is doing."""

    pos: tuple[float, float]
    room: int
    held: list[int] = field(default_factory=list)
    action: Action | None = None
    finish: int = 0
    stand: int = -1  # the room it last looked around from where it still stands (-1: moved)

    def copy(self) -> AgentState:
        return AgentState(
            self.pos, self.room, list(self.held), self.action, self.finish, self.stand
        )


class WorldTables:
    """What a world's rules and the heuristic look up at every step but never changes within
    one world (its items, rooms and walking model): built once per world, shared by its clones.

    `items_at[room]`: (item, position) of the room's items in item order; `back[i]` /
    `centre_back[r]`: frames from item i / room r's centre to the bed; `object_rooms`: the rooms
    that may hold the task's objects; `row(pos, room)`: frames from a point to every item, every
    room centre and the bed (remembered per point: agents stand at a few points only)."""

    def __init__(self, world: TransportWorld) -> None:
        layout, paths = world.layout, world.paths
        self.layout = layout
        self.paths = paths
        self.items = world.items
        self.item_room = world.item_room
        self.item_pos = [it.pos for it in world.items]
        self.centres = [room.centre for room in layout.rooms]
        self.bed, self.bed_room = layout.bed, world.bed_room
        frames = paths.frames
        bed, bed_room = self.bed, self.bed_room
        items_at: dict[int, list[tuple[int, Point]]] = {}
        for i, (r, pos) in enumerate(zip(self.item_room, self.item_pos, strict=True)):
            items_at.setdefault(r, []).append((i, pos))
        self.items_at = {r: tuple(v) for r, v in items_at.items()}
        self.spots = list(zip(self.item_pos, self.item_room, strict=True))  # (position, room)
        self.back = [frames(p, r, bed, bed_room) for p, r in self.spots]
        self.centre_back = [frames(c, r, bed, bed_room) for r, c in enumerate(self.centres)]
        kinds = object_room_types(layout.task)
        self.object_rooms = tuple(r for r, room in enumerate(layout.rooms) if room.type in kinds)
        self._rows: dict[tuple[Point, int], tuple[list[int | None], list[int], int]] = {}

    def row(self, pos: Point, room: int) -> tuple[list[int | None], list[int], int]:
        """Frames from `pos` in `room` to each item (None until `to_item` walks it), each room
        centre and the bed."""
        key = (pos, room)
        got = self._rows.get(key)
        if got is None:
            frames = self.paths.frames
            got = (
                [None] * len(self.spots),
                [frames(pos, room, c, r) for r, c in enumerate(self.centres)],
                frames(pos, room, self.bed, self.bed_room),
            )
            self._rows[key] = got
        return got

    def to_item(self, row: list[int | None], pos: Point, room: int, i: int) -> int:
        """Frames from `pos` in `room` to item `i`, remembered in `row` (that point's row)."""
        got = row[i]
        if got is None:
            p, r = self.spots[i]
            got = row[i] = self.paths.frames(pos, room, p, r)
        return got


class TransportWorld:
    """The simulator for one layout; `reset()`, then `step({agent: label})` until `done`."""

    _tables: WorldTables | None = None  # built on first use (`_tables_now`), shared by clones
    _record = True  # keep `history` and `viewpoints` (off in outcome-only rollouts: `clone`)

    def __init__(
        self,
        layout: Layout,
        n_agents: int = 2,
        frames: FramesModel = DEFAULT_FRAMES,
        view: ViewModel = DEFAULT_VIEW,
        full_information: bool = False,
    ) -> None:
        if not 1 <= n_agents <= MAX_AGENTS:
            raise InputError(f"n_agents: expected 1..{MAX_AGENTS}, got {n_agents}")
        if n_agents > len(layout.starts):
            raise InputError(
                f"n_agents: {layout.name} gives start positions for {len(layout.starts)} "
                f"agents, not {n_agents}"
            )
        self.layout = layout
        self.frames_model = frames
        self.view = view
        self.full_information = full_information
        self.paths: Paths = paths_for(layout.rooms, layout.doors, frames)
        self.n_agents = n_agents
        self.possible_agents: tuple[str, ...] = AGENT_NAMES[:n_agents]
        self.items = layout.targets + layout.containers
        self.n_targets = len(layout.targets)
        self._room_index = {room.name: i for i, room in enumerate(layout.rooms)}
        self.item_room = [self._room_index[it.room] for it in self.items]  # room index per item
        self.bed_room = self._room_index[layout.bed_room]  # room index of the bed
        self._tables = None
        self._record = True
        self.reset()

    # ------------------------------------------------------------------------------------------
    # state

    def reset(self, seed: int | None = None) -> None:
        """Back to the episode start; `seed` fixes what each look around sees (None: 0)."""
        layout = self.layout
        self.seed = 0 if seed is None else int(seed)
        self.frame = 0
        self.loc = [FLOOR] * len(self.items)
        self.known = [self.full_information] * len(self.items)
        self.explored = [self.full_information] * len(layout.rooms)
        self.looks = [0] * len(layout.rooms)
        self.viewpoints: list[tuple[int, float, float]] = []  # (room, x, z) of every look/glance
        self.visibility = [ViewModel.visibility(self.seed, it.id) for it in self.items]
        self.contents: dict[int, list[int]] = {}
        self.delivered = 0
        self.finish_frame = 0
        self.history: list[tuple[int, str, str, str]] = []  # (frame, agent, label, outcome)
        self.agents = [
            AgentState(pos=layout.starts[k], room=self._start_room(layout.starts[k]))
            for k in range(self.n_agents)
        ]

    def _start_room(self, pos: tuple[float, float]) -> int:
        """The room whose centre, or any of whose objects, lies nearest the start position."""
        best, best_d = 0, float("inf")
        points = [(r.centre, i) for i, r in enumerate(self.layout.rooms)]
        points += [(it.pos, self._room_index[it.room]) for it in self.items]
        for p, i in points:
            d = (p[0] - pos[0]) ** 2 + (p[1] - pos[1]) ** 2
            if d < best_d:
                best, best_d = i, d
        return best

    def clone(self, record: bool = True) -> TransportWorld:
        """An independent copy of the current state (for rollouts). `record=False`: the copy
        keeps no `history` and no `viewpoints` (it starts them empty and adds nothing), for a
        rollout that reads only the outcome; its play is the same."""
        twin = object.__new__(TransportWorld)
        twin._tables = self._tables_now()
        twin._record = record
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
        twin.viewpoints = list(self.viewpoints) if record else []
        twin.visibility = self.visibility
        twin.contents = {c: list(v) for c, v in self.contents.items()}
        twin.delivered = self.delivered
        twin.finish_frame = self.finish_frame
        twin.history = list(self.history) if record else []
        twin.agents = [a.copy() for a in self.agents]
        return twin

    @classmethod
    def assemble(
        cls,
        layout: Layout,
        n_agents: int,
        frames: FramesModel,
        items: Sequence[Item],
        item_room: Sequence[int],
        n_targets: int,
        view: ViewModel = DEFAULT_VIEW,
        seed: int = 0,
    ) -> TransportWorld:
        """A world over `items` (targets first) whose rooms are given by index; the state is the
        start state until the caller sets it (used to rebuild a world from an observation)."""
        world = object.__new__(TransportWorld)
        world.layout = layout
        world.frames_model = frames
        world.view = view
        world.full_information = False
        world.paths = paths_for(layout.rooms, layout.doors, frames)
        world._tables = None
        world._record = True
        world.seed = seed
        world.n_agents = n_agents
        world.possible_agents = AGENT_NAMES[:n_agents]
        world.items = tuple(items)
        world.n_targets = n_targets
        world._room_index = {room.name: i for i, room in enumerate(layout.rooms)}
        world.item_room = list(item_room)
        world.bed_room = world._room_index[layout.bed_room]
        world.frame = 0
        world.loc = [FLOOR] * len(world.items)
        world.known = [False] * len(world.items)
        world.explored = [False] * len(layout.rooms)
        world.looks = [0] * len(layout.rooms)
        world.viewpoints = []
        world.visibility = [ViewModel.visibility(seed, it.id) for it in world.items]
        world.contents = {}
        world.delivered = 0
        world.finish_frame = 0
        world.history = []
        world.agents = []
        return world

    def _tables_now(self) -> WorldTables:
        """This world's `WorldTables` (built on first use, after the items are in place)."""
        tables = self._tables
        if (
            tables is None
            or tables.layout is not self.layout
            or tables.items is not self.items
            or tables.item_room is not self.item_room
            or tables.paths is not self.paths
        ):
            tables = self._tables = WorldTables(self)
        return tables

    @property
    def done(self) -> bool:
        """All targets delivered, or the frame budget is spent."""
        return self.delivered >= self.n_targets or self.frame >= self.frames_model.max_frames

    @property
    def transport_rate(self) -> float:
        """Delivered targets / all targets, a fraction in [0, 1]."""
        return self.delivered / self.n_targets

    def is_target(self, item: int) -> bool:
        """Items 0..n_targets-1 are targets, the rest containers."""
        return item < self.n_targets

    def idle(self, agent: int) -> bool:
        """True when the agent has no action under way (it decides now)."""
        return self.agents[agent].action is None

    def travel(self, a: Point, room_a: int, b: Point, room_b: int) -> int:
        """Frames to walk from `a` (in room index `room_a`) to `b` (in `room_b`), along doors."""
        return self.paths.frames(a, room_a, b, room_b)

    def unseen_targets(self) -> int:
        """Targets nobody has seen yet (the goal text tells how many there are)."""
        return self.known[: self.n_targets].count(False)

    # ------------------------------------------------------------------------------------------
    # actions

    def legal(self, agent: int) -> list[Action]:
        """The agent's legal actions now (just `continue` while it is busy)."""
        a = self.agents[agent]
        if a.action is not None:
            return [("continue", 0, 0)]
        out: list[Action] = [("goto", r, 0) for r in range(len(self.layout.rooms)) if r != a.room]
        out.append(("explore", a.room, 0))
        held_container = next((h for h in a.held if not self.is_target(h)), None)
        if len(a.held) < HANDS:
            for i, where in enumerate(self.loc):
                if where != FLOOR or not self.known[i]:
                    continue
                if self.is_target(i) or held_container is None:
                    out.append(("grasp", i, 0))
        if held_container is not None and len(self.contents.get(held_container, ())) < 3:
            out.extend(("put", h, held_container) for h in a.held if self.is_target(h))
        if a.held:
            out.append(("transport", 0, 0))
        return out

    def label(self, action: Action) -> str:
        """The option text for an action (CoELA's wording)."""
        kind, x, y = action
        if kind == "goto":
            return f"go to {self.layout.rooms[x].name}"
        if kind == "explore":
            return f"explore current room {self.layout.rooms[x].name}"
        if kind == "grasp":
            it = self.items[x]
            what = "target object" if self.is_target(x) else "container"
            return f"go grasp {what} <{it.name}> ({it.id})"
        if kind == "put":
            t, c = self.items[x], self.items[y]
            return f"put <{t.name}> ({t.id}) into the container <{c.name}> ({c.id})"
        if kind == "transport":
            return TRANSPORT
        return CONTINUE

    def legal_actions(self) -> dict[str, list[str]]:
        """Every agent's legal options as labels (PettingZoo-style action lists)."""
        return {
            name: [self.label(act) for act in self.legal(k)]
            for k, name in enumerate(self.possible_agents)
        }

    def parse(self, agent: int, label: str) -> Action:
        """The legal action whose label is `label` (ValueError if it is not legal now)."""
        for act in self.legal(agent):
            if self.label(act) == label:
                return act
        raise ValueError(f"'{label}' is not a legal action for {self.possible_agents[agent]} now")

    def step(self, joint: Mapping[str, str]) -> None:
        """Apply one label per agent (busy agents: `continue`) and run to the next decision."""
        if self.done:
            raise ValueError("the episode is over")
        missing = [n for n in self.possible_agents if n not in joint]
        if missing:
            raise ValueError(f"no action for {', '.join(missing)}")
        self.step_actions([self.parse(k, joint[n]) for k, n in enumerate(self.possible_agents)])

    def step_actions(self, actions: Sequence[Action]) -> None:
        """Like `step` with internal actions (no legality check beyond what `legal` produced)."""
        agents = self.agents
        for k, act in enumerate(actions):
            if act[0] != "continue" and agents[k].action is None:
                self._start(k, act)
        # run to the next finish (every action ending then completes, in agent order)
        nxt = -1
        for a in agents:
            if a.action is not None and (nxt < 0 or a.finish < nxt):
                nxt = a.finish
        if nxt < 0:
            return
        max_frames = self.frames_model.max_frames
        if nxt > max_frames:
            self.frame = max_frames
            return
        self.frame = nxt
        for k, a in enumerate(agents):
            if a.action is not None and a.finish == nxt:
                self._complete(k)

    def _start(self, k: int, act: Action) -> None:
        a = self.agents[k]
        fm = self.frames_model
        kind, x, _ = act
        if kind == "put":
            frames = fm.put_frames
        else:
            tables = self._tables_now()
            to_items, to_rooms, to_bed = tables.row(a.pos, a.room)
            if kind == "goto":
                frames = to_rooms[x]
            elif kind == "explore":
                frames = to_rooms[a.room] + fm.explore_frames
            elif kind == "grasp":
                frames = tables.to_item(to_items, a.pos, a.room, x)
                frames += fm.grasp_frames
            elif kind == "transport":
                frames = to_bed
                frames += fm.drop_frames * len(a.held)
            else:
                raise ValueError(f"unknown action kind {kind!r}")
        a.action = act
        a.finish = self.frame + max(1, frames)
        if self._record:
            self.history.append((self.frame, self.possible_agents[k], self.label(act), "started"))

    def _complete(self, k: int) -> None:
        a = self.agents[k]
        act = a.action
        kind, x, y = act  # type: ignore[misc]
        a.action = None
        outcome = "done"
        record = self._record
        if kind == "goto":
            a.stand = -1  # it walked
            a.pos, a.room = self.layout.rooms[x].centre, x
            seen = self._see(x, a.pos, look=False)
            if record:
                outcome = self._glance_outcome(seen)
        elif kind == "explore":
            room = a.room
            a.pos = self.layout.rooms[room].centre
            self.explored[room] = True
            # looking again without having moved shows the same view: only a look after a walk
            # (or the room's first) counts as a new look
            looks = self.looks
            if a.stand != room or not looks[room]:
                looks[room] += 1
            a.stand = room
            seen = self._see(room, a.pos, look=True)
            if record:
                outcome = f"found {seen} objects"
        elif kind == "grasp":
            a.stand = -1
            a.pos, a.room = self.items[x].pos, self.item_room[x]
            seen = self._see(a.room, a.pos, look=False)
            held = a.held
            n_targets = self.n_targets
            if self.loc[x] != FLOOR:
                outcome = "failed: the object was already taken"
            elif len(held) >= HANDS or (x >= n_targets and any(h >= n_targets for h in held)):
                outcome = "failed: no free hand"
            else:
                self.loc[x] = k
                held.append(x)
            if seen and record:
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
            a.stand = -1
            a.pos, a.room = self.layout.bed, self.bed_room
            before = self.delivered
            loc, n_targets, contents = self.loc, self.n_targets, self.contents
            for h in a.held:
                for i in [h, *contents.get(h, ())]:
                    if i < n_targets and loc[i] != DELIVERED:
                        self.delivered += 1
                    loc[i] = DELIVERED
            a.held.clear()
            if record:
                outcome = f"delivered {self.delivered - before}"
            if self.delivered > before:
                self.finish_frame = self.frame
        if record:
            self.history.append(
                (self.frame, self.possible_agents[k], self.label(act), outcome)  # type: ignore[arg-type]
            )

    @staticmethod
    def _glance_outcome(seen: int) -> str:
        return f"done; saw {seen} object{'s' if seen > 1 else ''}" if seen else "done"

    def _see(self, room: int, at: Point, look: bool) -> int:
        """Reveal what an agent at `at` in `room` sees: a look around (`look`) or a glance."""
        if self._record:
            self.viewpoints.append((room, at[0], at[1]))
        view = self.view
        near2 = view.near_radius**2
        shown = view.seen_after(self.looks[room]) if look else 0.0
        known, visibility = self.known, self.visibility
        ax, az = at
        found = 0
        for i, p in self._tables_now().items_at.get(room, ()):
            if known[i]:
                continue
            if visibility[i] < shown or (p[0] - ax) ** 2 + (p[1] - az) ** 2 <= near2:
                known[i] = True
                found += 1
        return found
