"""Factored team games: the team optimum by variable elimination beside brute force.

Prints one JSON object per line, one per (graph, N): random factored games with N = 3, 4, 5
agents and A = 10 actions each (uniform scores, so no ties), on a complete graph (induced width
N - 1: elimination builds a table as large as the joint one) and on a chain (width 1: tables of
A^2 cells). Each line carries the median wall time in ms of
- `gamellm_ms`: `team_optimum` (variable elimination, min-fill order, tie counts included);
- `peer_ms`: brute force: the full joint value table built from the factors with numpy and its
  argmax (the fastest whole-table method), with `ratio` = peer / ours;
- `solve_ms`: `solve(nfg, "team")` on the equivalent `NormalFormGame`, already built (what the
  planner does with a table of one score per joint action), with `solve_ratio` = solve / ours;
and the number of scores the model writes either way (`scores` factored, `cells` joint), the
largest elimination table, and `agree` (the same optimal value).

Usage: .venv/bin/python benchmarks/factored.py [--repeats R] [--seed S] [--players N ...]
"""

from __future__ import annotations

import argparse
import itertools
import sys

import numpy as np

from gamellm.games import solve
from gamellm.games.factored import FactoredGame, team_optimum, to_normal_form
from normal_form import emit, median_ms  # the normal-form benchmark's timer and printer

ACTIONS = 10
PLAYERS = (3, 4, 5)


def random_game(rng: np.random.Generator, n: int, edges: list[tuple[int, int]]) -> FactoredGame:
    return FactoredGame(
        [f"agent{i + 1}" for i in range(n)],
        [[f"a{k + 1}" for k in range(ACTIONS)]] * n,
        [rng.random(ACTIONS) for _ in range(n)],
        {e: rng.random((ACTIONS, ACTIONS)) for e in edges},
    )


def brute_force(game: FactoredGame) -> tuple[int, ...]:
    """The peer: the whole joint table from the factors, then its argmax."""
    table = game.table(max_cells=game.cells)
    return tuple(int(k) for k in np.unravel_index(int(np.argmax(table)), table.shape))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed repeats per game")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--players", type=int, nargs="+", default=list(PLAYERS), help="agent counts N"
    )
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    graphs = {
        "complete": lambda n: list(itertools.combinations(range(n), 2)),
        "chain": lambda n: [(i, i + 1) for i in range(n - 1)],
    }
    for kind, make_edges in graphs.items():
        for n in args.players:
            game = random_game(rng, n, make_edges(n))
            ours_ms, sol = median_ms(lambda g=game: team_optimum(g), args.repeats)
            peer_ms, peer = median_ms(lambda g=game: brute_force(g), args.repeats)
            nfg = to_normal_form(game, max_cells=game.cells)
            solve_ms, result = median_ms(lambda g=nfg: solve(g, "team"), args.repeats)
            best = game.value(peer)
            emit(
                {
                    "bench": "factored-team",
                    "graph": kind,
                    "players": n,
                    "actions": ACTIONS,
                    "scores": game.n_scores,
                    "cells": game.cells,
                    "induced_width": sol.induced_width,
                    "largest_factor": sol.largest_factor,
                    "gamellm_ms": round(ours_ms, 3),
                    "peer": "numpy joint table + argmax",
                    "peer_ms": round(peer_ms, 3),
                    "ratio": round(peer_ms / ours_ms, 2),
                    "solve_ms": round(solve_ms, 3),
                    "solve_ratio": round(solve_ms / ours_ms, 2),
                    "agree": abs(sol.value - best) <= 1e-9
                    and abs(float(result.selected.welfare) / n - best) <= 1e-9,
                }
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
