"""Per-episode plots of a transport run: delivered targets over frames, one line per planner."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from gamellm.figures import new_figure


def plot_run(records: Mapping[str, Sequence[Mapping[str, Any]]], out_dir: Path) -> list[Path]:
    """One PNG per episode (every planner's delivery curve) and a TR-per-episode overview."""

    out_dir.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    episodes = sorted({r["episode"] for recs in records.values() for r in recs})
    for ep in episodes:
        fig = new_figure(5, 3.2)
        ax = fig.subplots()
        targets = 0
        for planner, recs in records.items():
            rec = next((r for r in recs if r["episode"] == ep), None)
            if rec is None:
                continue
            targets = rec["targets"]
            curve = [list(p) for p in rec["deliveries"]] + [[rec["frames"], rec["delivered"]]]
            xs = [point[0] for point in curve]
            ys = [point[1] for point in curve]
            ax.step(xs, ys, where="post", label=f"{planner} ({rec['outcome']})")
        ax.set(
            xlabel="frame",
            ylabel="targets delivered",
            ylim=(0, targets + 0.5),
            title=f"episode {ep}",
        )
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = out_dir / f"episode_{ep:03d}.png"
        fig.savefig(path, dpi=90)
        paths.append(path)
    fig = new_figure(7, 3.2)
    ax = fig.subplots()
    width = 0.8 / max(1, len(records))
    for k, (planner, recs) in enumerate(records.items()):
        xs = [r["episode"] + k * width for r in recs]
        ax.bar(xs, [r["transport_rate"] for r in recs], width=width, label=planner)
    ax.set(xlabel="episode", ylabel="transport rate", ylim=(0, 1.05))
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out_dir / "transport_rate.png"
    fig.savefig(path, dpi=90)
    paths.append(path)
    return paths
