"""`gamellm schema [NAME] [--out DIR]`: the JSON Schema of each file format gamellm reads or
writes, from each format's pydantic model (see `gamellm.schemas`).

Without NAME it lists the formats; with NAME it prints that schema; `--out DIR` writes
DIR/NAME.schema.json for NAME, or for every format. An unknown NAME is exit 2.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import gamellm.studio.models  # noqa: F401  (registers the studio's request formats)
from gamellm.cli._output import note
from gamellm.errors import InputError
from gamellm.schemas import formats, schema

SUFFIX = ".schema.json"


def register(subparsers: Any) -> None:
    """Add the `schema` sub-command."""
    parser = subparsers.add_parser(
        "schema",
        help="list the file formats, or print one's JSON Schema",
        description="JSON Schemas (draft 2020-12) of the files gamellm reads and writes, built "
        "from the code's own models. Without NAME: list the formats. With NAME: print its "
        "schema. With --out DIR: write NAME (or every format) to DIR/NAME.schema.json.",
    )
    parser.add_argument(
        "name", nargs="?", default=None, metavar="NAME", help="a format (see the list)"
    )
    parser.add_argument(
        "--out", default=None, metavar="DIR", help="write the schema files into DIR"
    )
    parser.set_defaults(func=run)


def _dump(data: dict[str, Any]) -> str:
    return json.dumps(data, indent=2, ensure_ascii=False) + "\n"


def run(args: argparse.Namespace) -> int:
    """Handler of `gamellm schema`."""
    known = formats()
    if args.name is not None and args.name not in known:
        raise InputError(f"unknown format {args.name!r} (known: {', '.join(known)})")
    names = [args.name] if args.name is not None else list(known)
    if args.out is not None:
        out = Path(args.out)
        try:
            out.mkdir(parents=True, exist_ok=True)
            for name in names:
                (out / f"{name}{SUFFIX}").write_text(_dump(schema(name)), encoding="utf-8")
        except OSError as exc:
            raise InputError(f"--out {out}: cannot write ({exc.strerror or exc})") from None
        note(f"wrote {len(names)} schema file(s) to {out}")
        return 0
    if args.name is not None:
        print(_dump(schema(args.name)), end="")
        return 0
    width = max(len(name) for name in known)
    for name, fmt in known.items():
        print(f"{name:<{width}}  {fmt.summary}")
    return 0
