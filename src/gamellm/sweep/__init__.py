"""gamellm.sweep: grids of runs — models × planners × design options × seeds, on both tasks, and
the cost tuner over scenarios and models — on one machine or a Ray cluster, resumably.

`load_sweep(path)` reads and validates a sweep file (`spec`, `schema`), `expand` turns it into
cells (`cells`: each cell is one normal run folder), `run_sweep(spec, out, engine)` runs them
on the local engine (`engine.LocalEngine`, the harness's executors) or on Ray
(`ray_engine.RayEngine`, optional extra `gamellm[ray]`), and the results (`results`, `plots`)
are one table over every cell with intervals and paired comparisons. Tasks are found through
the harness registry; this package never imports a task.
"""

from __future__ import annotations

from gamellm.sweep.cells import Cell, Expansion, expand
from gamellm.sweep.engine import Engine, LocalEngine
from gamellm.sweep.plan import Plan, plan_sweep
from gamellm.sweep.run import SweepResult, run_sweep
from gamellm.sweep.schema import SCHEMA
from gamellm.sweep.spec import SweepSpec, load_sweep, parse_sweep

__all__ = [
    "SCHEMA",
    "Cell",
    "Engine",
    "Expansion",
    "LocalEngine",
    "Plan",
    "SweepResult",
    "SweepSpec",
    "expand",
    "load_sweep",
    "parse_sweep",
    "plan_sweep",
    "run_sweep",
]
