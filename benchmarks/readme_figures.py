"""The README's figures, written from the recorded benchmark results, never by hand.

  python benchmarks/readme_figures.py           print the generated blocks
  python benchmarks/readme_figures.py --write   replace them in README.md
  python benchmarks/readme_figures.py --check   exit 1 if README.md differs from the results

Each block sits between `<!-- figures:NAME -->` and `<!-- /figures:NAME -->` in the README and
is rebuilt from benchmarks/results/*.jsonl (see benchmarks/record.py), so the front page shows
what the benchmarks printed; tests/docs/test_examples.py runs the check.
"""

from __future__ import annotations

import json
import re
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
README = ROOT / "README.md"
Lines = list[dict[str, Any]]


def load(name: str) -> tuple[dict[str, Any], Lines]:
    """The stamp and the lines of one recorded result file."""
    stamp: dict[str, Any] = {}
    lines: Lines = []
    path = RESULTS / f"{name}.jsonl"
    if not path.exists():
        raise SystemExit(f"readme_figures: no {path.relative_to(ROOT)}; record it (record.py)")
    for text in path.read_text(encoding="utf-8").splitlines():
        if text.strip():
            line = json.loads(text)
            if "stamp" in line:
                stamp = line["stamp"]
            else:
                lines.append(line)
    return stamp, lines


def kind(line: dict[str, Any]) -> str:
    return str(line.get("benchmark") or line.get("bench") or "")


def pick(lines: Lines, name: str, **match: Any) -> dict[str, Any]:
    """The one line of kind `name` whose fields equal `match`."""
    found = [x for x in lines if kind(x) == name and all(x.get(k) == v for k, v in match.items())]
    if len(found) != 1:
        raise SystemExit(f"readme_figures: {len(found)} lines of {name} {match}, expected one")
    return found[0]


def pct(value: float) -> str:
    return f"{100 * value:.1f} %"


def ci_pct(ci: Iterable[float] | None) -> str:
    if not ci:
        return "–"
    lo, hi = ci
    return f"[{100 * lo:.1f}, {100 * hi:.1f}]"


def ci_num(ci: Iterable[float] | None, signed: bool = False) -> str:
    if not ci:
        return "–"
    lo, hi = ci
    return f"[{lo:+.3f}, {hi:+.3f}]" if signed else f"[{lo:.3f}, {hi:.3f}]"


def table(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    out += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(out)


def stamp_note(stamp: dict[str, Any]) -> str:
    return f"recorded {stamp.get('date')} at `{stamp.get('commit')}`, `{stamp.get('command')}`"


# ---------------------------------------------------------------------------------------------

#: rows are named by their planner ids, as the CLI tables, sweeps and JSON name them
ROW_LABELS = {
    "single": "`single` (one agent)",
    "game-rollout": "`game-rollout` (no LLM)",
    "oracle": "`oracle` (full information, reference)",
}


def row_label(row: str) -> str:
    """A planner row of a table, by its id."""
    return ROW_LABELS.get(row, f"`{row}`")


def label(line: dict[str, Any]) -> str:
    if not line.get("model"):
        return row_label(line["row"])
    text = f"`{line['planner']}`, `{line['model']}`, {line['scoring']}"
    if line.get("partial"):
        first, last = line["seeds"]
        text += f" (**partial**: {line['episodes']} episodes, seeds {first}–{last})"
    return text


def _game_vs_direct(pairs: list[dict[str, Any]], describe: Callable[[dict[str, Any]], str]) -> str:
    """One sentence: Game-LLM against Direct-LLM with the same model and scoring, per model."""
    same = [
        x
        for x in pairs
        if x["a"].startswith("game-llm ") and x["b"] == "direct-llm " + x["a"][len("game-llm ") :]
    ]
    if not same:
        return ""
    parts = [
        f"`{x['a'][len('game-llm ') :]}` {describe(x)}"
        + (
            " — the embedded 135M model: a pipeline check, not judgement"
            if x["a"].split()[1].startswith("local")
            else ""
        )
        for x in same
    ]
    return "\n\n**`game-llm` vs `direct-llm`**, the same model and scoring on the same seeds: " + (
        "; ".join(parts) + "."
    )


def poacher_block() -> str:
    stamp, lines = load("poacher-comparison")
    rows = [x for x in lines if kind(x) == "poacher-comparison"]
    paired = {(x["a"], x["b"]): x for x in lines if kind(x) == "poacher-paired"}
    first = rows[0]
    body = []
    for row in rows:
        versus = paired.get((row["row"], "heuristic"))
        vs = (
            f"{versus['won_only_by_a']} / {versus['won_only_by_b']}, p = {versus['mcnemar_p']:.2g}"
            + ("" if versus["episodes"] == row["episodes"] else f" ({versus['episodes']} paired)")
            if versus
            else ""
        )
        tied = row.get("tied_cell_fraction")
        body.append(
            [
                label(row),
                pct(row["success_rate"]),
                ci_pct(row["ci95"]),
                f"{row['poaches']} / {row['interceptions']} / {row['secured']}",
                "" if tied is None else pct(tied),
                vs,
            ]
        )
    head = [
        "planner",
        "success",
        "95 % CI",
        "poached / intercepted / secured",
        "tied cells",
        "vs heuristic: won only by each, McNemar",
    ]
    seeds = first["seeds"]
    versus_direct = _game_vs_direct(
        list(paired.values()),
        lambda x: (
            f"{x['won_only_by_a']} / {x['won_only_by_b']} episodes won only by each "
            f"(McNemar p = {x['mcnemar_p']:.2g}, {x['episodes']} paired)"
        ),
    )
    return (
        f"**Stop-the-Poacher**, {first['episodes']} episodes, seeds {seeds[0]}–{seeds[1]} "
        f"({stamp_note(stamp)}; paper, N = 64: Random 14 %, Heuristic 81.25 %, Direct LLM "
        "68.7 %, Game LLM 85.94 %):\n\n" + table(head, body) + versus_direct
    )


def transport_block() -> str:
    stamp, lines = load("transport-comparison")
    rows = [x for x in lines if kind(x) == "transport-comparison"]
    both = {
        (x["a"], x["b"]): x
        for x in lines
        if kind(x) == "transport-paired" and x.get("split") == "both"
    }
    by_row: dict[str, dict[str, dict[str, Any]]] = {}
    for row in rows:
        by_row.setdefault(row["row"], {})[row["split"]] = row
    body = []
    for name, splits in by_row.items():
        lay, gen = splits.get("layouts"), splits.get("generated")
        versus = both.get((name, "heuristic"))
        ref = lay or gen
        assert ref is not None
        only = " (**partial**: the layouts only)" if gen is None and ref.get("model") else ""
        body.append(
            [
                label(ref) + only,
                "–" if lay is None else f"{lay['transport_rate']:.3f} {ci_num(lay['ci95'])}",
                "–" if lay is None or lay.get("ei") is None else pct(lay["ei"]),
                "–" if gen is None else f"{gen['transport_rate']:.3f} {ci_num(gen['ci95'])}",
                ""
                if versus is None
                else f"{versus['mean_difference']:+.3f} {ci_num(versus['ci95'], True)}",
            ]
        )
    gen_count = next(x["episodes"] for x in rows if x["split"] == "generated")
    seed = rows[0]["seed"]
    head = [
        "planner",
        "TR, 24 test layouts",
        "EI",
        f"TR, {gen_count} generated houses",
        "vs heuristic, paired TR difference (both)",
    ]
    versus_direct = _game_vs_direct(
        list(both.values()),
        lambda x: (
            f"TR difference {x['mean_difference']:+.3f} {ci_num(x['ci95'], True)} over "
            f"{x['episodes']} paired episodes (layouts and houses)"
        ),
    )
    return (
        f"**Household transport**, the 24 test layouts and {gen_count} generated houses from "
        f"seed {seed} ({stamp_note(stamp)}; paper: Direct LLM TR 0.64 / EI 19 %, Game LLM "
        "0.67 / 22 %):\n\n" + table(head, body) + versus_direct
    )


def bias_block() -> str:
    stamp, lines = load("poacher-bias")
    body = []
    for row in (x for x in lines if kind(x) == "poacher-comparison" and x.get("model")):
        body.append(
            [label(row), row["option_order"], pct(row["success_rate"]), ci_pct(row["ci95"])]
        )
    first = next(x for x in lines if kind(x) == "poacher-comparison")
    return (
        f"**Position bias** of a model with no judgement (`null:first`), {first['episodes']} "
        f"Stop-the-Poacher episodes ({stamp_note(stamp)}):\n\n"
        + table(["planner", "option order", "success", "95 % CI"], body)
    )


def comparison() -> str:
    return "\n\n".join([poacher_block(), transport_block(), bias_block()])


# ---------------------------------------------------------------------------------------------


def headline() -> str:
    rows: list[list[str]] = []

    def add(figure: str, measured: Callable[[], str], command: str) -> None:
        rows.append([figure, measured(), f"`{command}`"])

    _, nf = load("normal-form")
    add(
        "all pure equilibria, 4 players 32⁴",
        lambda: (lambda x: f"{x['gamellm_ms']:.1f} ms, {x['ratio']:.0f}× pygambit enumpure")(
            pick(nf, "pure", shape=[32, 32, 32, 32])
        ),
        "benchmarks/normal_form.py",
    )
    add(
        "one Nash equilibrium, 50×50 (integer payoffs 0–9)",
        lambda: (lambda x: f"{x['gamellm_ms']:.1f} ms median, {x['ratio']:.1f}× pygambit lcp")(
            pick(nf, "one-nash", shape=[50, 50], payoffs="integer 0-9")
        ),
        "benchmarks/normal_form.py",
    )
    for name, text, command in HEADLINES:
        add(name, lambda t=text: t(), command)
    return table(["figure", "measured", "command"], rows)


def _from(name: str, build: Callable[[Lines], str]) -> Callable[[], str]:
    return lambda: build(load(name)[1])


def _llm_answer(lines: Lines) -> str:
    cold = pick(lines, "llm.cold_load")
    answer = pick(lines, "llm.structured_answer")
    return (
        f"cold load {cold['load_s']:.2f} s; one schema-valid answer {answer['median_s']:.2f} s "
        f"median, {answer['ratio_vs_raw']:.2f}× the time of llama.cpp's own grammar decoding"
    )


def _decoders(lines: Lines) -> str:
    cases = [x for x in lines if kind(x) == "llm.decoders"]
    return ", ".join(f"{x['speedup']:.1f}× ({x['case']})" for x in cases)


def _drafts(lines: Lines) -> str:
    cases = [x for x in lines if kind(x) == "llm.drafts"]
    return ", ".join(
        f"{x['speedup']:.1f}× ({x['case']}, {x['plain_passes']} → {x['drafts_passes']} passes)"
        for x in cases
    )


def _episodes(lines: Lines) -> str:
    rows = [x for x in lines if kind(x) == "poacher-episodes" and x["workers"] == 1]
    ratio = {x["planner"]: x["ratio"] for x in lines if kind(x).endswith("one-at-a-time")}
    return "; ".join(
        f"{x['planner']} {x['seconds']:.1f} s ({ratio[x['planner']]:.1f}× one at a time)"
        for x in rows
    )


def _calibration(lines: Lines) -> str:
    rows = [x for x in lines if kind(x) == "poacher-calibration" and x["split"] == "check"]
    return ", ".join(f"{x['planner']} {pct(x['success_rate'])}" for x in rows) + (
        f" (seeds {rows[0]['seeds'][0]}–{rows[0]['seeds'][1]}; targets 14 ± 4, 81 ± 4, ≥ 90)"
    )


def _rollout(lines: Lines) -> str:
    x = pick(lines, "poacher-rollout")
    return (
        f"{pct(x['rollout']['success_rate'])} vs the heuristic's "
        f"{pct(x['heuristic']['success_rate'])} ({x['won_only_by_rollout']} / "
        f"{x['won_only_by_heuristic']} won only by each), {x['seconds_per_decision']:.2f} s "
        "per decision"
    )


def _transport(lines: Lines) -> str:
    rows = {x["planner"]: x for x in lines if kind(x) == "transport_24_episodes"}
    return (
        f"TR single {rows['single']['transport_rate']:.3f}, heuristic "
        f"{rows['heuristic']['transport_rate']:.3f} (EI {pct(rows['heuristic']['ei'])}), "
        f"game-rollout {rows['game-rollout']['transport_rate']:.3f}, oracle "
        f"{rows['game-rollout-oracle']['transport_rate']:.3f}"
    )


def _trajectory(lines: Lines) -> str:
    b1 = next(x for x in lines if x.get("problem") == "B1" and x.get("solver") == "gamellm")
    ratio = next(x for x in lines if x.get("problem") == "B1" and "speedup" in x)
    mpc = next(x for x in lines if x.get("problem") in ("B2", "B2-MPC") and "mpc_rate_hz" in x)
    compiled = " (compiled kernels, `GAMELLM_JIT=1`)" if b1.get("jit") == "on" else ""
    peer = next((x for x in lines if x.get("problem") == "B1" and x.get("solver") == "pydgens"), {})
    peer_s = f"{peer.get('warm_median_ms', float('nan')) / 1000:.2f} s a solve"
    floor = f", {b1['floor_ratio']:.2f}× its linear-algebra floor" if "floor_ratio" in b1 else ""
    return (
        f"B1 warm solve {b1['warm_median_ms']:.1f} ms median{compiled}{floor}, "
        f"{ratio['speedup']:.0f}× pydgens iLQ in the same run ({peer_s}); B2 MPC "
        f"{mpc['mpc_rate_hz']:.0f} Hz (worst step {mpc['mpc_max_ms']:.1f} ms)"
    )


def _tuning(lines: Lines) -> str:
    rows = [x for x in lines if kind(x) == "tuning"]
    base = [x for x in rows if x["tuner"] == "baseline"]
    llm = [x for x in rows if x["tuner"] == "llm"]
    met_base = sum(1 for x in base if x["success_rate"] == 1.0)
    rounds = [r for x in base for r in x["rounds_to_success"] if r is not None]
    met_llm = sum(1 for x in llm if x["success_rate"] == 1.0)
    times = [x["round_s_mean"] for x in llm]
    text = (
        f"baseline tuner: {met_base} / {len(base)} scenarios met on every seed, "
        f"{sum(rounds) / max(len(rounds), 1):.1f} rounds on average"
    )
    if llm:
        text += (
            f"; embedded LLM tuner: {met_llm} / {len(llm)} met within {llm[0]['cap']} rounds, "
            f"{min(times):.1f}–{max(times):.1f} s a round (a 135M model: a pipeline check)"
        )
    return text


def _studio(lines: Lines) -> str:
    x = pick(lines, "studio_design_to_drawn_summary")
    weight = pick(lines, "studio_page_weight")
    where = "in Chromium" if x["drawn"] else "through the API"
    return (
        f"Design to drawn round, {where}: {x['overhead_ms_median']:.0f} ms median over the "
        f"solve (max {x['overhead_ms_max']:.0f} ms, goal ≤ 300 ms), {x['rounds']} rounds; "
        f"page {weight['js_css_kb']:.0f} KB of JS and CSS, nothing loaded from elsewhere"
    )


def _sweep(lines: Lines) -> str:
    engines = {x["engine"]: x for x in lines if kind(x) == "sweep-engines"}
    peer, local, ray = engines["commands"], engines["local"], engines["ray"]
    limiter = pick(lines, "sweep-limiter")
    return (
        f"{peer['seconds']:.0f} s as task commands, {local['seconds']:.0f} s on the local "
        f"engine, {ray['seconds']:.0f} s on local Ray ({ray['startup_s']:.0f} s start-up); "
        f"a limit of {limiter['limit']} calls held across {limiter['ray_tasks']} Ray tasks "
        f"(at most {limiter['max_in_flight']} in flight, {limiter['unlimited_max_in_flight']} "
        "without it)"
    )


HEADLINES: list[tuple[str, Callable[[], str], str]] = [
    ("embedded model (SmolLM2-135M)", _from("llm", _llm_answer), "benchmarks/llm.py --repeats 3"),
    ("schema filler vs llama.cpp's grammar", _from("llm", _decoders), "benchmarks/llm.py"),
    ("schema filler's guessed continuations vs none", _from("llm", _drafts), "benchmarks/llm.py"),
    (
        "1000 Stop-the-Poacher episodes",
        _from("planning-speed", _episodes),
        "benchmarks/planning.py speed",
    ),
    (
        "calibration on check seeds",
        _from("planning-calibration", _calibration),
        "benchmarks/planning.py calibration",
    ),
    (
        "game-rollout vs heuristic, 200 fresh seeds",
        _from("planning-rollout", _rollout),
        "benchmarks/planning.py rollout --episodes 200 --seed 200000",
    ),
    (
        "transport, 24 test layouts, seeds 0–23",
        _from("transport", _transport),
        "benchmarks/transport.py",
    ),
    (
        "trajectory games",
        _from("trajectory", _trajectory),
        "benchmarks/trajectory.py --jit --scaling --peer-python PEER_PYTHON",
    ),
    ("cost tuner, shipped scenarios", _from("tuning", _tuning), "benchmarks/tuning.py"),
    ("studio", _from("studio", _studio), "benchmarks/studio.py --rounds 5"),
    (
        "sweep, 4 planners × 1000 episodes",
        _from("sweep", _sweep),
        "benchmarks/sweep.py all --episodes 1000",
    ),
]


# ---------------------------------------------------------------------------------------------
# The probe: graded designers (calibration) and models on the decision banks


def _est(value: dict[str, Any] | None, percent: bool = False) -> str:
    if not value:
        return "–"
    if percent:
        return f"{pct(value['value'])} {ci_pct(value['ci95'])}"
    return f"{value['value']:.3f} {ci_num(value['ci95'])}"


def _probe_rows(lines: Lines, task: str) -> list[list[str]]:
    rows = []
    for line in (x for x in lines if kind(x) == "probe_only" and x["task"] == task):
        name = f"`{line['model']}`, {line['scoring']}"
        if line["model"] == "local":
            name += " (135M: a pipeline check)"
        rows.append(
            [
                name,
                _est(line["rank_agreement"]),
                _est(line["game_regret"]),
                _est(line["direct_regret"]),
                _est(line["game_minus_direct"]),
                f"{line['calls_per_decision']['value']:.1f}",
                f"{line['seconds_per_decision']:.2f} s",
                str(line["decisions"]),
            ]
        )
    return rows


PROBE_HEADER = [
    "model",
    "rank agreement ρ",
    "Game regret",
    "Direct regret",
    "Game − Direct",
    "calls / decision",
    "time / decision",
    "decisions",
]


#: how each task's calibration is introduced: its title, what the levels played, the figure
CALIBRATIONS = {
    "poacher": (
        "Stop-the-Poacher",
        "played on {episodes} episodes from seed 200000",
        "episode success",
    ),
    "transport": (
        "Household transport",
        "played on {episodes} episodes: the 24 test layouts and 48 houses generated from seed "
        "200000",
        "transport rate",
    ),
}


def _paired_sentence(pairs: Lines) -> str:
    """The noise-free graded designer against the references, as one sentence."""
    said = []
    for x in pairs:
        if "won_only_by_a" in x:
            said.append(
                f"against {x['b']} {x['won_only_by_a']} / {x['won_only_by_b']} episodes won only "
                f"by each (McNemar p = {x['mcnemar_p']:.2g})"
            )
        else:
            said.append(
                f"against {x['b']} a mean difference of {100 * x['mean_difference']:+.1f} points "
                f"{ci_pct(x['ci95'])} (paired, {x['episodes']} episodes)"
            )
    return f"The noise-free graded designer on the same episodes: {'; '.join(said)}."


def _calibration_parts(task: str, stamp: dict[str, Any], lines: Lines) -> list[str]:
    """A task's calibration: the graded designers' table, the held-out check, the threshold,
    the noise-free designer's paired comparisons and the probe-only models."""
    title, played, figure = CALIBRATIONS[task]
    refs = {x["planner"]: x for x in lines if kind(x) == "reference"}
    levels = [x for x in lines if kind(x) == "level"]
    level_rows = [
        [
            f"`game-noisy --noise {line['noise']:g}`",
            _est(line["rank_agreement"]),
            _est(line["game_regret"]),
            _est(line["success"], percent=True),
        ]
        for line in levels
    ]
    for name in ("heuristic", "game-rollout"):
        if name in refs:
            ref = refs[name]
            level_rows.append(
                [row_label(name), "–", "–", f"{pct(ref['value'])} {ci_pct(ref['ci95'])}"]
            )
    held = [x for x in lines if kind(x) == "held_out"]
    inside = sum(1 for x in held if x["inside"])
    threshold = next((x for x in lines if kind(x) == "threshold"), None) or {}
    episodes = levels[0]["success"]["episodes"] if levels else 0
    parts = [
        f"**{title}, graded designers**, probed on the shipped bank (200 states) and "
        f"{played.format(episodes=episodes)} ({stamp_note(stamp)}):",
        table(["designer", "probe ρ", "probe Game regret", figure], level_rows),
    ]
    if levels:
        need = threshold.get("rank_agreement")
        parts.append(
            f"Held-out check: the monotone fit on the other levels predicts a level's {figure} "
            f"inside its measured interval for **{inside} of {len(held)}** levels. "
            + (
                f"A designer needs a probe ρ of about {need:.2f} for the fit to pass the "
                f"heuristic's {pct(threshold['heuristic']['value'])}."
                if need is not None
                else "Even the noise-free graded designer does not pass the heuristic in the "
                "fit: on this task no designer can be shown to beat the heuristic."
            )
        )
    clean = [x for x in lines if kind(x) == "paired" and x.get("a") == "game-noisy@0"]
    if clean:
        parts.append(_paired_sentence(clean))
    probe_rows = _probe_rows(lines, task)
    if probe_rows:
        parts += [
            "Models, probed only (the same bank; wall time per decision on the 2 cores the "
            "recording shared with the other probes, cached answers included):",
            table(PROBE_HEADER, probe_rows),
        ]
    return parts


def probe_block() -> str:
    stamp, lines = load("probe-poacher")
    parts = _calibration_parts("poacher", stamp, lines)
    c_stamp, c_lines = load("probe-cost")
    cost = c_lines[0]
    _, rows = load("poacher-comparison")
    episodes_calls = sum(
        x.get("llm_calls", 0)
        for x in rows
        if x.get("model") == "local"
        and x.get("planner") in ("game-llm", "direct-llm")
        and x.get("scoring") == "expected"
    )
    parts.append(
        f"What a probe costs: the embedded model (greedy) probed {cost['decisions']} "
        f"Stop-the-Poacher decisions in {cost['seconds'] / 60:.1f} min on 2 cores with no cached "
        f"answer ({cost['calls_per_decision']['value']:.0f} calls and "
        f"{cost['tokens_per_decision']['value']:.0f} tokens a decision; {stamp_note(c_stamp)}); "
        f"the 200-episode comparison of its Game-LLM and Direct-LLM rows (expected scoring) made "
        f"{episodes_calls} calls."
    )
    t_stamp, t_lines = load("probe-transport")
    parts += _calibration_parts("transport", t_stamp, t_lines)
    return "\n\n".join(parts)


# ---------------------------------------------------------------------------------------------
# Teams past two: what factoring saves and what it loses


def _cost_rows(lines: Lines, task: str) -> list[list[str]]:
    rows = []
    for line in (x for x in lines if kind(x) == "factoring_cost" and x["task"] == task):
        if line["model"] != "null:random":
            continue
        local = next(
            (
                x
                for x in lines
                if kind(x) == "factoring_cost"
                and (x["task"], x["agents"], x["scores"], x["model"])
                == (task, line["agents"], line["scores"], "local")
            ),
            {},
        )
        measured = local.get("measured") or 0
        local_tokens = (
            f"{local['tokens_per_decision']:.0f}"
            if measured and local.get("tokens_per_decision") is not None
            else "does not fit its 8192-token context"
        )
        if measured and local.get("too_long_for_context"):
            local_tokens += f" ({local['too_long_for_context']} of {local['decisions']} too long)"
        rows.append(
            [
                str(line["agents"]),
                line["scores"],
                f"{line['scores_per_decision']:.0f}",
                f"{line['calls_per_decision']:.0f}",
                f"{line['tokens_per_decision']:.0f}",
                local_tokens,
            ]
        )
    return rows


def _fit_rows(lines: Lines) -> list[list[str]]:
    rows = []
    for line in lines:
        if kind(line) != "factoring_fit" or line["states_used"] != "all":
            continue
        rows.append(
            [
                f"{line['task']}, {line['agents']} agents",
                line["terms"],
                str(line["states"] - line["no_spread"]),
                _est(line["approximation_regret"]),
                _est(line["optimal_fraction"], percent=True),
                _est(line["r2"]),
            ]
        )
    return rows


def _graded_rows(lines: Lines) -> list[list[str]]:
    rows = []
    for line in (x for x in lines if kind(x) == "factoring_graded"):
        full, parts = line["full"], line["factored"]
        rows.append(
            [
                f"{line['task']}, {line['agents']} agents",
                f"{line['noise']:g}",
                f"{full['scores_per_decision']['value']:.0f} / "
                f"{parts['scores_per_decision']['value']:.0f}",
                f"{_est(full['rank_agreement'])} / {_est(parts['rank_agreement'])}",
                f"{_est(full['regret'])} / {_est(parts['regret'])}",
                _est(line["factored_minus_full_regret"]),
            ]
        )
    return rows


def factoring_block() -> str:
    c_stamp, c_lines = load("factoring-cost")
    f_stamp, f_lines = load("factoring-fit")
    g_stamp, g_lines = load("factoring-graded")
    parts = []
    for task, title in (("poacher", "Stop-the-Poacher"), ("transport", "household transport")):
        ratio = next(
            (
                x
                for x in c_lines
                if kind(x) == "factoring_cost_ratio" and x["task"] == task and x["model"] == "local"
            ),
            None,
        )
        rows = _cost_rows(c_lines, task)
        if not rows:
            continue
        text = (
            f"**What a decision costs, {title}** (decisions spread over heuristic episodes from "
            f"seed 200000; tokens as the embedded model counts them; {stamp_note(c_stamp)}):"
        )
        parts += [
            text,
            table(
                [
                    "agents",
                    "scores",
                    "numbers asked",
                    "calls",
                    "tokens (null:random)",
                    "tokens (embedded model)",
                ],
                rows,
            ),
        ]
        if ratio is not None:
            parts.append(
                f"Three agents factored against two agents full: {ratio['scores_ratio']:.2f}× the "
                f"numbers, {ratio['tokens_ratio']:.2f}× the tokens (goal: at most 2×)."
            )
    parts += [
        f"**What factoring loses**: the best factored fit of each bank state's reference values, "
        f"played (regret on the probe's scale; {stamp_note(f_stamp)}):",
        table(
            ["bank", "terms", "states", "regret", "plays a best joint action", "R²"],
            _fit_rows(f_lines),
        ),
        f"**The graded designer, full table / factored**, at the same noise on the same banks "
        f"({stamp_note(g_stamp)}):",
        table(
            ["bank", "noise", "numbers asked", "probe ρ", "probe regret", "factored − full regret"],
            _graded_rows(g_lines),
        ),
    ]
    if not (RESULTS / "factoring-episodes.jsonl").exists():
        return "\n\n".join(parts)
    e_stamp, e_lines = load("factoring-episodes")
    rows = [
        [
            x["row"],
            str(x["episodes"]),
            f"{pct(x['success_rate'])} {ci_pct(x['ci95'])}",
        ]
        for x in e_lines
        if kind(x) == "factoring_episodes"
    ]
    pairs = "; ".join(
        f"{x['b']} against {x['a']}: {x['won_only_by_b']} / {x['won_only_by_a']} episodes won "
        f"only by each (McNemar p = {x['mcnemar_p']:.2g})"
        for x in e_lines
        if kind(x) == "factoring_episodes_paired"
    )
    first = next((x for x in e_lines if kind(x) == "factoring_episodes"), None)
    if first is not None:
        parts += [
            f"**Stop-the-Poacher, team `{first['options'].get('team', '')}`**, episodes on seeds "
            f"{first['seeds'][0]}–{first['seeds'][1]}, every row on the same seeds "
            f"({stamp_note(e_stamp)}):",
            table(["row", "episodes", "success"], rows),
            f"Paired: {pairs}.",
        ]
    return "\n\n".join(parts)


def _mean_of(value: dict[str, Any] | None, digits: int = 1) -> str:
    return "–" if not value or value.get("mean") is None else f"{value['mean']:.{digits}f}"


def _rate_of(value: dict[str, Any] | float | None) -> str:
    if value is None:
        return "–"
    if isinstance(value, dict):
        return f"{pct(value['value'])} {ci_pct(value.get('ci95'))}"
    return f"{value:.2f}"


def _local_rounds(line: dict[str, Any], stamp: dict[str, Any]) -> int:
    """The embedded model's round cap: the line's own, else the recorded command's
    --local-rounds (benchmarks/tuning_suite.py's default is 1)."""
    if line.get("rounds") is not None:
        return int(line["rounds"])
    words = str(stamp.get("command", "")).split()
    return int(words[words.index("--local-rounds") + 1]) if "--local-rounds" in words else 1


def tuning_suite_block() -> str:
    stamp, lines = load("tuning-suite")
    rows = []
    for x in lines:
        if "row" not in x:
            continue
        label = f"`{x['row']}`" + (" (reference)" if x.get("reference") else "")
        if x["row"] == "local":
            label += f" ({_local_rounds(x, stamp)} round(s)) — pipeline check"
        rounds = x.get("rounds_to_success") or {}
        rows.append(
            [
                label,
                _rate_of(x["success_rate"]),
                "–" if rounds.get("median") is None else f"{rounds['median']:g}",
                _rate_of(x.get("stage1_accuracy")),
                _rate_of(x.get("stage2_consistency")),
                _rate_of(x.get("stage2_alone_success")),
                _mean_of(x.get("calls_per_scenario")),
                _mean_of(x.get("wall_s_per_scenario")),
            ]
        )
    pairs = [x for x in lines if "pair" in x]
    paired = "; ".join(
        f"`{x['pair'][1]}` {x['only_b']} / {x['only_a']} scenarios met only by it / by the "
        f"baseline (McNemar p = {x['mcnemar_p']:.2g})"
        for x in pairs
    )
    detect = next((x for x in pairs if x.get("detectable_difference_80") is not None), None)
    first = next(x for x in lines if "row" in x)
    text = [
        f"**The held-out `{first['suite']}`**, {first['scenarios']} scenarios, every row on the "
        f"same scenarios ({stamp_note(stamp)}):",
        table(
            [
                "tuner",
                "goal met [95 %]",
                "median rounds",
                "stage-1 accuracy",
                "stage-2 consistency",
                "stage 2 alone",
                "calls / scenario",
                "s / scenario",
            ],
            rows,
        ),
        f"Paired against the baseline: {paired}.",
    ]
    if detect is not None:
        text.append(
            f"At {first['scenarios']} scenarios a paired difference of "
            f"{100 * detect['detectable_difference_80']:.0f} points is detectable at 80 % power "
            f"when {100 * detect['discordant_rate']:.0f} % of scenarios are discordant "
            f"(`{detect['pair'][1]}` against the baseline)."
        )
    return "\n\n".join(text)


BLOCKS: dict[str, Callable[[], str]] = {
    "comparison": comparison,
    "probe": probe_block,
    "factoring": factoring_block,
    "tuning-suite": tuning_suite_block,
    "headline": headline,
}


def render(text: str) -> str:
    """README text with every figures block rebuilt."""
    for name, build in BLOCKS.items():
        start, end = f"<!-- figures:{name} -->", f"<!-- /figures:{name} -->"
        pattern = re.compile(rf"({start}\n)(?:.*?\n)?({end})", re.S)
        if not pattern.search(text):
            raise SystemExit(f"readme_figures: README.md has no figures:{name} block")
        text = pattern.sub(lambda m, b=build: m.group(1) + b() + "\n" + m.group(2), text)
    return text


def main(argv: list[str]) -> int:
    current = README.read_text(encoding="utf-8")
    wanted = render(current)
    if "--write" in argv:
        README.write_text(wanted, encoding="utf-8")
    elif "--check" in argv:
        if wanted != current:
            print(
                "README.md's figures differ from benchmarks/results/; run "
                "benchmarks/readme_figures.py --write",
                file=sys.stderr,
            )
            return 1
    else:
        for name, build in BLOCKS.items():
            print(f"<!-- figures:{name} -->\n{build()}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
