"""Plots of a tuning run: each round's trajectories and the parameter evolution (paper Fig. 3).

Drawn with matplotlib's Agg backend into PNG files; nothing is shown on screen.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

_PALETTE = ("tab:green", "tab:red", "tab:blue", "tab:orange", "tab:purple", "tab:brown")


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def player_colour(name: str, index: int, spec_colour: str | None = None) -> str:
    """A player's colour: its scenario colour, its name if that is a colour, else the palette."""
    from matplotlib.colors import is_color_like

    for candidate in (spec_colour, name.lower()):
        if candidate and is_color_like(candidate):
            return candidate
    return _PALETTE[index % len(_PALETTE)]


def plot_round(scenario: Any, states: Mapping[str, np.ndarray], path: Path, title: str) -> None:
    """Trajectories on the road, markers growing with time, as in the paper's figures."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 2.6))
    lo, hi = scenario.road.walls
    xs = np.concatenate([np.asarray(s)[:, 0] for s in states.values()])
    x_min, x_max = float(xs.min()) - 0.1, float(xs.max()) + 0.1
    for y in (lo, hi):
        ax.axhline(y, color="black", linewidth=1.5)
    for y in scenario.road.lanes.values():
        ax.axhline(y, color="grey", linewidth=0.6, linestyle="--")
    for obstacle in scenario.obstacles:
        ax.add_patch(
            plt.Circle((obstacle.x, obstacle.y), obstacle.radius, color="black", alpha=0.5)
        )
    for i, spec in enumerate(scenario.player_specs):
        traj = np.asarray(states[spec.name])
        colour = player_colour(spec.name, i, spec.color)
        sizes = np.linspace(6, 60, len(traj))
        ax.plot(traj[:, 0], traj[:, 1], color=colour, linewidth=0.8, alpha=0.6)
        ax.scatter(traj[:, 0], traj[:, 1], s=sizes, color=colour, alpha=0.55, label=spec.name)
    ax.set_xlim(x_min, x_max)
    ax.set_ylim(lo - 0.05, hi + 0.05)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_param_evolution(
    scenario: Any, params_per_round: Sequence[Mapping[str, Mapping[str, Any]]], path: Path
) -> None:
    """Grouped bars of every weight per player over rounds, log scale (paper Figure 3, right)."""
    plt = _pyplot()
    keys: list[tuple[str, str]] = []
    for params in params_per_round:
        for player in scenario.players:
            for name, value in params.get(player, {}).items():
                positive = isinstance(value, int | float) and value > 0
                if name.startswith("w_") and positive and (player, name) not in keys:
                    keys.append((player, name))
    fig, ax = plt.subplots(figsize=(max(6, 0.9 * len(keys) + 2), 3.2))
    rounds = len(params_per_round)
    width = 0.8 / max(rounds, 1)
    cmap = plt.get_cmap("viridis")
    for r, params in enumerate(params_per_round):
        heights = [float(params.get(p, {}).get(n, np.nan)) for p, n in keys]
        offsets = np.arange(len(keys)) - 0.4 + width * (r + 0.5)
        colour = cmap(r / max(rounds - 1, 1))
        ax.bar(offsets, heights, width=width, color=colour, label=f"round {r + 1}")
    ax.set_yscale("log")
    ax.set_xticks(np.arange(len(keys)))
    ax.set_xticklabels([f"{p}\n{n}" for p, n in keys], fontsize=7)
    ax.set_ylabel("weight (log scale)")
    ax.set_title("Cost parameters over tuning rounds", fontsize=9)
    if rounds:
        ax.legend(fontsize=7, ncol=min(rounds, 4))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
