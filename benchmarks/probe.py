"""From a probe score to episode success: the graded designers as the benchmarks' positive control.

  python benchmarks/probe.py calibrate --task poacher|transport [--noise 0,0.5,1,2,4,1000]
      [--episodes 200] [--seed 200000] [--generated 48] [--decisions N] [--models LIST]
      [--model-decisions 50] [--workers 1] [--out DIR]

Each noise level of the graded designer (`game-noisy --noise SIGMA`) is probed on the task's
shipped bank and played in episodes: Stop-the-Poacher on seeds 200000.. (200 by default), the
household task on its 24 test layouts and 48 houses generated from seeds 200000... The heuristic
and `game-rollout` play the same seeds. Printed as JSON lines (`benchmark` says which):

- `level`: a noise level's probe ρ and regret and its episode success (or transport rate),
  each with its 95 % interval;
- `reference`: the heuristic's and game-rollout's episode figures;
- `paired`: every level against the heuristic and against game-rollout, on the same seeds
  (McNemar, or the paired mean difference of the transport rate);
- `fit` and `held_out`: a monotone (isotonic) fit of success on probe ρ, and for each level
  the fit on the other levels evaluated at its ρ, inside its measured interval or not;
- `threshold`: the probe ρ a designer needs for the fit to pass the heuristic;
- `probe_only`: models probed on the bank (null controls and the embedded model), placed on
  the figure but never played;
- `power`: the discordant rate (McNemar) or the difference's standard deviation (paired t) of
  the graded designers' pairs with the heuristic, the input of `gamellm.harness.power`; over
  the default six levels when a denser `--noise` grid contains them (`levels` says which).

  python benchmarks/probe.py draw --task T [--out DIR]
      the figure again from OUT/calibration-TASK.json.
  python benchmarks/probe.py probe --task T [--noise ...] [--models LIST]
      the same probes (graded levels and models) on the bank only: no episodes, no fit.

Every run (probe and episodes) keeps its folder under OUT and resumes, so an interrupted
calibration loses nothing. The figure goes to OUT/calibration-TASK.png and everything to
OUT/calibration-TASK.json. The embedded 135M model's probe rows prove the pipeline, not
judgement.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from gamellm.harness import run_experiment
from gamellm.harness.bank import load_bank
from gamellm.harness.paired import compare
from gamellm.harness.probe import run_probe
from gamellm.harness.records import EpisodeRecord
from gamellm.harness.reference import CACHE_VARIABLE
from gamellm.harness.registry import get_task
from gamellm.harness.statistics import mean_interval, wilson_interval
from gamellm.harness.task import Task
from gamellm.llm import make_client

NOISE_LEVELS = (0.0, 0.5, 1.0, 2.0, 4.0, 1000.0)
CALIBRATION_SEED = 200000
MODELS = ("null:first", "null:random", "local", "local@expected")


def emit(kind: str, **fields: Any) -> None:
    """One JSON line; `benchmark` names its kind (the docs' tables group by it)."""
    print(json.dumps({"benchmark": kind, **fields}), flush=True)


def _outcomes(task: Task, records: list[EpisodeRecord]) -> list[float]:
    """Each episode's figure: 1/0 success, or the transport rate."""
    if task.paired_metric is not None:
        return [float(r.get(task.paired_metric) or 0.0) for r in records]
    won = set(task.success_outcomes)
    return [float(r.outcome in won) for r in records]


def _figure(task: Task, values: list[float]) -> dict[str, Any]:
    n = len(values)
    mean = sum(values) / n
    if task.paired_metric is None:
        low, high = wilson_interval(round(sum(values)), n)
    else:
        low, high = mean_interval(values) or (mean, mean)
    return {"value": mean, "ci95": [low, high], "episodes": n}


def _episode_sets(task: Task, args: argparse.Namespace) -> list[tuple[str, Any, int, int]]:
    """(name, options, episodes, seed) of each set of episodes a planner plays."""
    if task.name == "transport":
        options = task.default_options()
        return [
            ("test-layouts", options, 24, 0),
            ("generated", options.replace(generated=args.generated), args.generated, args.seed),
        ]
    return [("seeds", task.default_options(), args.episodes, args.seed)]


def _play(task: Task, planner: str, design: Any, args: argparse.Namespace, tag: str) -> list:
    """Every episode of `planner` over the task's episode sets (each resumed from its folder)."""
    records: list[EpisodeRecord] = []
    for name, options, episodes, seed in _episode_sets(task, args):
        out = Path(args.out) / task.name / f"{tag}-{name}"
        result = run_experiment(
            task,
            [planner],
            episodes=episodes,
            seed=seed,
            options=options,
            design=design,
            out_dir=out,
            resume=True,
            workers=args.workers,
        )
        # keep the sets apart in the pairing: episode numbers of the second set follow the first
        offset = len(records)
        for record in result.records[planner]:
            records.append(record.model_copy(update={"episode": record.episode + offset}))
    return records


def _probe(
    task: Task,
    design: Any,
    client: Any,
    spec: str | None,
    args: argparse.Namespace,
    tag: str,
    decisions: int | None,
) -> dict[str, Any]:
    bank, source = load_bank(task, args.bank)
    result = run_probe(
        task,
        bank,
        bank_source=source,
        decisions=decisions,
        client=client,
        model_spec=spec,
        design=design,
        out_dir=Path(args.out) / task.name / f"probe-{tag}",
        resume=True,
    )
    return result.summary.model_dump(mode="json")


def isotonic(x: list[float], y: list[float], w: list[float] | None = None):
    """The monotone (non-decreasing) least-squares fit of y on x, as a function of x."""
    from scipy.optimize import isotonic_regression

    order = np.argsort(x)
    xs, ys = np.asarray(x, float)[order], np.asarray(y, float)[order]
    weights = None if w is None else np.asarray(w, float)[order]
    fitted = isotonic_regression(ys, weights=weights, increasing=True).x

    def predict(value: float) -> float:
        return float(np.interp(value, xs, fitted))

    return predict, xs.tolist(), fitted.tolist()


def _power_input(task: Task, pairs: list[dict[str, Any]]) -> dict[str, Any]:
    """The entry of `gamellm/harness/data/power.json` the graded designers' pairs with the
    heuristic give: their mean discordant rate (McNemar) or the mean standard deviation of
    their per-episode difference (paired t), over `pairs` episodes per pair."""
    episodes = int(min(p["episodes"] for p in pairs))
    planners = ["game-noisy (each noise level)", "heuristic"]
    if task.paired_metric is None:
        rates = [(p["won_only_by_a"] + p["won_only_by_b"]) / p["episodes"] for p in pairs]
        return {
            "test": "mcnemar",
            "discordant_rate": float(np.mean(rates)),
            "pairs": episodes,
            "planners": planners,
        }
    return {
        "test": "paired-t",
        "difference_sd": float(np.mean([p["sd"] for p in pairs])),
        "pairs": episodes,
        "planners": planners,
    }


def _pair(task: Task, a: str, b: str, ra: list, rb: list) -> dict[str, Any]:
    out = compare(task, a, b, ra, rb) or {}
    if task.paired_metric is not None:
        va, vb = _outcomes(task, ra), _outcomes(task, rb)
        out["sd"] = float(np.std(np.subtract(va, vb), ddof=1))
    return out


def probe_models(task: Task, base: Any, args: argparse.Namespace) -> list[dict[str, Any]]:
    """The probe-only rows: each model of --models (SPEC or SPEC@expected) on the bank."""
    only = []
    for spec in [m for m in args.models.split(",") if m]:
        model, _, scoring = spec.partition("@")
        design = base.replace(scoring=scoring or "greedy")
        client = make_client(model)  # the answer cache a `gamellm probe` of the same states shares
        decisions = None if model.startswith("null") else args.model_decisions
        probe = _probe(task, design, client, model, args, spec.replace(":", "-"), decisions)
        row = {
            key: probe[key]
            for key in (
                "rank_agreement",
                "game_regret",
                "direct_regret",
                "game_minus_direct",
                "tied_fraction",
                "invalid_fraction",
                "calls_per_decision",
                "tokens_per_decision",
                "decisions",
                "seconds",
                "seconds_per_decision",
            )
        }
        row = {"model": model, "scoring": design.scoring, **row}
        only.append(row)
        emit(kind="probe_only", task=task.name, **row)
    return only


def probe_levels(args: argparse.Namespace) -> None:
    """The graded designers and the models on the bank only: no episodes, no fit."""
    task = get_task(args.task)
    base = task.default_design
    rows = []
    for noise in [float(v) for v in args.noise.split(",")]:
        probe = _probe(
            task, base.replace(noise=noise), None, None, args, f"noise-{noise:g}", args.decisions
        )
        row = {key: probe[key] for key in ("rank_agreement", "game_regret", "tied_fraction")}
        rows.append({"noise": noise, **row})
        emit(kind="level_probe", task=task.name, noise=noise, **row)
    only = probe_models(task, base, args)
    out = Path(args.out) / f"probe-{task.name}.json"
    out.write_text(
        json.dumps({"task": task.name, "levels": rows, "probe_only": only}, indent=1) + "\n",
        encoding="utf-8",
    )


def calibrate(args: argparse.Namespace) -> None:
    task = get_task(args.task)
    levels = [float(v) for v in args.noise.split(",")]
    base = task.default_design
    played: dict[str, list] = {}
    for planner in ("heuristic", "game-rollout"):
        played[planner] = _play(task, planner, base, args, planner)
        emit(
            kind="reference",
            task=task.name,
            planner=planner,
            **_figure(task, _outcomes(task, played[planner])),
        )
    rows = []
    for noise in levels:
        design = base.replace(noise=noise)
        probe = _probe(task, design, None, None, args, f"noise-{noise:g}", args.decisions)
        name = f"game-noisy@{noise:g}"
        played[name] = _play(task, "game-noisy", design, args, f"noise-{noise:g}")
        figure = _figure(task, _outcomes(task, played[name]))
        row = {
            "noise": noise,
            "rank_agreement": probe["rank_agreement"],
            "game_regret": probe["game_regret"],
            "tied_fraction": probe["tied_fraction"],
            "success": figure,
        }
        rows.append(row)
        emit(kind="level", task=task.name, **row)
    pairs = []
    for row in rows:
        name = f"game-noisy@{row['noise']:g}"
        for other in ("heuristic", "game-rollout"):
            pair = _pair(task, name, other, played[name], played[other])
            pairs.append(pair)
            emit(kind="paired", task=task.name, **pair)
    rho = [r["rank_agreement"]["value"] for r in rows]
    success = [r["success"]["value"] for r in rows]
    predict, xs, fitted = isotonic(rho, success)
    emit(kind="fit", task=task.name, x=xs, fitted=fitted, on="rank_agreement")
    inside = 0
    for i, row in enumerate(rows):
        rest = [j for j in range(len(rows)) if j != i]
        held, _, _ = isotonic([rho[j] for j in rest], [success[j] for j in rest])
        guess = held(rho[i])
        low, high = row["success"]["ci95"]
        ok = low <= guess <= high
        inside += ok
        emit(
            kind="held_out",
            task=task.name,
            noise=row["noise"],
            rank_agreement=rho[i],
            predicted=guess,
            measured=row["success"]["value"],
            ci95=[low, high],
            inside=ok,
        )
    heuristic = _figure(task, _outcomes(task, played["heuristic"]))
    grid = np.linspace(min(rho), max(rho), 401)
    passing = [g for g in grid if predict(g) > heuristic["value"]]
    passing_high = [g for g in grid if predict(g) > heuristic["ci95"][1]]
    passing_low = [g for g in grid if predict(g) > heuristic["ci95"][0]]
    threshold = {
        "rank_agreement": passing[0] if passing else None,
        "interval": [
            passing_low[0] if passing_low else None,
            passing_high[0] if passing_high else None,
        ],
        "heuristic": heuristic,
        "verdict": (
            "even the noise-free graded designer does not pass the heuristic's figure"
            if not passing
            else "a designer above this rank agreement passes the heuristic's figure in the fit"
        ),
    }
    emit(kind="threshold", task=task.name, **threshold)
    emit(kind="held_out_summary", task=task.name, inside=inside, levels=len(rows))
    # each graded designer against the heuristic, the reference the comparisons are read by;
    # over the default grid's levels where the run has them all, so that a grid made denser
    # for the fit gives the two tasks' power figures the same designers
    power_levels = set(NOISE_LEVELS) if set(NOISE_LEVELS) <= set(levels) else set(levels)
    graded = {f"game-noisy@{noise:g}" for noise in power_levels}
    graded_pairs = [pair for pair in pairs if pair["b"] == "heuristic" and pair["a"] in graded]
    power = _power_input(task, graded_pairs)
    power["levels"] = sorted(power_levels)
    power["source"] = (
        f"python benchmarks/probe.py calibrate --task {task.name} --noise {args.noise} "
        + (
            f"--episodes {args.episodes} "
            if task.name == "poacher"
            else f"--generated {args.generated} "
        )
        + f"--seed {args.seed}"
    )
    emit(kind="power", task=task.name, **power)
    only = probe_models(task, base, args)
    result = {
        "task": task.name,
        "levels": rows,
        "fit": {"x": xs, "fitted": fitted},
        "threshold": threshold,
        "held_out": {"inside": inside, "levels": len(rows)},
        "power": power,
        "probe_only": only,
        "references": {
            p: _figure(task, _outcomes(task, played[p])) for p in ("heuristic", "game-rollout")
        },
    }
    out = Path(args.out) / f"calibration-{task.name}.json"
    out.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    draw(result, Path(args.out) / f"calibration-{task.name}.png")


def draw(result: dict[str, Any], path: Path) -> None:
    """Episode success against probe ρ and probe regret, with both intervals and the fit."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result["levels"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    label = "success rate" if result["task"] == "poacher" else "transport rate"
    for ax, key, words in (
        (axes[0], "rank_agreement", "probe rank agreement ρ"),
        (axes[1], "game_regret", "probe game regret"),
    ):
        for row in rows:
            x, y = row[key]["value"], row["success"]["value"]
            xerr = [[x - row[key]["ci95"][0]], [row[key]["ci95"][1] - x]]
            yerr = [[y - row["success"]["ci95"][0]], [row["success"]["ci95"][1] - y]]
            ax.errorbar(x, y, xerr=xerr, yerr=yerr, fmt="o", color="tab:blue", capsize=3)
            ax.annotate(
                f"σ={row['noise']:g}", (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8
            )
        if key == "rank_agreement":
            ax.plot(
                result["fit"]["x"],
                result["fit"]["fitted"],
                "-",
                color="tab:blue",
                alpha=0.6,
                label="isotonic fit",
            )
        refs = result["references"]
        same = refs["heuristic"]["value"] == refs["game-rollout"]["value"]
        drawn = [("heuristic", "tab:red")] + ([] if same else [("game-rollout", "tab:green")])
        for name, colour in drawn:
            ref = refs[name]
            text = "heuristic and game-rollout (equal)" if same else name
            ax.axhline(ref["value"], color=colour, lw=1, label=text)
            ax.axhspan(*ref["ci95"], color=colour, alpha=0.1)
        for index, row in enumerate(result["probe_only"]):
            if row[key] is not None:
                ax.axvline(row[key]["value"], color="grey", ls=":", lw=1)
                ax.annotate(
                    f"{row['model']} {row['scoring']}",
                    (row[key]["value"], 0.03 + 0.22 * index),
                    xycoords=("data", "axes fraction"),
                    xytext=(3, 0),
                    textcoords="offset points",
                    rotation=90,
                    fontsize=7,
                )
        ax.set_xlabel(words)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"episode {label}")
    axes[0].legend(fontsize=8, loc="lower right")
    fig.suptitle(f"{result['task']}: graded designers (game-noisy), probe score vs episodes")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def redraw(args: argparse.Namespace) -> None:
    """The figure again from OUT/calibration-TASK.json."""
    path = Path(args.out) / f"calibration-{args.task}.json"
    draw(json.loads(path.read_text(encoding="utf-8")), path.with_suffix(".png"))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("what", choices=["calibrate", "probe", "draw"])
    parser.add_argument("--task", choices=["poacher", "transport"], default="poacher")
    parser.add_argument("--noise", default=",".join(f"{v:g}" for v in NOISE_LEVELS))
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--generated", type=int, default=48)
    parser.add_argument("--seed", type=int, default=CALIBRATION_SEED)
    parser.add_argument("--bank", default=None)
    parser.add_argument("--decisions", type=int, default=None)
    parser.add_argument("--models", default=",".join(MODELS))
    parser.add_argument("--model-decisions", type=int, default=50)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", default="benchmarks/results/probe")
    args = parser.parse_args(argv)
    if len(args.noise.split(",")) < 2:
        parser.error("--noise: give at least two levels")
    Path(args.out).mkdir(parents=True, exist_ok=True)
    # the levels share many decision states: their reference tables are computed once
    os.environ.setdefault(CACHE_VARIABLE, str(Path(args.out) / "reference-cache"))
    {"probe": probe_levels, "draw": redraw, "calibrate": calibrate}[args.what](args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
