"""How many simulator frames each high-level transport action takes.

TDW-MAT counts time in frames (one `controller.communicate()` each) and ends an episode at 3000,
but documents no per-action costs: walking takes as long as the walk animation needs, a turn
snaps, a drop waits up to 30 frames, a put-in is a chain of arm motions (task rules of the
TDW-MAT extract, §3). This model makes those costs explicit:

- **travel**: `frames_per_metre` per metre walked along the house's doors (`paths.py`: straight
  inside a room, through doors between rooms), plus `door_frames` per door crossed;
- **explore**: walk to the room centre, then `explore_frames` to look around (the CoELA agent
  turns 16 × 15°; a turn snaps, one env step each);
- **grasp**: walk to the object, then `grasp_frames` (reach and grasp);
- **put**: `put_frames` (the put-in arm motions), no walking;
- **transport**: walk to the bed, then `drop_frames` per held item (one drop per arm; TDW's drop
  waits at most 30 frames).

The defaults are calibrated, not measured: `frames_per_metre` was chosen so that one agent run by
the `single` heuristic planner transports 0.5 ± 0.1 of the targets on generated houses (Table 2
of the paper implies a single agent near 0.52); `benchmarks/calibrate_transport.py` shows it.
"""

from __future__ import annotations

from dataclasses import dataclass

MAX_FRAMES = 3000


@dataclass(frozen=True)
class FramesModel:
    """Per-action frame costs; see the module docstring for the formulas and the calibration."""

    frames_per_metre: float = 27.0
    door_frames: int = 40
    explore_frames: int = 32
    grasp_frames: int = 40
    put_frames: int = 60
    drop_frames: int = 30
    max_frames: int = MAX_FRAMES


DEFAULT_FRAMES = FramesModel()
