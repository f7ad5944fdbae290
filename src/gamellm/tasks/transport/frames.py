"""How many simulator frames each high-level transport action takes.

TDW-MAT counts time in frames (one `controller.communicate()` each) and ends an episode at 3000,
but documents no per-action costs: walking takes as long as the walk animation needs, a turn
snaps, a drop waits up to 30 frames, a put-in is a chain of arm motions (see
the task rules of the TDW-MAT extract, §3). This model makes those costs explicit:

- **travel**: `ceil(frames_per_metre * d)` for the straight-line floor distance `d` between the
  start and end points, plus `door_frames` when the walk ends in another room (walls force
  detours through doors);
- **explore**: walk to the room centre, then `explore_frames` per region the room spans (the
  CoELA agent turns 16 × 15° at the centre);
- **grasp**: walk to the object, then `grasp_frames` (reach and grasp);
- **put**: `put_frames` (the put-in arm motions), no walking;
- **transport**: walk to the bed, then `drop_frames` per held item (one drop per arm).

The defaults are calibrated, not measured: `frames_per_metre` was chosen so that one agent run by
the `single` heuristic planner transports 0.5 ± 0.1 of the targets on the 24 test episodes
(Table 2 of the paper implies a single agent near 0.52); `gamellm transport --planner single`
prints that figure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MAX_FRAMES = 3000


@dataclass(frozen=True)
class FramesModel:
    """Per-action frame costs; see the module docstring for the formulas and the calibration."""

    frames_per_metre: float = 30.0
    door_frames: int = 40
    explore_frames: int = 120
    grasp_frames: int = 40
    put_frames: int = 60
    drop_frames: int = 30
    max_frames: int = MAX_FRAMES

    def travel(self, a: tuple[float, float], b: tuple[float, float], new_room: bool) -> int:
        """Frames to walk from `a` to `b` (x, z metres); `new_room` adds the door detour."""
        dist = math.hypot(a[0] - b[0], a[1] - b[1])
        return math.ceil(self.frames_per_metre * dist) + (self.door_frames if new_room else 0)


DEFAULT_FRAMES = FramesModel()
