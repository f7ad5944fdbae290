"""The sweep's figures: per task and seed, the compared figure (success rate or TR) of every
cell with its 95 % interval, one panel per model (every panel also shows the planners that use
no model, hatched); and the tuning runs' success rate per scenario and tuner."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from gamellm.figures import new_figure
from gamellm.harness.registry import get_task
from gamellm.sweep.results import Results, metric_of

PLOTS_DIR = "plots"


def _bars(ax: Any, rows: Sequence[Mapping[str, Any]], metric: str, title: str) -> None:
    labels, values, lows, highs, plain = [], [], [], [], []
    for row in rows:
        summary = row["summary"] or {}
        value = summary.get(metric)
        if value is None:
            continue
        ci = summary.get("ci95") or [value, value]
        labels.append(row["label"])
        values.append(float(value))
        lows.append(max(0.0, float(value) - float(ci[0])))
        highs.append(max(0.0, float(ci[1]) - float(value)))
        plain.append(row["model"] is None)
    xs = list(range(len(values)))
    bars = ax.bar(xs, values, yerr=[lows, highs], capsize=3, color="#4c72b0")
    for bar, no_model in zip(bars, plain, strict=True):
        if no_model:
            bar.set_facecolor("#9aa5b1")
            bar.set_edgecolor("white")
            bar.set_hatch("//")
    ax.set_xticks(xs, labels, rotation=35, ha="right", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_title(title, fontsize=9)
    ax.grid(axis="y", alpha=0.3)


def plot_results(results: Results, out_dir: Path) -> list[Path]:
    """Write the figures into `out_dir`; the files written."""
    written: list[Path] = []
    groups: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for row in results.episodes:
        groups.setdefault((row["task"], row["seed"]), []).append(row)
    for (task_name, seed), rows in groups.items():
        task = get_task(task_name)
        metric, header = metric_of(task)
        if metric is None:
            continue
        models = list(dict.fromkeys(r["model"] for r in rows if r["model"] is not None))
        panels = models or [None]
        plain = [r for r in rows if r["model"] is None]
        fig = new_figure(max(4.0, 3.2 * len(panels)), 3.8)
        axes = fig.subplots(1, len(panels), sharey=True, squeeze=False)[0]
        for ax, model in zip(axes, panels, strict=True):
            mine = [r for r in rows if r["model"] == model] if model is not None else []
            _bars(ax, plain + mine, metric, f"model {model}" if model else "no model")
        axes[0].set_ylabel(f"{header.lower()} (95 % CI)")
        fig.suptitle(f"{task.title or task.name}, seed {seed}", fontsize=10)
        fig.tight_layout()
        out_dir.mkdir(parents=True, exist_ok=True)
        path = out_dir / f"{task_name}-seed{seed}.png"
        fig.savefig(path)
        written.append(path)
    if results.tuning:
        fig = new_figure(max(4.0, 0.9 * len(results.tuning) + 2), 3.8)
        ax = fig.subplots()
        rows = [
            {
                "label": f"{r['scenario']}\n{r['tuner']}"
                + (f" {r['model']}" if r["model"] else ""),
                "model": r["model"],
                "summary": {"success_rate": r["success_rate"], "ci95": r["ci95"]},
            }
            for r in results.tuning
        ]
        _bars(ax, rows, "success_rate", "cost tuning: expectation met (Wilson 95 % CI)")
        ax.set_ylabel("success rate over seeds")
        fig.tight_layout()
        out_dir.mkdir(parents=True, exist_ok=True)
        path = out_dir / "tuning.png"
        fig.savefig(path)
        written.append(path)
    return written
