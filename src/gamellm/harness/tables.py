"""Result tables for people, drawn with rich on stderr (never on stdout, so `--json` stays clean).

On a terminal the table has a light frame; written to a log or a pipe it is plain aligned text.
"""

from __future__ import annotations

import io
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TextIO

from rich import box
from rich.console import Console
from rich.table import Table


@dataclass(frozen=True)
class Column:
    """One table column: its header, the summary key it shows and how to format the value."""

    header: str
    key: str
    fmt: Callable[[Any], str] = str
    left: bool = False


def percent(rate: float | None) -> str:
    """A fraction as a percentage with two decimals ("-" for none)."""
    return "-" if rate is None else f"{100 * rate:.2f} %"


def interval(ci: Sequence[float] | None, scale: float = 100.0, digits: int = 1) -> str:
    """An interval as "[lo, hi]" (percent by default; "-" for none)."""
    if not ci:
        return "-"
    return f"[{scale * ci[0]:.{digits}f}, {scale * ci[1]:.{digits}f}]" + (
        " %" if scale == 100.0 else ""
    )


def render_table(
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[Column],
    title: str = "",
    stream: TextIO | None = None,
    footer: str = "",
) -> str:
    """The table as text, framed when `stream` (default stderr) is a terminal; `footer` is a
    line under it (e.g. what a paired table's comparisons can detect)."""
    target = stream if stream is not None else sys.stderr
    terminal = bool(getattr(target, "isatty", lambda: False)())
    table = Table(
        title=title or None,
        title_justify="left",
        box=box.SIMPLE_HEAD if terminal else box.ASCII2,
        show_edge=terminal,
        pad_edge=False,
    )
    for column in columns:
        table.add_column(column.header, justify="left" if column.left else "right", no_wrap=True)
    for row in rows:
        table.add_row(*(column.fmt(row.get(column.key)) for column in columns))
    buffer = io.StringIO()
    Console(file=buffer, force_terminal=terminal, width=200, color_system=None).print(table)
    text = "\n".join(line.rstrip() for line in buffer.getvalue().splitlines()).strip("\n")
    return f"{text}\n{footer}" if footer else text


def print_table(
    rows: Sequence[Mapping[str, Any]],
    columns: Sequence[Column],
    title: str = "",
    footer: str = "",
) -> None:
    """Print a table (and the line `footer` under it) to stderr."""
    print(render_table(rows, columns, title, footer=footer), file=sys.stderr)
