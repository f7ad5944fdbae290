"""Figures of a solution: the road, trajectories with markers growing with time (as in the
paper's figures), speeds over time, and an animated GIF.

Drawn through matplotlib's object API (`Figure` with an Agg canvas), so nothing depends on, or
changes, the global pyplot state or backend of the program using gamellm.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from gamellm.figures import new_figure
from gamellm.games.trajectory.scenario import Scenario
from gamellm.games.trajectory.solver import TrajectoryResult

DEFAULT_COLORS = ("tab:green", "tab:red", "tab:blue", "tab:orange", "tab:purple", "tab:brown")


def player_colors(scenario: Scenario) -> list[str]:
    """Each player's colour: its scenario colour, its name if that is a colour, else a palette."""
    from matplotlib.colors import is_color_like

    out = []
    for i, spec in enumerate(scenario.player_specs):
        chosen = DEFAULT_COLORS[i % len(DEFAULT_COLORS)]
        for candidate in (spec.color, spec.name.lower()):
            if candidate and is_color_like(candidate):
                chosen = candidate
                break
        out.append(chosen)
    return out


def draw_road(ax: Any, scenario: Scenario, x_range: tuple[float, float]) -> None:
    """Road edges (straight walls or polylines such as an on-ramp), lane centres, obstacles."""
    from matplotlib.patches import Circle

    road = scenario.road
    xs = np.linspace(x_range[0], x_range[1], 200)
    for which in ("lower", "upper"):
        ax.plot(xs, road.edge_y(which, xs), color="black", lw=1.5)
    for name, y in road.lanes.items():
        ax.plot(xs, np.full_like(xs, y), color="grey", lw=0.6, ls="--")
        ax.text(xs[0], y, f" {name}", va="bottom", fontsize=7, color="grey")
    for o in scenario.obstacles:
        ax.add_patch(Circle((o.x, o.y), o.radius, color="black", alpha=0.4, lw=0))


def road_limits(scenario: Scenario, x_range: tuple[float, float]) -> tuple[float, float]:
    """The y range that shows both road edges over `x_range`, with a small margin."""
    xs = np.linspace(x_range[0], x_range[1], 200)
    lo = float(scenario.road.edge_y("lower", xs).min())
    hi = float(scenario.road.edge_y("upper", xs).max())
    return lo - 0.05, hi + 0.05


def draw_paths(
    ax: Any, scenario: Scenario, states: dict[str, np.ndarray], legend: bool = True
) -> tuple[float, float]:
    """Each car's path with markers growing with time; returns the x range drawn."""
    X = np.stack([np.asarray(states[p]) for p in scenario.players])
    x_range = (float(X[:, :, 0].min()) - 0.2, float(X[:, :, 0].max()) + 0.2)
    draw_road(ax, scenario, x_range)
    n = X.shape[1]
    sizes = np.linspace(6, 60, n)
    for i, (name, color) in enumerate(zip(scenario.players, player_colors(scenario), strict=True)):
        ax.plot(X[i, :, 0], X[i, :, 1], color=color, lw=0.8, alpha=0.6)
        ax.scatter(
            X[i, :, 0],
            X[i, :, 1],
            s=sizes,
            color=color,
            alpha=np.linspace(0.3, 1, n),
            label=name,
            edgecolors="none",
        )
    ax.set_xlim(*x_range)
    ax.set_ylim(*road_limits(scenario, x_range))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if legend:
        ax.legend(loc="upper left", fontsize=8)
    return x_range


def plot_result(result: TrajectoryResult, scenario: Scenario, path: str | Path) -> Path:
    """Write a PNG (trajectories above, speeds below) or, for a .gif path, an animation."""
    out = Path(path)
    if out.suffix.lower() == ".gif":
        return animate_result(result, scenario, out)
    fig = new_figure(9, 6)
    ax, ax_v = fig.subplots(2, 1, gridspec_kw={"height_ratios": [1.3, 1]})
    draw_paths(ax, scenario, result.states)
    ax.set_aspect("equal")
    status = "solved" if result.success else f"NOT solved ({result.status})"
    ax.set_title(f"{scenario.name}: {status}; marker size grows with time", fontsize=10)
    colors = player_colors(scenario)
    for i, name in enumerate(scenario.players):
        speed = np.asarray(result.states[name])[:, 3]
        t = np.arange(speed.size) * result.dt
        ax_v.plot(t, speed, color=colors[i], label=f"{name} speed")
        target = result.params.get(name, {}).get("target_speed") if result.params else None
        if target is not None:
            ax_v.axhline(target, color=colors[i], ls=":", lw=0.8)
    ax_v.set_xlabel("t [s]")
    ax_v.set_ylabel("speed [m/s] (dotted: target)")
    ax_v.legend(fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out


def animate_result(result: TrajectoryResult, scenario: Scenario, path: str | Path) -> Path:
    """Animated GIF of the cars (circles of their collision radius) moving along the solution."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Circle

    out = Path(path)
    colors = player_colors(scenario)
    X = np.stack([result.states[p] for p in scenario.players])
    radii = [spec.radius for spec in scenario.player_specs]
    fig = new_figure(8, 2.8)
    ax = fig.subplots()
    x_range = (float(X[:, :, 0].min()) - 0.2, float(X[:, :, 0].max()) + 0.2)
    draw_road(ax, scenario, x_range)
    ax.set_xlim(*x_range)
    ax.set_aspect("equal")
    cars = [
        ax.add_patch(Circle((X[i, 0, 0], X[i, 0, 1]), radii[i], color=colors[i], alpha=0.8, lw=0))
        for i in range(len(scenario.players))
    ]
    trails = [ax.plot([], [], color=colors[i], lw=1)[0] for i in range(len(scenario.players))]
    title = ax.set_title("")

    def frame(k: int) -> list[Any]:
        for i, car in enumerate(cars):
            car.center = (X[i, k, 0], X[i, k, 1])
            trails[i].set_data(X[i, : k + 1, 0], X[i, : k + 1, 1])
        title.set_text(f"{scenario.name}  t = {k * result.dt:.1f} s")
        return [*cars, *trails, title]

    anim = FuncAnimation(fig, frame, frames=X.shape[1], blit=False)
    out.parent.mkdir(parents=True, exist_ok=True)
    anim.save(out, writer=PillowWriter(fps=max(1, round(1.0 / result.dt))))
    return out
