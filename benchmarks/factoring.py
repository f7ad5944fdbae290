"""What factoring costs: plan quality lost to the factored form, and numbers and tokens saved.

  python benchmarks/factoring.py fit [--bank FILE|shipped:TASK ...]
      On decision banks (default: every task's shipped two-agent bank), fit the best factored
      approximation of each state's reference values (least squares onto each agent's terms and
      each interacting pair's; and, as a yardstick, onto each agent's terms alone) and report
      its approximation regret: the regret, on the probe's
      scale ((best − value) / (best − mean) of the reference values), of the joint action that
      the fit's team optimum plays. Also the share of states where it plays a best joint action
      and the fit's R². Means with 95 % bootstrap intervals over states.
  python benchmarks/factoring.py graded [--bank FILE ...] [--noise 0,0.5,1,2,4,1000]
      The graded designer (`game-noisy`) in full and in factored mode at the same noise levels,
      probed on the same banks: rank agreement and regret of each, and their paired difference.
  python benchmarks/factoring.py cost [--models null:random,local] [--decisions 10]
      [--agents 2,3,4]
      Numbers asked, calls and tokens per decision against the team size (2, 3, 4 agents) for
      full and factored tables, on decisions of both tasks' variants (spread evenly over
      heuristic episodes from seed 200000, as many episodes as decisions), and the ratio the
      goal is stated in: 3 agents factored against 2 agents full. An answer that cannot fit
      the embedded model's context is counted as such, not asked.

  python benchmarks/factoring.py episodes --task poacher --option team=responder,responder,drone
      [--episodes 32] [--seed 200000] [--noise 0,1] [--reference-samples 64] [--workers 1]
      [--out DIR] [--rows heuristic,game-rollout,oracle]
      Episode success of heuristic, game-rollout and oracle and of the graded designer full
      and factored at each noise level (values from R rollouts), on the same seeds; each graded
      factored row against its full row and each graded row against the heuristic, paired.
      Run folders under DIR resume.

Every line is JSON with `benchmark` naming its kind. The embedded 135M model's rows prove the
pipeline, not judgement.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gamellm.cli.probe import bank_task_options
from gamellm.design import (
    DecisionPrompt,
    asked_pairs,
    design_factored_game,
    design_game,
    factored_count,
)
from gamellm.errors import GameLLMError
from gamellm.games.factored import fit_factored, team_optimum
from gamellm.harness.bank import load_bank, prepare
from gamellm.harness.episode import build_planner
from gamellm.harness.probe import run_probe
from gamellm.harness.probe_scores import estimate
from gamellm.harness.registry import get_task
from gamellm.harness.task import Task
from gamellm.llm import Usage, make_client
from gamellm.planners.reference import ReferenceTable, regret

NOISE_LEVELS = (0.0, 0.5, 1.0, 2.0, 4.0, 1000.0)
COST_SEED = 200000
#: the variants of each task by team size: the task option that makes it (empty: the default)
TEAMS: dict[str, dict[int, dict[str, str]]] = {
    "poacher": {
        2: {},
        3: {"team": "responder,responder,drone"},
        4: {"team": "responder,responder,drone,drone"},
    },
    "transport": {2: {}, 3: {"agents": "3"}, 4: {"agents": "4"}},
}


def emit(kind: str, **fields: Any) -> None:
    print(json.dumps({"benchmark": kind, **fields}), flush=True)


def _banks(paths: Sequence[str]) -> list[tuple[Task, Any, str]]:
    """(task, bank, source) for each bank file, or each task's shipped bank."""
    if not paths:
        out = []
        for name in ("poacher", "transport"):
            task = get_task(name)
            bank, source = load_bank(task, None)
            out.append((task, bank, source))
        return out
    found = []
    for path in paths:
        if path.startswith("shipped:"):
            task = get_task(path.split(":", 1)[1])
            bank, source = load_bank(task, None)
            found.append((task, bank, source))
            continue
        data = json.loads(_read_text(Path(path)))
        task = get_task(str(data["task"]))
        bank, source = load_bank(task, path)
        found.append((task, bank, source))
    return found


def _read_text(path: Path) -> str:
    import gzip

    raw = path.read_bytes()
    return gzip.decompress(raw).decode() if path.suffix == ".gz" else raw.decode()


def _team_size(bank: Any) -> int:
    return len(bank.states[0].options)


def approximation(
    reference: ReferenceTable, edges: Sequence[tuple[int, int]] | None = None
) -> dict[str, float] | None:
    """The factored fit of one state's values over `edges` (None: every pair; []: each agent
    on its own): its regret, whether it plays a best joint action, and its R² (None where every
    joint action is worth the same)."""
    if reference.spread <= 1e-12:
        return None
    fit = fit_factored(reference.value, edges)
    best = team_optimum(fit.game)
    chosen = {
        a: reference.options[a][k] for a, k in zip(reference.agents, best.profile, strict=True)
    }
    lost = regret(reference, chosen)
    return {
        "regret": float(lost or 0.0),
        "optimal": float(lost is not None and lost <= 1e-9),
        "r2": fit.r2,
    }


def run_fit(paths: Sequence[str]) -> None:
    for task, bank, source in _banks(paths):
        started = time.perf_counter()
        states = prepare(task, bank)
        # where three or more agents choose at once, a pair's table cannot hold everything
        choosing = [sum(len(v) > 1 for v in s.options.values()) for s in states]
        for subset in ("all", "three or more choose"):
            chosen = [s for s, c in zip(states, choosing, strict=True) if subset == "all" or c >= 3]
            for terms, edges in (("unary+pairwise", None), ("unary only", [])):
                rows = [approximation(s.reference, edges) for s in chosen]
                kept = [r for r in rows if r is not None]
                emit(
                    "factoring_fit",
                    task=task.name,
                    bank=source,
                    options=bank.build.options,
                    agents=_team_size(bank),
                    states_used=subset,
                    terms=terms,
                    states=len(rows),
                    no_spread=len(rows) - len(kept),
                    approximation_regret=_est([r["regret"] for r in kept], 1),
                    optimal_fraction=_est([r["optimal"] for r in kept], 2),
                    r2=_est([r["r2"] for r in kept], 3),
                    seconds=round(time.perf_counter() - started, 2),
                )


def _est(values: Sequence[float], seed: int) -> dict[str, Any] | None:
    out = estimate(list(values), seed=seed)
    return None if out is None else out.model_dump(mode="json")


def run_graded(paths: Sequence[str], levels: Sequence[float]) -> None:
    for task, bank, source in _banks(paths):
        for noise in levels:
            results = {}
            for scores in ("team", "factored"):
                design = task.default_design.replace(noise=noise, scores=scores)
                results[scores] = run_probe(task, bank, bank_source=source, design=design)
            full, parts = results["team"].answers, results["factored"].answers
            diffs = [
                b.game.regret - a.game.regret
                for a, b in zip(full, parts, strict=True)
                if a.game.regret is not None and b.game.regret is not None
            ]
            emit(
                "factoring_graded",
                task=task.name,
                bank=source,
                options=bank.build.options,
                agents=_team_size(bank),
                noise=noise,
                full=_probe_figures(results["team"].summary),
                factored=_probe_figures(results["factored"].summary),
                factored_minus_full_regret=_est(diffs, 4),
            )


def _probe_figures(summary: Any) -> dict[str, Any]:
    return {
        "rank_agreement": _dump(summary.rank_agreement),
        "regret": _dump(summary.game_regret),
        "scores_per_decision": _dump(summary.scores_per_decision),
    }


def _dump(value: Any) -> Any:
    return None if value is None else value.model_dump(mode="json")


def _prompts(
    task: Task, overrides: dict[str, str], decisions: int, episodes: int = 3
) -> list[DecisionPrompt]:
    """`decisions` decision prompts spread evenly over `episodes` heuristic episodes of the
    variant (seeds from 200000), so late decisions with more options count as well as early
    ones."""
    options = bank_task_options(task, [f"{k}={v}" for k, v in overrides.items()])
    planner = build_planner(task, "heuristic", options, None, task.default_design)
    adapter = task.adapter(task.default_design)
    found: list[DecisionPrompt] = []
    for episode in range(episodes):
        seed = COST_SEED + episode
        env = task.make_env(options, episode, seed, "heuristic")
        observations, infos = env.reset(seed=seed)
        planner.reset(seed)
        while env.agents:
            observation = observations[env.agents[0]]
            legal = {a: list(infos[a]["legal_actions"]) for a in env.agents}
            if len(legal) >= 2:
                found.append(adapter(observation, legal))
            observations, _, _, _, infos = env.step(planner.act(observation, legal))
    if len(found) <= decisions:
        return found
    picks = np.linspace(0, len(found) - 1, decisions).round().astype(int)
    return [found[int(k)] for k in picks]


def run_cost(
    models: Sequence[str], decisions: int, sizes: Sequence[int], tasks: Sequence[str]
) -> None:
    for name, variants in TEAMS.items():
        if name not in tasks:
            continue
        task = get_task(name)
        rows: dict[tuple[int, str, str], dict[str, Any]] = {}
        for agents, overrides in variants.items():
            if agents not in sizes:
                continue
            try:
                prompts = _prompts(task, overrides, decisions, episodes=max(3, decisions))
            except GameLLMError as exc:
                emit("factoring_cost", task=name, agents=agents, error=str(exc))
                continue
            for mode in ("full", "factored"):
                numbers = [_numbers(p, mode) for p in prompts]
                for model in models:
                    row = {
                        "task": name,
                        "agents": agents,
                        "options": overrides,
                        "scores": mode,
                        "model": model,
                        "decisions": len(prompts),
                        "options_per_agent": float(np.mean([np.mean(p.sizes) for p in prompts])),
                        "scores_per_decision": float(np.mean(numbers)),
                        **_cost(prompts, mode, model),
                    }
                    rows[(agents, mode, model)] = row
                    emit("factoring_cost", **row)
        for model in models:
            base, three = rows.get((2, "full", model)), rows.get((3, "factored", model))
            if (
                base
                and three
                and base.get("tokens_per_decision")
                and three.get("tokens_per_decision")
            ):
                emit(
                    "factoring_cost_ratio",
                    task=name,
                    model=model,
                    goal="3 agents factored <= 2 x 2 agents full",
                    scores_ratio=three["scores_per_decision"] / base["scores_per_decision"],
                    tokens_ratio=three["tokens_per_decision"] / base["tokens_per_decision"],
                    calls_ratio=three["calls_per_decision"] / base["calls_per_decision"],
                )


def _numbers(prompt: DecisionPrompt, mode: str) -> int:
    if mode == "factored":
        return factored_count(prompt.sizes, asked_pairs(prompt))
    return int(np.prod(prompt.sizes))


class _Counted:
    """A null model's backend whose messages and answers are counted in the embedded model's
    tokens (the contents only, no chat template): what the same exchange would cost a model."""

    def __init__(self, backend: Any, tokenizer: Any) -> None:
        self.backend, self.tokenizer = backend, tokenizer
        self.prompt_tokens = self.completion_tokens = 0

    def __getattr__(self, name: str) -> Any:
        return getattr(self.backend, name)

    def _count(self, text: str) -> int:
        return len(self.tokenizer.tokenize(text.encode(), add_bos=False))

    def generate(self, messages: Any, schema: Any, params: Any) -> Any:
        reply = self.backend.generate(messages, schema, params)
        self.prompt_tokens += sum(self._count(m["content"]) for m in messages)
        self.completion_tokens += self._count(reply.text)
        return reply


def _tokenizer() -> Any:
    from gamellm.llm.backends.local import LocalBackend

    return LocalBackend().load()


def _cost(prompts: Sequence[DecisionPrompt], mode: str, model: str) -> dict[str, Any]:
    """Calls, tokens and seconds per decision of one model (a null model's tokens counted with
    the embedded model's tokenizer); decisions whose answer cannot fit the embedded model's
    context are counted apart."""
    client = make_client(model, cache=False)
    counted = None
    if model.startswith("null"):
        counted = _Counted(client.backend, _tokenizer())
        client.backend = counted
    usages, skipped, failed, seconds = [], 0, 0, 0.0
    for prompt in prompts:
        numbers = _numbers(prompt, mode)
        if model.startswith("local") and numbers * 6 > 7000:
            skipped += 1  # the answer alone would not fit the 8192-token context
            continue
        usage = Usage()
        started = time.perf_counter()
        try:
            if mode == "factored":
                design_factored_game(prompt, client, usage=usage)
            else:
                design_game(prompt, client, usage=usage)
        except GameLLMError as exc:
            failed += 1
            print(f"{model} {mode}: {exc}", file=sys.stderr)
        seconds += time.perf_counter() - started
        usages.append(usage)
    n = len(usages)
    if counted is not None and n:
        return {
            "measured": n,
            "too_long_for_context": skipped,
            "failed": failed,
            "calls_per_decision": sum(u.calls for u in usages) / n,
            "prompt_tokens_per_decision": counted.prompt_tokens / n,
            "completion_tokens_per_decision": counted.completion_tokens / n,
            "tokens_per_decision": (counted.prompt_tokens + counted.completion_tokens) / n,
            "tokens_counted_by": "the embedded model's tokenizer (message contents)",
            "seconds_per_decision": round(seconds / n, 3),
        }
    return {
        "measured": n,
        "too_long_for_context": skipped,
        "failed": failed,
        "calls_per_decision": sum(u.calls for u in usages) / n if n else None,
        "prompt_tokens_per_decision": sum(u.prompt_tokens for u in usages) / n if n else None,
        "completion_tokens_per_decision": sum(u.completion_tokens for u in usages) / n
        if n
        else None,
        "tokens_per_decision": sum(u.prompt_tokens + u.completion_tokens for u in usages) / n
        if n
        else None,
        "seconds_per_decision": round(seconds / n, 3) if n else None,
    }


def run_episodes(
    task_name: str,
    overrides: dict[str, str],
    episodes: int,
    seed: int,
    levels: Sequence[float],
    samples: int,
    workers: int,
    out: Path,
    rows_asked: Sequence[str] = ("heuristic", "game-rollout", "oracle"),
) -> None:
    """Episode success of the reference rows and of the graded designer full and factored at
    each noise level, on the same seeds, every pair compared (McNemar / paired difference)."""
    from gamellm.harness import run_experiment
    from gamellm.harness.paired import compare

    task = get_task(task_name)
    options = bank_task_options(task, [f"{k}={v}" for k, v in overrides.items()])
    rows: dict[str, list[Any]] = {}
    plans: list[tuple[str, str, Any]] = [(name, name, task.default_design) for name in rows_asked]
    for noise in levels:
        for scores in ("team", "factored"):
            design = task.default_design.replace(
                noise=noise, scores=scores, reference_samples=samples
            )
            plans.append((f"game-noisy {scores} noise {noise:g}", "game-noisy", design))
    for label, planner, design in plans:
        started = time.perf_counter()
        result = run_experiment(
            task,
            [planner],
            episodes=episodes,
            seed=seed,
            options=options,
            design=design,
            out_dir=out / label.replace(" ", "-"),
            resume=True,
            workers=workers,
        )
        rows[label] = result.records[planner]
        summary = result.summaries[0].to_json() if hasattr(result.summaries[0], "to_json") else {}
        emit(
            "factoring_episodes",
            task=task.name,
            options=overrides,
            row=label,
            episodes=len(rows[label]),
            seeds=[seed, seed + episodes - 1],
            success_rate=summary.get("success_rate", summary.get("transport_rate")),
            ci95=summary.get("ci95"),
            seconds=round(time.perf_counter() - started, 1),
        )
    labels = list(rows)
    for i, a in enumerate(labels):
        for b in labels[i + 1 :]:
            factored_vs_full = a.startswith("game-noisy team") and b == a.replace(
                "team", "factored"
            )
            against_heuristic = a == "heuristic" and b.startswith("game-noisy")
            if factored_vs_full or against_heuristic:
                pair = compare(task, a, b, rows[a], rows[b]) or {}
                emit("factoring_episodes_paired", task=task.name, **{"a": a, "b": b, **pair})


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    fit = sub.add_parser("fit")
    fit.add_argument("--bank", action="append", default=[])
    graded = sub.add_parser("graded")
    graded.add_argument("--bank", action="append", default=[])
    graded.add_argument("--noise", default=",".join(f"{v:g}" for v in NOISE_LEVELS))
    cost = sub.add_parser("cost")
    cost.add_argument("--models", default="null:random,local")
    cost.add_argument("--decisions", type=int, default=10)
    cost.add_argument("--agents", default="2,3,4", help="team sizes to measure")
    cost.add_argument("--tasks", default="poacher,transport")
    eps = sub.add_parser("episodes")
    eps.add_argument("--task", default="poacher")
    eps.add_argument("--option", action="append", default=[], metavar="NAME=VALUE")
    eps.add_argument("--episodes", type=int, default=32)
    eps.add_argument("--seed", type=int, default=200000)
    eps.add_argument("--noise", default="0,1")
    eps.add_argument("--reference-samples", type=int, default=64)
    eps.add_argument("--workers", type=int, default=1)
    eps.add_argument("--out", default="factoring-episodes")
    eps.add_argument("--rows", default="heuristic,game-rollout,oracle", help="reference rows")
    args = parser.parse_args(argv)
    if args.what == "episodes":
        overrides = dict(item.split("=", 1) for item in args.option)
        run_episodes(
            args.task,
            overrides,
            args.episodes,
            args.seed,
            [float(v) for v in args.noise.split(",")],
            args.reference_samples,
            args.workers,
            Path(args.out),
            args.rows.split(","),
        )
        return 0
    if args.what == "fit":
        run_fit(args.bank)
    elif args.what == "graded":
        run_graded(args.bank, [float(v) for v in args.noise.split(",")])
    else:
        sizes = [int(v) for v in args.agents.split(",")]
        run_cost(args.models.split(","), args.decisions, sizes, args.tasks.split(","))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
