"""Guesses of the next tokens, copied from earlier in the context (prompt-lookup drafting).

A model's answer to a payoff or parameter schema repeats itself: rows of scores share their
separators and often their values, and keys recur. `propose` finds the longest suffix of the
context that occurred before, and returns what followed its most recent earlier occurrence. A
decoder evaluates that guess in the same batch as the tokens it must feed anyway and keeps the
guessed tokens' logits; while its real next tokens match the guess, they need no forward pass of
their own, and at the first difference the rest of the guess is discarded. The decoder still
chooses every token from the model's logits: a guess saves forward passes and nothing else,
except that llama.cpp's logits for a token evaluated in a batch differ slightly from the same
token evaluated alone (as they do for a prompt evaluated in pieces), so a near-tie may be broken
the other way.

`DraftLength` adapts the guess's length to how much of recent guesses was used.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: the longest suffix of the context that is looked up (the longest that occurred before wins)
MAX_MATCH = 32
#: the guess's length bounds (tokens)
MIN_DRAFT, MAX_DRAFT = 2, 16


def propose(
    context: Sequence[int] | np.ndarray, length: int, window: int = 4096, min_match: int = 1
) -> tuple[list[int], list[int]]:
    """`length` tokens that followed the earlier occurrence of the longest suffix of the context
    (up to `MAX_MATCH` tokens) that occurred before, the most recent one of that length, within
    the last `window` tokens; and for each token the index in `context` it was copied from.
    ([], []) when that suffix is shorter than `min_match` tokens (or not even the last token
    occurred before)."""
    if length <= 0:
        return [], []
    offset = max(0, len(context) - window)
    tokens = np.asarray(context[offset:], dtype=np.int64)
    n = len(tokens)
    # ends[i]: an earlier stretch tokens[e-size:e] equal to the last `size` tokens, e = i + 1
    ends = np.flatnonzero(tokens[:-1] == tokens[-1]) + 1 if n > 1 else np.zeros(0, np.int64)
    if not ends.size:
        return [], []
    matched = 1
    for size in range(2, MAX_MATCH + 1):
        longer = ends[ends - size >= 0]
        longer = longer[tokens[longer - size] == tokens[n - size]]
        if not longer.size:
            break
        ends, matched = longer, size
    if matched < min_match:
        return [], []
    # copied as far as it goes, running on into the guess itself where the earlier occurrence
    # is close (a repeating pattern goes on repeating)
    follow = int(ends[-1])
    period = n - follow
    sources = [follow + j for j in range(min(period, length))]
    for j in range(period, length):
        sources.append(sources[j - period])
    return [int(tokens[i]) for i in sources], [offset + i for i in sources]


class DraftLength:
    """How long the next guess is: doubled after a guess was used whole, cut to what was used
    (plus one) after it went wrong, within [MIN_DRAFT, MAX_DRAFT]."""

    def __init__(self, start: int = 4) -> None:
        self.value = max(MIN_DRAFT, min(MAX_DRAFT, start))

    def used(self, accepted: int, offered: int) -> None:
        """Record that `accepted` of a guess's `offered` tokens were the real ones."""
        if offered <= 0:
            return
        if accepted >= offered:
            self.value = min(MAX_DRAFT, self.value * 2)
        else:
            self.value = max(MIN_DRAFT, min(MAX_DRAFT, accepted + 1))
