"""Plain-text result tables (Table 1 style) for people, printed to stderr."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any


def format_table(
    rows: Sequence[Mapping[str, Any]], columns: Sequence[tuple[str, str]], title: str = ""
) -> str:
    """Columns are (header, key) pairs; rates/intervals should already be formatted strings."""
    header = [h for h, _ in columns]
    body = [[str(row.get(key, "")) for _, key in columns] for row in rows]
    widths = [
        max(len(h), *(len(r[i]) for r in body)) if body else len(h) for i, h in enumerate(header)
    ]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(
            c.ljust(w) if i == 0 else c.rjust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        )

    out = [title] if title else []
    out.append(line(header))
    out.append("  ".join("-" * w for w in widths))
    out.extend(line(r) for r in body)
    return "\n".join(out)


def percent(rate: float) -> str:
    return f"{100 * rate:.2f} %"


def interval(ci: Sequence[float]) -> str:
    return f"[{100 * ci[0]:.1f}, {100 * ci[1]:.1f}] %"
