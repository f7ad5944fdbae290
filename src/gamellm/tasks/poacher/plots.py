"""Per-episode trajectory plot of Stop-the-Poacher: regions, paths, Rhino, outcome."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gamellm.figures import new_figure
from gamellm.tasks.poacher.config import REGION_GRID, PoacherConfig

COLOURS = {"Responder": "tab:blue", "Drone": "tab:green", "Poacher": "tab:red"}
#: line styles of numbered members of one role ("Responder 1", "Responder 2", ...)
STYLES = ("-", "--", "-.", ":")


def _style(agent: str) -> tuple[str, str]:
    role, _, number = agent.partition(" ")
    return COLOURS[role], STYLES[(int(number) - 1) % len(STYLES)] if number else "-"


def plot_episode(
    trajectories: Mapping[str, np.ndarray],
    config: PoacherConfig,
    record: Mapping[str, Any],
    path: str | Path,
) -> Path:
    """Write a PNG of one episode and return its path."""
    from matplotlib.patches import Circle

    size = config.map_size
    fig = new_figure(5.2, 5.2, dpi=110)
    ax = fig.subplots()
    for k in (1, 2):
        ax.axvline(k * size / 3, color="0.8", lw=0.8)
        ax.axhline(k * size / 3, color="0.8", lw=0.8)
    for name, (col, row) in REGION_GRID.items():
        ax.text(
            (col + 0.5) * size / 3,
            (row + 0.5) * size / 3,
            name,
            color="0.75",
            ha="center",
            va="center",
            fontsize=14,
        )
    movers = [a for a in trajectories if a != "Rhino"]  # the team in order, then the Poacher
    for agent in movers:
        xy = np.asarray(trajectories[agent])
        colour, style = _style(agent)
        ax.plot(xy[:, 0], xy[:, 1], color=colour, ls=style, lw=1.4, label=agent)
        ax.plot(xy[0, 0], xy[0, 1], "o", color=colour, ms=4)
        ax.plot(xy[-1, 0], xy[-1, 1], "s", color=colour, ms=5)
    rhino = np.asarray(trajectories["Rhino"])
    ax.plot(rhino[0], rhino[1], "*", color="black", ms=12, label="Rhino")
    for drone in (a for a in movers if a.startswith("Drone")):
        drone_end = tuple(np.asarray(trajectories[drone])[-1])
        ax.add_patch(
            Circle(
                drone_end,
                config.perception_radius,
                color=COLOURS["Drone"],
                fill=False,
                ls=":",
                lw=0.8,
            )
        )
    ax.set_xlim(0, size)
    ax.set_ylim(0, size)
    ax.set_aspect("equal")
    ax.set_title(
        f"{record['planner']} · episode {record['episode']} (seed {record['seed']}): "
        f"{record['outcome']}",
        fontsize=9,
    )
    ax.legend(loc="best", fontsize=7, framealpha=0.8)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    return out
