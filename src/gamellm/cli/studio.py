"""`gamellm studio`: the human-in-the-loop tuner and the run inspector in a local web page.

Serves the studio (needs the `studio` extra) on 127.0.0.1 by default and prints its URL; Ctrl-C
stops it. A non-loopback --host needs a --token (one is generated and printed when none is
given): every request without it is refused. Tuning runs are written to, and runs are read from,
--runs (default runs/); a run started here resumes with `gamellm tune --resume` and the other
way round. The page may use only the models named by --model (repeatable; none: the default
model), the null models and the baseline tuner: a request naming any other spec is refused.
"""

from __future__ import annotations

import argparse
import importlib.util
import secrets
import sys
from pathlib import Path
from typing import Any

from gamellm.argtypes import int_between
from gamellm.errors import InputError
from gamellm.llm import SPEC_HELP, LLMConfigError, resolve_spec
from gamellm.runfolder import make_folder

DESCRIPTION = """\
The human-in-the-loop tuner and the run inspector in a local web page.

Serves the studio (needs the studio extra) on 127.0.0.1 by default and prints its URL; Ctrl-C
stops it. A non-loopback --host needs a --token (one is generated and printed when none is
given): every request without it is refused. Tuning runs are written to, and runs are read from,
--runs (default runs/); a run started here resumes with gamellm tune --resume and the other
way round. The page may use only the models named by --model (repeatable; none: the default
model), the null models and the baseline tuner: a request naming any other spec is refused."""


def register(subparsers: Any) -> None:
    """Add the `studio` sub-command."""
    parser = subparsers.add_parser(
        "studio",
        help="the tuner and the run inspector as a local web app",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--runs", metavar="DIR", default="runs", help="run folders to show and write (runs/)"
    )
    parser.add_argument(
        "--host", metavar="ADDRESS", default="127.0.0.1", help="address to listen on (127.0.0.1)"
    )
    parser.add_argument(
        "--port",
        metavar="N",
        type=int_between(0, 65535, "port"),
        default=8765,
        help="port to listen on (8765; 0 picks a free one)",
    )
    parser.add_argument(
        "--model",
        metavar="SPEC",
        action="append",
        default=None,
        help="a model the page may use (repeat for more; the first is preselected; "
        "null:first and null:random are always offered). " + SPEC_HELP,
    )
    parser.add_argument(
        "--token",
        metavar="TOKEN",
        default=None,
        help="require this token on every request (generated for a non-loopback --host)",
    )
    parser.add_argument("--open", action="store_true", help="open the page in the browser")
    parser.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Check the flags, then serve until Ctrl-C; exit 0 after a clean stop."""
    missing = [m for m in ("fastapi", "uvicorn") if importlib.util.find_spec(m) is None]
    if missing:
        raise InputError(
            f"studio: needs {', '.join(missing)}; install the studio extra: "
            "pip install 'gamellm[studio]'"
        )
    from gamellm.studio.config import StudioConfig, is_loopback
    from gamellm.studio.server import serve

    models = tuple(args.model or ())
    try:
        for spec in models or (None,):
            resolve_spec(spec)
    except LLMConfigError as exc:
        raise InputError(str(exc)) from None
    runs = Path(args.runs)
    if runs.exists() and not runs.is_dir():
        raise InputError(f"--runs {runs}: not a folder")
    token = args.token
    if token is not None and len(token) < 8:
        raise InputError("--token: use at least 8 characters")
    if token is None and not is_loopback(args.host):
        token = secrets.token_urlsafe(18)
        print(
            f"gamellm studio: --host {args.host} is reachable from other machines; every request "
            f"must carry the token {token}",
            file=sys.stderr,
        )
    make_folder(runs, "--runs")
    config = StudioConfig(runs=runs, host=args.host, port=args.port, token=token, models=models)
    serve(config, open_browser=args.open)
    print("gamellm studio: stopped", file=sys.stderr)
    return 0
