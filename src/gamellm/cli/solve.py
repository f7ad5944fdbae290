"""`gamellm solve GAME`: solve a normal-form game file and print its equilibria.

A thin layer over `gamellm.games.solve`: a readable report on stderr, and with `--json` one
JSON object on stdout (nothing else goes there). Game files are JSON, YAML or Gambit `.nfg`;
`--write OUT` saves the game in the format of OUT's extension. Exit 0 when the method ran to
completion (also when the game has no equilibrium of the asked kind: `"equilibria": []`), 1 when
a method found nothing although one may exist, 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from gamellm.cli._output import emit_json, note
from gamellm.errors import InputError
from gamellm.games import NormalFormGame, solve
from gamellm.games.equilibria.concepts import concept_names
from gamellm.games.equilibria.dispatch import all_method_names
from gamellm.games.equilibria.result import INACCURATE, NOT_FOUND, Equilibrium, SolveResult
from gamellm.games.equilibria.selection import SELECTION_RULES


def _methods_epilog() -> str:
    lines = ["methods per concept (pygambit's 'gambit-*' methods appear when it is installed):"]
    for concept, names in all_method_names().items():
        lines.append(f"  {concept:<11} {', '.join(names)}")
    lines.append("nash with 3+ players needs pygambit: pip install 'gamellm[gambit]'")
    lines.append(
        "2-player nash is exact (fractions) by default where cheap: vertex enumeration, and "
        "auto/lemke-howson up to 8x8; --exact / --no-exact force either"
    )
    return "\n".join(lines)


def register(subparsers: Any) -> None:
    """Add the `solve` sub-command."""
    parser = subparsers.add_parser(
        "solve",
        help="solve a normal-form game file (JSON, YAML or Gambit .nfg)",
        description="Compute equilibria of a normal-form game file.",
        epilog=_methods_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("game", metavar="GAME", help="game file (.json, .yaml/.yml or .nfg)")
    parser.add_argument(
        "--concept",
        default="nash",
        metavar="C",
        help=f"solution concept: {'|'.join(concept_names())} (default: nash)",
    )
    parser.add_argument("--method", default="auto", metavar="M", help="method (see below)")
    parser.add_argument(
        "--all",
        action="store_true",
        help="print every equilibrium found, not one selected; for 2-player nash (auto) every "
        "extreme equilibrium, by vertex enumeration",
    )
    parser.add_argument(
        "--exact",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="2-player nash in exact rational arithmetic (fractions, verified exactly); "
        "--no-exact: floats (default: exact where cheap)",
    )
    parser.add_argument(
        "--write",
        default=None,
        metavar="OUT",
        help="also write the game to OUT (.nfg Gambit, .json, .yaml/.yml by extension)",
    )
    parser.add_argument(
        "--select",
        default="welfare",
        metavar="RULE",
        help=f"selection rule: {'|'.join(SELECTION_RULES)} (default: welfare)",
    )
    parser.add_argument(
        "--weights",
        default=None,
        metavar="W1,W2,...",
        help="player weights for the team objective and welfare selection",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.set_defaults(func=run)


def _parse_weights(text: str | None) -> list[float] | None:
    if text is None:
        return None
    try:
        return [float(w) for w in text.split(",")]
    except ValueError:
        raise InputError(f"--weights: expected comma-separated numbers, got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    """Handler of `gamellm solve`."""
    if args.concept not in concept_names():
        raise InputError(
            f"--concept: unknown concept {args.concept!r} "
            f"(choose from {', '.join(concept_names())})"
        )
    game = NormalFormGame.from_file(args.game)
    weights = _parse_weights(args.weights)
    if args.write is not None:
        _write_format(args.write)  # a bad name fails before the solve, the file is written after
    result = solve(
        game,
        concept=args.concept,
        method=args.method,
        select=args.select,
        weights=weights,
        exact=args.exact,
        enumerate_all=args.all,
    )
    if args.write is not None:
        write_game(game, args.write)
    note(render_table(result, all_equilibria=args.all))
    if args.json:
        emit_json(result.to_dict(all_equilibria=args.all))
    if result.status in (NOT_FOUND, INACCURATE):
        note(f"gamellm solve: failed: {result.message}")
        return 1
    if not result.equilibria:
        note(f"gamellm solve: {result.message}")
    return 0


def _write_format(target: str) -> str:
    """The format `--write` uses for `target` (by extension); InputError if there is none."""
    suffix = Path(target).suffix.lower()
    formats = {".nfg": "nfg", ".json": "json", ".yaml": "yaml", ".yml": "yaml"}
    if suffix not in formats:
        raise InputError(
            f"--write: expected a file name ending in .nfg, .json, .yaml or .yml, got {target!r}"
        )
    return formats[suffix]


def write_game(game: NormalFormGame, target: str) -> None:
    """Write `game` to `target` in the format of its extension (InputError if not possible)."""
    kind = _write_format(target)
    if kind == "nfg":
        text = game.to_nfg()
    elif kind == "json":
        text = json.dumps(game.to_dict()) + "\n"
    else:
        import yaml

        text = yaml.safe_dump(game.to_dict(), sort_keys=False)
    try:
        Path(target).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"--write: cannot write {target!r} ({exc.strerror or exc})") from None


def _strategy_text(game: NormalFormGame, i: int, probs: Any) -> str:
    parts = [f"{a} {p:.4g}" for a, p in zip(game.actions[i], probs, strict=True) if p > 1e-12]
    if len(parts) == 1:
        return parts[0].rsplit(" ", 1)[0]
    return ", ".join(parts)


def _render_equilibrium(game: NormalFormGame, k: int, eq: Equilibrium) -> list[str]:
    lines = [f"#{k}  max regret {eq.max_regret:.3g}"]
    width = max(len(p) for p in game.players)
    for i, player in enumerate(game.players):
        lines.append(
            f"    {player:<{width}}  {_strategy_text(game, i, eq.strategies[i]):<30}"
            f"  payoff {eq.payoffs[i]:.6g}  regret {eq.regrets[i]:.3g}"
        )
    if eq.value is not None:
        lines.append(f"    value ({game.players[0]}) {eq.value:.6g}")
    if eq.distribution is not None:
        lines.append("    joint distribution:")
        for row in eq.to_dict(game)["distribution"]:
            joint = ", ".join(f"{p}={a}" for p, a in row["actions"].items())
            lines.append(f"      {row['probability']:.4g}  {joint}")
    return lines


def render_table(result: SolveResult, all_equilibria: bool = False) -> str:
    """A readable summary of a result (the default output of `gamellm solve`)."""
    game = result.game
    dims = "x".join(map(str, game.shape))
    title = game.name or "game"
    shown = result.equilibria if all_equilibria else result.equilibria[:1]
    lines = [
        f"{title}: {game.n_players} players, {dims} actions",
        f"concept {result.concept}, method {result.method}, {result.elapsed * 1000:.3g} ms: "
        f"{result.message}",
    ]
    if result.complete and result.concept == "nash":
        kind = "exact fractions" if result.exact else "floats"
        lines.append(f"complete: every extreme equilibrium ({len(result.equilibria)}), {kind}")
    if result.note:
        lines.append(f"not complete: {result.note}")
    if len(result.equilibria) > len(shown):
        lines.append(f"showing the selected one of {len(result.equilibria)} (use --all for all)")
    for k, eq in enumerate(shown, start=1):
        lines.extend(_render_equilibrium(game, k, eq))
    return "\n".join(lines)
