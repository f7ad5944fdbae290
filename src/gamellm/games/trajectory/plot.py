"""Figures of a solution: trajectories with markers growing with time (as in the paper's
figures), speeds over time, and an animated GIF. Matplotlib with the Agg backend (no display)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from gamellm.games.trajectory.scenario import Scenario
    from gamellm.games.trajectory.solver import TrajectoryResult

DEFAULT_COLORS = ("tab:green", "tab:red", "tab:blue", "tab:orange", "tab:purple", "tab:brown")


def _colors(scenario: Scenario) -> list[str]:
    return [
        spec.color or DEFAULT_COLORS[i % len(DEFAULT_COLORS)]
        for i, spec in enumerate(scenario.player_specs)
    ]


def _draw_road(ax, scenario: Scenario, x_range: tuple[float, float]) -> None:  # type: ignore[no-untyped-def]
    road = scenario.road
    xs = np.linspace(x_range[0], x_range[1], 200)
    for points, wall in ((road.lower_edge, road.walls[0]), (road.upper_edge, road.walls[1])):
        if points:
            arr = np.array(points)
            ys = np.interp(xs, arr[:, 0], arr[:, 1])
        else:
            ys = np.full_like(xs, wall)
        ax.plot(xs, ys, color="black", lw=1.5)
    for name, y in road.lanes.items():
        ax.plot(xs, np.full_like(xs, y), color="grey", lw=0.6, ls="--")
        ax.text(xs[0], y, f" {name}", va="bottom", fontsize=7, color="grey")
    for o in scenario.obstacles:
        ax.add_patch(_circle((o.x, o.y), o.radius, "black", 0.4))


def _circle(centre: tuple[float, float], radius: float, color: str, alpha: float):  # type: ignore[no-untyped-def]
    from matplotlib.patches import Circle

    return Circle(centre, radius, color=color, alpha=alpha, lw=0)


def plot_result(result: TrajectoryResult, scenario: Scenario, path: str | Path) -> Path:
    """Write a PNG (trajectories above, speeds below) or, for a .gif path, an animation."""
    out = Path(path)
    if out.suffix.lower() == ".gif":
        return animate_result(result, scenario, out)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = _colors(scenario)
    fig, (ax, ax_v) = plt.subplots(2, 1, figsize=(9, 6), gridspec_kw={"height_ratios": [1.3, 1]})
    X = np.stack([result.states[p] for p in result.players])
    x_range = (float(X[:, :, 0].min()) - 0.2, float(X[:, :, 0].max()) + 0.2)
    _draw_road(ax, scenario, x_range)
    n = X.shape[1]
    sizes = np.linspace(6, 60, n)
    for i, name in enumerate(result.players):
        ax.plot(X[i, :, 0], X[i, :, 1], color=colors[i], lw=0.8, alpha=0.6)
        ax.scatter(
            X[i, :, 0],
            X[i, :, 1],
            s=sizes,
            color=colors[i],
            alpha=np.linspace(0.3, 1, n),
            label=name,
            edgecolors="none",
        )
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper left", fontsize=8)
    status = "solved" if result.success else f"NOT solved ({result.status})"
    ax.set_title(f"{scenario.name}: {status}; marker size grows with time", fontsize=10)
    t = np.arange(n) * result.dt
    for i, name in enumerate(result.players):
        ax_v.plot(t, X[i, :, 3], color=colors[i], label=f"{name} speed")
        target = result.params.get(name, {}).get("target_speed") if result.params else None
        if target is not None:
            ax_v.axhline(target, color=colors[i], ls=":", lw=0.8)
    ax_v.set_xlabel("t [s]")
    ax_v.set_ylabel("speed [m/s] (dotted: target)")
    ax_v.legend(fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def animate_result(result: TrajectoryResult, scenario: Scenario, path: str | Path) -> Path:
    """Animated GIF of the cars (circles of their collision radius) moving along the solution."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    out = Path(path)
    colors = _colors(scenario)
    X = np.stack([result.states[p] for p in result.players])
    radii = [spec.radius for spec in scenario.player_specs]
    fig, ax = plt.subplots(figsize=(8, 2.8))
    x_range = (float(X[:, :, 0].min()) - 0.2, float(X[:, :, 0].max()) + 0.2)
    _draw_road(ax, scenario, x_range)
    ax.set_xlim(*x_range)
    ax.set_aspect("equal")
    cars = [
        ax.add_patch(_circle((X[i, 0, 0], X[i, 0, 1]), radii[i], colors[i], 0.8))
        for i in range(len(result.players))
    ]
    trails = [ax.plot([], [], color=colors[i], lw=1)[0] for i in range(len(result.players))]
    title = ax.set_title("")

    def frame(k: int):  # type: ignore[no-untyped-def]
        for i, car in enumerate(cars):
            car.center = (X[i, k, 0], X[i, k, 1])
            trails[i].set_data(X[i, : k + 1, 0], X[i, : k + 1, 1])
        title.set_text(f"{scenario.name}  t = {k * result.dt:.1f} s")
        return [*cars, *trails, title]

    anim = FuncAnimation(fig, frame, frames=X.shape[1], blit=False)
    out.parent.mkdir(parents=True, exist_ok=True)
    anim.save(out, writer=PillowWriter(fps=max(1, round(1.0 / result.dt))))
    plt.close(fig)
    return out
