"""What an agent sees: egocentric perception in place of TDW-MAT's camera (task_rules.md §6).

In TDW-MAT an object enters an agent's memory only when it shows in the agent's own camera
image: the position comes from its segmented pixels with depth under 10 m, and an object with
fewer than 5 pixels is not registered (`lm_agent.py::get_new_object_list`, `cal_object_position`);
walls and furniture hide what is behind them. "explore" walks to the room centre and turns 16 ×
15° (a full look around). So a look around a room finds what is in view from its centre — not
every object of the room, and never what lies in another room.

This model keeps that in two rules, with the world's seed making every episode reproducible:

- **look around** (the end of `explore current room`): each object has a fixed visibility
  u ∈ [0, 1) for the episode (how well it shows from the room's centre: furniture in front of it,
  its size); the first look at its room sees it when u < `look_probability`, and every further
  look sees a share `repeat_gain` of what was still hidden (the agent stops at a slightly
  different spot near the centre; most of what hid behind furniture still hides), so after k
  looks the objects with u < 1 − (1 − p)(1 − g)^(k − 1) have been seen. An object within
  `near_radius` of the centre is always seen;
- **glance** (the end of every other walk): objects within `near_radius` of where the agent
  stops, in the same room, are seen (they are in front of it, e.g. beside an object it grasps).

Exploring again is therefore a search with diminishing returns; that is the friction that makes
two agents less than twice one (the last targets take the longest to find). The parameters are
calibrated (TDW-MAT documents no detection rates; docs/explanation/simulators.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from gamellm.errors import InputError

MASK = (1 << 64) - 1


def unit_hash(*keys: int) -> float:
    """A deterministic number in [0, 1) from integer keys (splitmix64 steps)."""
    x = 0x9E3779B97F4A7C15
    for key in keys:
        x = ((x ^ (key & MASK)) * 0xBF58476D1CE4E5B9) & MASK
        x ^= x >> 31
        x = (x * 0x94D049BB133111EB) & MASK
        x ^= x >> 29
    return (x >> 11) / float(1 << 53)


@dataclass(frozen=True)
class ViewModel:
    """Perception parameters (see the module docstring); the defaults are calibrated."""

    look_probability: float = 0.6
    repeat_gain: float = 0.25
    near_radius: float = 1.0

    def __post_init__(self) -> None:
        if not 0.0 < self.look_probability <= 1.0:
            raise InputError(f"look_probability: expected (0, 1], got {self.look_probability}")
        if not 0.0 <= self.repeat_gain <= 1.0:
            raise InputError(f"repeat_gain: expected [0, 1], got {self.repeat_gain}")
        if self.near_radius < 0:
            raise InputError(f"near_radius: expected >= 0, got {self.near_radius}")

    def seen_after(self, looks: int) -> float:
        """The share of a room's objects seen after `looks` looks around it (0 for none)."""
        if looks <= 0:
            return 0.0
        return 1.0 - (1.0 - self.look_probability) * (1.0 - self.repeat_gain) ** (looks - 1)

    @staticmethod
    def visibility(seed: int, item_id: int) -> float:
        """An object's visibility u in episode `seed` (seen once `seen_after(looks)` > u)."""
        return unit_hash(seed, item_id)


DEFAULT_VIEW = ViewModel()
