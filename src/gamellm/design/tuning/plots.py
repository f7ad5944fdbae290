"""Plots of a tuning run: each round's trajectories and the parameter evolution (paper Fig. 3).

Drawn with the trajectory package's road and path drawing (polyline edges such as ramps
included) through matplotlib's object API, into PNG files; nothing is shown on screen.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gamellm.figures import new_figure
from gamellm.games.trajectory.plot import draw_paths


def plot_round(scenario: Any, states: Mapping[str, np.ndarray], path: Path, title: str) -> None:
    """Trajectories on the road, markers growing with time, as in the paper's figures."""
    fig = new_figure(8, 2.6)
    ax = fig.subplots()
    draw_paths(ax, scenario, dict(states), legend=False)
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def plot_param_evolution(
    scenario: Any, params_per_round: Sequence[Mapping[str, Mapping[str, Any]]], path: Path
) -> None:
    """Grouped bars of every weight per player over rounds, log scale (paper Figure 3, right)."""
    from matplotlib import colormaps

    keys: list[tuple[str, str]] = []
    for params in params_per_round:
        for player in scenario.players:
            for name, value in params.get(player, {}).items():
                positive = isinstance(value, int | float) and value > 0
                if name.startswith("w_") and positive and (player, name) not in keys:
                    keys.append((player, name))
    fig = new_figure(max(6, 0.9 * len(keys) + 2), 3.2)
    ax = fig.subplots()
    rounds = len(params_per_round)
    width = 0.8 / max(rounds, 1)
    cmap = colormaps["viridis"]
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
