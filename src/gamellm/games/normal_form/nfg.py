"""Gambit's strategic-form file format (`.nfg`), read and written without pygambit.

A file is a header, `NFG 1 R "title" { "P1" "P2" }`, the strategies per player (counts
`{ 3 2 }` or labels `{ { "U" "D" } { "L" "R" } }`), an optional comment string, then the payoffs
in one of two layouts: a *payoff list* (every player's payoff per contingency) or an *outcome
form* (a block of outcomes `{ "name" p1, p2 }` followed by one outcome index per contingency,
1-based, 0 for the null outcome whose payoffs are all zero). Contingencies are ordered with the
first player's strategy varying fastest. Payoffs are integers, decimals (`-1.5e3`) or rationals
(`3/4`), read exactly as `fractions.Fraction`.

Labels follow Gambit's reader: an empty or repeated label gets a suffix `_1`, `_2`, ... in order
of appearance, so a file reads here as it reads in pygambit. Inside quoted strings `\\"` is a
quote and `\\\\` a backslash. A malformed file raises `InputError` with
`FILE:LINE:COLUMN: expected ..., got ...`.
"""

from __future__ import annotations

import bisect
import math
import re
import sys
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from numpy.typing import NDArray

from gamellm.errors import InputError
from gamellm.games.normal_form.parts import GameParts

_TOKENS = re.compile(
    r'(?P<space>\s+)|(?P<string>"(?:[^"\\]|\\.)*")|(?P<open>\{)|(?P<close>\})|(?P<comma>,)'
    r'|(?P<badstring>")|(?P<word>[^\s{}",]+)',
    re.DOTALL,
)
_INTEGER = re.compile(r"-?\d+")
_NUMBER = re.compile(r"-?(?:\d+/\d+|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)")
_PAYOFF = "a payoff (a number such as 3, -1.5e3 or 3/4)"
_FLOAT_MAX = Fraction(sys.float_info.max)


@dataclass(frozen=True)
class _Token:
    kind: str  # string, open, close, comma, word, eof
    text: str
    line: int
    column: int

    def describe(self) -> str:
        if self.kind == "eof":
            return "end of file"
        text = self.text if len(self.text) <= 40 else self.text[:37] + "..."
        return repr(text)


def _unquote(text: str) -> str:
    """The content of a quoted string: `\\"` is a quote, `\\\\` a backslash, other `\\` stay."""
    body = text[1:-1]
    return re.sub(r'\\(["\\])', r"\1", body)


def _tokenize(text: str, source: str) -> list[_Token]:
    line_starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def where(offset: int) -> tuple[int, int]:
        line = bisect.bisect_right(line_starts, offset)
        return line, offset - line_starts[line - 1] + 1

    tokens = []
    for match in _TOKENS.finditer(text):
        kind = match.lastgroup
        if kind == "space":
            continue
        line, column = where(match.start())
        if kind == "badstring":
            raise InputError(f"{source}:{line}:{column}: expected a closing '\"', got end of file")
        tokens.append(_Token(str(kind), match.group(), line, column))
    line, column = where(len(text))
    tokens.append(_Token("eof", "", line, column))
    return tokens


class _Parser:
    def __init__(self, text: str, source: str) -> None:
        self.source = source
        self.tokens = _tokenize(text, source)
        self.pos = 0

    def peek(self) -> _Token:
        return self.tokens[self.pos]

    def take(self) -> _Token:
        token = self.tokens[self.pos]
        if token.kind != "eof":
            self.pos += 1
        return token

    def fail(self, token: _Token, expected: str, got: str | None = None) -> InputError:
        """`FILE:LINE:COLUMN: expected ..., got ...` at `token` (got: the token by default)."""
        return InputError(
            f"{self.source}:{token.line}:{token.column}: expected {expected}, "
            f"got {token.describe() if got is None else got}"
        )

    def expect(self, kind: str, expected: str) -> _Token:
        token = self.take()
        if token.kind != kind:
            raise self.fail(token, expected)
        return token

    def string(self, expected: str) -> str:
        return _unquote(self.expect("string", expected).text)

    def integer(self, expected: str, low: int, high: int | None = None) -> int:
        token = self.take()
        if token.kind == "word" and _INTEGER.fullmatch(token.text):
            value = int(token.text)
            if value >= low and (high is None or value <= high):
                return value
        raise self.fail(token, expected)

    def number(self) -> Fraction:
        token = self.take()
        if token.kind != "word" or not _NUMBER.fullmatch(token.text):
            raise self.fail(token, _PAYOFF)
        try:
            value = Fraction(token.text)
        except ZeroDivisionError:
            raise self.fail(token, "a nonzero denominator") from None
        if abs(value) > _FLOAT_MAX:
            raise self.fail(token, "a payoff within the range of a float")
        return value

    def labels(self, what: str) -> tuple[_Token, list[str]]:
        """A brace block of quoted labels; returns the opening brace and the labels."""
        brace = self.expect("open", f"'{{' opening the {what}")
        out = []
        while self.peek().kind == "string":
            out.append(self.string(what))
        self.expect("close", f"a quoted label or '}}' closing the {what}")
        return brace, out


def _gambit_labels(parser: _Parser, brace: _Token, labels: list[str], what: str) -> list[str]:
    """Gambit's rule: empty or repeated labels get `_1`, `_2`, ... by order of appearance."""
    labels = [label.strip() for label in labels]
    counts = Counter(labels)
    seen: Counter[str] = Counter()
    out = []
    for label in labels:
        if label == "" or counts[label] > 1:
            seen[label] += 1
            label = f"{label}_{seen[label]}"
        out.append(label)
    repeated = [label for label, k in Counter(out).items() if k > 1]
    if repeated:
        raise parser.fail(brace, f"distinct {what}", got=f"{repeated[0]!r} twice")
    return out


def parse_nfg(text: str, source: str = "<nfg>") -> GameParts:
    """Parse the text of a Gambit `.nfg` strategic-form file into `GameParts` (exact payoffs)."""
    p = _Parser(text, source)
    token = p.take()
    if token.kind != "word" or token.text != "NFG":
        raise p.fail(token, "'NFG' (the start of a Gambit strategic-form file)")
    token = p.take()
    if token.text != "1":
        raise p.fail(token, "version 1 after 'NFG'")
    token = p.take()
    if token.text not in ("R", "D"):
        raise p.fail(token, "'R' or 'D' after 'NFG 1'")
    title = p.string("the quoted game title")
    brace, players = p.labels("player labels")
    if len(players) < 2:
        raise p.fail(brace, "at least 2 players", got=str(len(players)))
    players = _gambit_labels(p, brace, players, "player labels")
    actions = _strategies(p, players)
    comment = p.string("a comment") if p.peek().kind == "string" else ""
    shape = tuple(len(a) for a in actions)
    n, joint = len(players), math.prod(shape)
    if p.peek().kind == "open":
        by_profile = _outcome_form(p, n, joint)
    else:
        by_profile = [[p.number() for _ in range(n)] for _ in range(joint)]
    token = p.take()
    if token.kind != "eof":
        noun = "contingency" if joint == 1 else "contingencies"
        raise p.fail(token, f"end of file after the payoffs of {joint} {noun}")
    table = np.empty((joint, n), dtype=object)
    table[:, :] = by_profile
    exact = np.stack([table[:, i].reshape(shape, order="F") for i in range(n)])
    return GameParts(
        tuple(players),
        tuple(tuple(a) for a in actions),
        exact.astype(float),
        title,
        exact=exact,
        comment=comment,
    )


def _strategies(p: _Parser, players: list[str]) -> list[list[str]]:
    n = len(players)
    p.expect("open", "'{' opening the strategies (counts or label lists)")
    out: list[list[str]] = []
    if p.peek().kind == "open":
        while p.peek().kind == "open" and len(out) < n:
            inner, labels = p.labels(f"strategy labels of player {players[len(out)]!r}")
            if not labels:
                raise p.fail(
                    inner, f"a strategy label for player {players[len(out)]!r}", got="none"
                )
            out.append(_gambit_labels(p, inner, labels, "strategy labels"))
    else:
        while p.peek().kind == "word" and len(out) < n:
            count = p.integer(f"a positive strategy count for player {players[len(out)]!r}", 1)
            out.append([str(k + 1) for k in range(count)])
    if len(out) < n:
        raise p.fail(p.peek(), f"strategies for {n} players (one entry each)", got=str(len(out)))
    p.expect("close", f"'}}' closing the strategies of {n} players")
    return out


def _outcome_form(p: _Parser, n: int, joint: int) -> list[list[Fraction]]:
    p.expect("open", "'{' opening the outcomes")
    outcomes: list[list[Fraction]] = [[Fraction(0)] * n]  # index 0: the null outcome
    while p.peek().kind == "open":
        p.take()
        if p.peek().kind == "string":
            p.take()  # the outcome's name: gamellm keeps payoffs only
        values = []
        for i in range(n):
            if i and p.peek().kind == "comma":
                p.take()
            values.append(p.number())
        p.expect("close", f"'}}' closing an outcome after {n} payoffs")
        outcomes.append(values)
    p.expect("close", "'{' opening an outcome or '}' closing the outcomes")
    k = len(outcomes) - 1
    return [outcomes[p.integer(f"an outcome index 0..{k}", 0, k)] for _ in range(joint)]


# ------------------------------------------------------------------------------------ writing
def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def format_number(value: Fraction) -> str:
    """A payoff as Gambit reads it back exactly: integer, short decimal, else `p/q`."""
    value = Fraction(value)
    if value.denominator == 1:
        return str(value.numerator)
    decimal = repr(float(value))
    if Fraction(decimal) == value:
        return decimal
    return f"{value.numerator}/{value.denominator}"


def nfg_text(
    players: Sequence[str],
    actions: Sequence[Sequence[str]],
    exact: NDArray[np.object_],
    title: str = "",
    comment: str = "",
) -> str:
    """A Gambit `.nfg` file (payoff-list layout) with these labels and exact payoffs."""
    shape = tuple(len(a) for a in actions)
    n = len(players)
    lines = [f"NFG 1 R {_quote(title)} {{ {' '.join(_quote(p) for p in players)} }}", ""]
    lines.append("{ " + "\n".join("{ " + " ".join(map(_quote, a)) + " }" for a in actions))
    lines.append("}")
    if comment:
        lines.append(_quote(comment))
    lines.append("")
    flat = [np.asarray(exact[i]).ravel(order="F") for i in range(n)]
    row = []
    for c in range(math.prod(shape)):
        row.append(" ".join(format_number(flat[i][c]) for i in range(n)))
        if len(row) == shape[0]:
            lines.append("  ".join(row))
            row = []
    return "\n".join(lines) + "\n"
