"""Normal-form solver benchmark: gamellm beside pygambit (or a plain numpy loop) in one run.

Prints one JSON object per line:
- "pure": all pure Nash equilibria of random (uniform payoff) 2-, 3- and 4-player games up to
  ~10^6 joint actions, against pygambit's enumpure;
- "team": the team optimum against a plain loop over joint actions (pygambit has no such method);
- "one-nash": one Nash equilibrium of random 2-player games up to 50x50 by Lemke–Howson, against
  pygambit's lcp (stop after one, timed in a forked worker with a timeout because it can run
  away; `peer_timeouts` counts those games); integer payoffs (LLM-like, degenerate) and
  continuous ones.
- "von-stengel": every equilibrium of von Stengel's 6x6 game with 75 (examples/, both payoff
  versions) by vertex enumeration, exact and float, against pygambit's enummixed (rational and
  float) on the same game: count found, time, and whether the two sets agree;
- "exact-vs-float": exact against float vertex enumeration on 8x8 and 12x12 degenerate integer
  games (payoffs 0-9): median times, their ratio, and whether the equilibrium sets agree (float
  strategies within 1e-6 of the exact fractions), with pygambit's float enummixed beside them.
Each line carries median wall times in ms, the ratio peer/ours, and the worst max regret.

Usage: .venv/bin/python benchmarks/normal_form.py [--quick] [--only PART] [--seed S]
(PART: pure, one-nash, von-stengel, exact)
"""

from __future__ import annotations

import argparse
import itertools
import json
import multiprocessing
import queue
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

from gamellm.games import NormalFormGame, pygambit_available, solve, vertex_enumeration

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
VON_STENGEL = {"original": "von_stengel_6x6.nfg", "small": "von_stengel_6x6_small.nfg"}
EXACT_SIZES = {8: 5, 12: 3}  # size: games per size
QUICK_EXACT_SIZES = {8: 2, 12: 1}

PURE_SHAPES = [
    (64, 64),
    (1000, 1000),
    (16, 16, 16),
    (100, 100, 100),
    (8, 8, 8, 8),
    (32, 32, 32, 32),
]
QUICK_PURE_SHAPES = [(64, 64), (16, 16, 16), (8, 8, 8, 8), (16, 16, 16, 16)]
BIMATRIX_SIZES = [5, 10, 20, 30, 50]


def emit(record: dict[str, Any]) -> None:
    print(json.dumps(record), flush=True)


def median_ms(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Median wall time of `fn()` over `repeats` calls (after one warm-up), and its last value."""
    value = fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1000.0, value


def random_game(rng: np.random.Generator, shape: tuple[int, ...], integer: bool) -> NormalFormGame:
    size = (len(shape), *shape)
    values = rng.integers(0, 10, size=size).astype(float) if integer else rng.random(size)
    return NormalFormGame.from_arrays(values)


def team_loop(game: NormalFormGame) -> tuple[int, ...]:
    """The peer for the team optimum: a plain loop over joint actions."""
    best, best_value = None, -np.inf
    payoffs = game.payoffs
    for idx in itertools.product(*(range(n) for n in game.shape)):
        value = float(payoffs[(slice(None), *idx)].sum())
        if value > best_value:
            best, best_value = idx, value
    return best


def bench_pure_and_team(rng: np.random.Generator, shapes, repeats: int, gambit: bool) -> None:
    for shape in shapes:
        # Continuous payoffs: a generic game (about one pure equilibrium), so the timing measures
        # the enumeration, not the bookkeeping of thousands of tied equilibria.
        game = random_game(rng, shape, integer=False)
        joint = game.n_joint_actions
        ours_ms, result = median_ms(lambda g=game: solve(g, "pure"), repeats)
        record: dict[str, Any] = {
            "bench": "pure",
            "players": len(shape),
            "shape": list(shape),
            "joint_actions": joint,
            "gamellm_ms": round(ours_ms, 3),
            "equilibria": len(result.equilibria),
            "max_regret": result.max_regret,
        }
        if gambit:
            import pygambit as gbt

            gbt_game = game.to_pygambit()
            peer_repeats = 1 if joint > 10**5 else repeats
            peer_ms, peer = median_ms(lambda g=gbt_game: gbt.nash.enumpure_solve(g), peer_repeats)
            record.update(
                peer="pygambit.enumpure",
                peer_ms=round(peer_ms, 3),
                peer_equilibria=len(peer.equilibria),
                ratio=round(peer_ms / ours_ms, 2),
                agree=len(peer.equilibria) == len(result.equilibria),
            )
        emit(record)

        ours_ms, team = median_ms(lambda g=game: solve(g, "team"), repeats)
        loop_repeats = 1 if joint > 10**5 else max(1, repeats // 3)
        loop_ms, loop_best = median_ms(lambda g=game: team_loop(g), loop_repeats)
        emit(
            {
                "bench": "team",
                "players": len(shape),
                "shape": list(shape),
                "joint_actions": joint,
                "gamellm_ms": round(ours_ms, 3),
                "peer": "python loop",
                "peer_ms": round(loop_ms, 3),
                "ratio": round(loop_ms / ours_ms, 2),
                "agree": tuple(team.selected.action_indices) == tuple(loop_best)
                or float(game.payoffs[(slice(None), *loop_best)].sum()) == team.selected.welfare,
            }
        )


PEER_TIMEOUT_S = 20.0


def _lcp_worker(payoffs: np.ndarray, out: Any) -> None:
    import pygambit as gbt

    gbt_game = NormalFormGame.from_arrays(payoffs).to_pygambit()
    warm = NormalFormGame.from_arrays(np.eye(3), np.eye(3)).to_pygambit()
    gbt.nash.lcp_solve(warm, rational=False, stop_after=1)  # warm the forked worker's code paths
    start = time.perf_counter()
    gbt.nash.lcp_solve(gbt_game, rational=False, stop_after=1)
    out.put(time.perf_counter() - start)


def peer_lcp_seconds(game: NormalFormGame, timeout: float) -> float | None:
    """pygambit's lcp time on `game`, timed inside a forked worker; None if it did not return
    within `timeout` (it can run away on some continuous 50x50 games)."""
    ctx = multiprocessing.get_context("fork")
    out = ctx.Queue()
    worker = ctx.Process(target=_lcp_worker, args=(np.asarray(game.payoffs), out))
    worker.start()
    try:
        return float(out.get(timeout=timeout))
    except queue.Empty:
        return None
    finally:
        if worker.is_alive():
            worker.kill()
        worker.join()


def bench_one_nash(rng: np.random.Generator, sizes, games_per_size: int, gambit: bool) -> None:
    for integer in (True, False):
        for n in sizes:
            ours, peer, regrets = [], [], []
            peer_timeouts = 0
            for _ in range(games_per_size):
                game = random_game(rng, (n, n), integer=integer)
                start = time.perf_counter()
                result = solve(game, "nash", "lemke-howson")
                ours.append(time.perf_counter() - start)
                regrets.append(result.max_regret if result.success else float("inf"))
                if gambit:
                    seconds = peer_lcp_seconds(game, PEER_TIMEOUT_S)
                    if seconds is None:
                        peer_timeouts += 1
                    else:
                        peer.append(seconds)
            record: dict[str, Any] = {
                "bench": "one-nash",
                "shape": [n, n],
                "payoffs": "integer 0-9" if integer else "uniform [0,1)",
                "games": games_per_size,
                "gamellm_ms": round(statistics.median(ours) * 1000, 3),
                "gamellm_ms_max": round(max(ours) * 1000, 3),
                "max_regret": max(regrets),
            }
            if gambit:
                record.update(peer="pygambit.lcp", peer_timeouts=peer_timeouts)
                if peer:
                    # Games where pygambit did not return within the timeout are left out here.
                    peer_ms = statistics.median(peer) * 1000
                    record.update(
                        peer_ms=round(peer_ms, 3), ratio=round(peer_ms / record["gamellm_ms"], 2)
                    )
            emit(record)


def _same_sets(first: Sequence[np.ndarray], second: Sequence[np.ndarray], atol: float) -> bool:
    """The same equilibria (concatenated strategy vectors) within `atol`, in any order."""
    return len(first) == len(second) and all(
        any(np.abs(x - y).max() <= atol for y in second) for x in first
    )


def _profiles(equilibria: Sequence[Any]) -> list[np.ndarray]:
    return [np.concatenate(e.strategies) for e in equilibria]


def _gambit_profiles(result: Any, gbt_game: Any, exact: bool) -> list[Any]:
    """pygambit equilibria as tuples of fractions (exact) or float vectors."""
    out = []
    for profile in result.equilibria:
        values = [profile[p][s] for p in gbt_game.players for s in gbt_game.get_strategies(p)]
        out.append(tuple(Fraction(str(v)) for v in values) if exact else np.array(values, float))
    return out


def bench_von_stengel(repeats: int, gambit: bool) -> None:
    for version, file in VON_STENGEL.items():
        game = NormalFormGame.from_file(EXAMPLES / file)
        for exact in (True, False):
            ours_ms, eqs = median_ms(
                lambda g=game, e=exact: vertex_enumeration(g, exact=e), repeats
            )
            record: dict[str, Any] = {
                "bench": "von-stengel",
                "version": version,
                "max_abs_payoff": int(np.abs(game.payoffs).max()),
                "mode": "exact" if exact else "float",
                "gamellm_ms": round(ours_ms, 3),
                "equilibria": len(eqs),
                "published": 75,
                "max_regret": max(e.max_regret for e in eqs),
            }
            if gambit:
                import pygambit as gbt

                gbt_game = game.to_pygambit(exact=True)
                peer_ms, peer = median_ms(
                    lambda g=gbt_game, e=exact: gbt.nash.enummixed_solve(g, rational=e), repeats
                )
                theirs = _gambit_profiles(peer, gbt_game, exact)
                if exact:
                    agree = {tuple(itertools.chain(*e.exact_strategies)) for e in eqs} == set(
                        theirs
                    )
                else:
                    agree = _same_sets(_profiles(eqs), theirs, 1e-6)
                record.update(
                    peer=f"pygambit.enummixed(rational={exact})",
                    peer_ms=round(peer_ms, 3),
                    peer_equilibria=len(theirs),
                    ratio=round(peer_ms / ours_ms, 2),
                    agree=agree,
                )
            emit(record)


def bench_exact_vs_float(rng: np.random.Generator, sizes: dict[int, int], gambit: bool) -> None:
    for n, games in sizes.items():
        float_s, exact_s, peer_s, counts = [], [], [], []
        agree = peer_agree = True
        for _ in range(games):
            game = random_game(rng, (n, n), integer=True)
            start = time.perf_counter()
            exact = vertex_enumeration(game, exact=True)
            exact_s.append(time.perf_counter() - start)
            start = time.perf_counter()
            floats = vertex_enumeration(game, exact=False)
            float_s.append(time.perf_counter() - start)
            counts.append(len(exact))
            agree &= _same_sets(_profiles(floats), _profiles(exact), 1e-6)
            if gambit:
                import pygambit as gbt

                gbt_game = game.to_pygambit()
                start = time.perf_counter()
                peer = gbt.nash.enummixed_solve(gbt_game, rational=False)
                peer_s.append(time.perf_counter() - start)
                theirs = _gambit_profiles(peer, gbt_game, exact=False)
                peer_agree &= _same_sets(theirs, _profiles(exact), 1e-6)
        exact_ms = statistics.median(exact_s) * 1000
        float_ms = statistics.median(float_s) * 1000
        record: dict[str, Any] = {
            "bench": "exact-vs-float",
            "shape": [n, n],
            "payoffs": "integer 0-9",
            "games": games,
            "exact_ms": round(exact_ms, 3),
            "float_ms": round(float_ms, 3),
            "float_over_exact": round(float_ms / exact_ms, 2),
            "equilibria": counts,
            "sets_agree": agree,
        }
        if gambit:
            peer_ms = statistics.median(peer_s) * 1000
            record.update(
                peer="pygambit.enummixed(rational=False)",
                peer_ms=round(peer_ms, 3),
                ratio=round(peer_ms / exact_ms, 2),
                agree=peer_agree,
            )
        emit(record)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small games only (seconds)")
    parser.add_argument("--repeats", type=int, default=5, help="timed repeats per game")
    parser.add_argument("--games", type=int, default=20, help="games per bimatrix size")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--only",
        choices=("pure", "one-nash", "von-stengel", "exact"),
        default=None,
        help="run one part (pure = pure+team, exact = exact-vs-float)",
    )
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    gambit = pygambit_available()
    if gambit:
        import pygambit  # noqa: F401  (import time is not part of any measurement)
    else:
        print(
            "pygambit not installed: peer columns omitted (pip install 'gamellm[bench]')",
            file=sys.stderr,
        )
    emit({"bench": "setup", "pygambit": gambit, "seed": args.seed, "quick": args.quick})
    shapes = QUICK_PURE_SHAPES if args.quick else PURE_SHAPES
    if args.only in (None, "pure"):
        bench_pure_and_team(rng, shapes, args.repeats, gambit)
    sizes = BIMATRIX_SIZES[:3] if args.quick else BIMATRIX_SIZES
    if args.only in (None, "one-nash"):
        bench_one_nash(rng, sizes, 5 if args.quick else args.games, gambit)
    if args.only in (None, "von-stengel"):
        bench_von_stengel(args.repeats, gambit)
    if args.only in (None, "exact"):
        bench_exact_vs_float(rng, QUICK_EXACT_SIZES if args.quick else EXACT_SIZES, gambit)
    return 0


if __name__ == "__main__":
    sys.exit(main())
