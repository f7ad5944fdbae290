"""`gamellm scenario highway --cars N [--horizon H] [--seed S] [--gap G] [--out FILE]`.

Writes a generated driving scenario as YAML (to FILE, else stdout), ready for `gamellm drive
FILE`, `gamellm tune FILE` or an edit by hand. Exit 2 for a size out of range.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import yaml

from gamellm.argtypes import float_between, int_between
from gamellm.cli._output import note
from gamellm.errors import InputError


def register(subparsers: Any) -> None:
    """Add the `scenario` sub-command."""
    parser = subparsers.add_parser(
        "scenario",
        help="write a generated driving scenario (N cars on a highway) as YAML",
        description="Write a generated driving scenario as YAML: N cars on a three-lane "
        "highway, some of which must overtake (gamellm.games.trajectory.generate).",
    )
    kinds = parser.add_subparsers(dest="kind", metavar="KIND", required=True)
    highway = kinds.add_parser(
        "highway",
        help="N cars on a three-lane highway",
        description="N cars alternate between the outer lanes, rows G metres apart; every other "
        "row holds an overtaker at 1.0 m/s (half of them must pass the car ahead).",
    )
    highway.add_argument(
        "--cars", type=int_between(2, 64, "cars"), required=True, metavar="N", help="2..64 cars"
    )
    highway.add_argument(
        "--horizon",
        type=int_between(2, 1000, "horizon"),
        default=41,
        metavar="H",
        help="knot points (default 41, 4 s at dt = 0.1)",
    )
    highway.add_argument(
        "--seed",
        type=int_between(0, 2**32 - 1, "seed"),
        default=0,
        metavar="S",
        help="seed of the cars' speeds and offsets (default 0)",
    )
    highway.add_argument(
        "--gap",
        type=float_between(0.4, 5.0, "gap"),
        default=0.6,
        metavar="G",
        help="metres between rows of cars (default 0.6)",
    )
    highway.add_argument("--out", metavar="FILE", help="write the YAML here (default: stdout)")
    highway.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Handler: generate, check that it loads, write."""
    from gamellm.games.trajectory import scenario_from_dict
    from gamellm.games.trajectory.generate import highway_scenario

    data = highway_scenario(args.cars, horizon=args.horizon, seed=args.seed, gap=args.gap)
    scenario_from_dict(data)  # what is written always loads
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    if args.out is None:
        sys.stdout.write(text)
        return 0
    path = Path(args.out)
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"--out {path}: cannot write it ({exc.strerror or exc})") from None
    note(f"scenario {data['name']}: {args.cars} cars, {args.horizon} knots, written to {path}")
    return 0
