"""Walking along the house's doors: the frames a walk between two points takes.

TDW-MAT's agents navigate with A* on an occupancy map built from their depth camera, walls cost
10000 per cell (`lm_agent.py::find_shortest_path`), so a walk into another room goes through its
doors, never through walls (task_rules.md §6). Here a house is its rooms (regions) and its doors
(`layouts.Door`, a point joining two regions): a walk inside one room is a straight line, a walk
to another room is the shortest sequence of straight legs through doors, and each door crossed
costs `FramesModel.door_frames` on top of the walking (slowing down, turning 15° at a time to line
up with a narrow opening, walking around the furniture beside it). Regions that are not rooms (a
Porch joining rooms) can be walked through.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

from gamellm.tasks.transport.frames import FramesModel
from gamellm.tasks.transport.layouts import Door, Point, Room

INF = float("inf")
#: walks remembered per house before the memo starts again (a rollout asks about the same few
#: points, the objects, room centres and the bed, hundreds of thousands of times)
MEMO_SIZE = 1 << 16


@dataclass(frozen=True)
class Paths:
    """Shortest walks between points of a house, in frames (see the module docstring)."""

    fpm: float
    door_frames: int
    doors: tuple[Point, ...]
    room_doors: tuple[tuple[int, ...], ...]  # door indices of each room
    between: tuple[tuple[float, ...], ...]  # frames from having crossed door i to crossing door j
    _memo: dict[tuple[Point, int, Point, int], int] = field(
        default_factory=dict, init=False, repr=False, compare=False, hash=False
    )

    def frames_float(self, a: Point, room_a: int, b: Point, room_b: int) -> float:
        """Frames (unrounded) to walk from `a` in room `room_a` to `b` in room `room_b`."""
        if room_a == room_b or room_a < 0 or room_b < 0:
            return self.fpm * math.dist(a, b)
        best = INF
        doors = self.doors
        for i in self.room_doors[room_a]:
            first = self.fpm * math.dist(a, doors[i]) + self.door_frames
            row = self.between[i]
            for j in self.room_doors[room_b]:
                cost = first + row[j] + self.fpm * math.dist(doors[j], b)
                if cost < best:
                    best = cost
        if best == INF:  # no door path (a malformed house): straight line through one door
            return self.fpm * math.dist(a, b) + self.door_frames
        return best

    def frames(self, a: Point, room_a: int, b: Point, room_b: int) -> int:
        """Whole frames to walk from `a` in room `room_a` to `b` in room `room_b`."""
        key = (a, room_a, b, room_b)
        memo = self._memo
        got = memo.get(key)
        if got is None:
            if len(memo) >= MEMO_SIZE:
                memo.clear()
            got = memo[key] = math.ceil(self.frames_float(a, room_a, b, room_b) - 1e-9)
        return got


@functools.lru_cache(maxsize=512)
def paths_for(rooms: tuple[Room, ...], doors: tuple[Door, ...], frames: FramesModel) -> Paths:
    """The (cached) walking model of a house."""
    fpm, cross = frames.frames_per_metre, frames.door_frames
    pos = tuple(d.pos for d in doors)
    n = len(doors)
    between = [[INF] * n for _ in range(n)]
    for i in range(n):
        between[i][i] = 0.0
        for j in range(n):
            if i != j and set(doors[i].areas) & set(doors[j].areas):
                between[i][j] = fpm * math.dist(pos[i], pos[j]) + cross
    for k in range(n):  # Floyd-Warshall over the doors
        bk = between[k]
        for i in range(n):
            bik = between[i][k]
            if bik == INF:
                continue
            bi = between[i]
            for j in range(n):
                if bik + bk[j] < bi[j]:
                    bi[j] = bik + bk[j]
    room_doors = tuple(
        tuple(i for i, d in enumerate(doors) if room.region in d.areas) for room in rooms
    )
    return Paths(
        fpm=fpm,
        door_frames=cross,
        doors=pos,
        room_doors=room_doors,
        between=tuple(tuple(row) for row in between),
    )
