"""Feeding tokens to a llama-cpp-python model with guessed continuations (`decoding.drafts`).

`DraftingFeeder.feed(tokens)` returns the logits after `tokens`, as a plain evaluation would. It
also evaluates, in the same batch, a guess of the tokens that will be fed next, copied from the
context, with logits at the places where the copied stretch was asked for logits before. While
later feeds match the guess, their logits come from it and cost no forward pass; at the first
difference the rest of the guess leaves the KV cache. Logits are computed only where they are
likely to be asked for, because each row of this model's vocabulary projection costs about as
much as the rest of a token's evaluation.

The feeder owns the KV cache's end between `begin` and `drop`: the cache then holds the fed
tokens followed by the guess, and `drop` leaves it holding exactly the fed tokens, as
llama-cpp-python's own generation expects.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gamellm.llm.decoding.drafts import DraftLength, propose

#: a guess is made only where the context's last tokens occurred before at least this long
#: (shorter matches guessed wrong often enough that their cost outweighed the passes saved)
MIN_MATCH = 3


class DraftingFeeder:
    """Feeds, peeks and guesses for one loaded `llama_cpp.Llama`."""

    def __init__(self, llama: Any, drafting: bool = True) -> None:
        self.llama = llama
        #: whether feeds evaluate a guess of the next tokens
        self.drafting = drafting
        self.lengths = DraftLength()
        self._asked = np.zeros(llama.n_ctx(), dtype=bool)  # positions whose logits were asked
        self._draft: list[int] = []
        self._rows: list[np.ndarray | None] = []  # the logits after each guessed token, if kept
        self.fed = int(llama.n_tokens)  # KV positions holding fed tokens; the guess follows
        #: fed tokens whose logits (or place) came from a guess, and forward passes run
        self.guessed_tokens = 0
        self.passes = 0

    def begin(self) -> None:
        """Start a new answer after what the cache holds now (another decoder may have used the
        model): no guess, and nothing learnt from earlier answers is kept (guess length, where
        logits were asked), so the guesses, and with them the batches the answer's tokens are
        evaluated in, depend on this prompt alone."""
        self._draft, self._rows = [], []
        self.fed = int(self.llama.n_tokens)
        self.lengths = DraftLength()
        self._asked[:] = False

    def drop(self) -> None:
        """Take the guess out of the KV cache."""
        self._cut(self.fed)

    def feed(self, tokens: list[int]) -> np.ndarray:
        """The logits after `tokens`, from the guess where it holds them; the rest is evaluated
        together with a new guess."""
        if not tokens:
            raise ValueError("nothing to feed")
        self.check_room(self.fed + len(tokens))
        matched = 0
        limit = min(len(tokens), len(self._draft))
        while matched < limit and tokens[matched] == self._draft[matched]:
            matched += 1
        offered = len(self._draft)
        row = self._rows[matched - 1] if matched == len(tokens) else None
        if row is not None:
            self._mark(self.fed, matched)
            self.fed += matched
            self.guessed_tokens += matched
            self._draft, self._rows = self._draft[matched:], self._rows[matched:]
            if not self._draft:
                self.lengths.used(offered, offered)
            return row
        if matched == len(tokens):
            matched -= 1  # the guess holds the tokens but not the logits after the last one
        if offered:
            self.lengths.used(matched, offered)
        self._asked[self.fed : self.fed + matched] = False  # the feed goes on past them
        self.guessed_tokens += matched
        self._cut(self.fed + matched)
        return self._evaluate_with_guess(tokens[matched:])

    def peek(self, tokens: list[int]) -> np.ndarray:
        """The logits after `tokens`, leaving the fed tokens as they were."""
        n = len(tokens)
        if 0 < n <= len(self._draft) and self._draft[:n] == tokens:
            row = self._rows[n - 1]
            if row is not None:
                return row
        self._cut(self.fed)
        before = self.fed
        logits = self._evaluate(tokens, [], [])[0]
        self._cut(before)
        return logits

    # --- internals -----------------------------------------------------------------------

    def check_room(self, needed: int) -> None:
        """A ValueError, worded as llama-cpp-python words it, unless `needed` tokens fit."""
        if needed > self.llama.n_ctx():
            raise ValueError(
                f"Requested tokens ({needed}) exceed context window of {self.llama.n_ctx()}"
            )

    def _mark(self, start: int, count: int) -> None:
        """Positions start..start+count-1 become fed; only the last of a feed asks for logits."""
        if count > 0:
            self._asked[start : start + count] = False
            self._asked[start + count - 1] = True

    def _cut(self, keep: int) -> None:
        """Keep the first `keep` positions of the KV cache; they are all fed tokens."""
        llama = self.llama
        if keep < llama.n_tokens:
            if not llama._ctx.kv_cache_seq_rm(-1, keep, -1):
                raise ValueError("the model's KV cache cannot be cut back")
            llama.n_tokens = keep
        self._draft, self._rows = [], []
        self.fed = int(llama.n_tokens)

    def _evaluate_with_guess(self, tokens: list[int]) -> np.ndarray:
        """Evaluate fed `tokens` and a new guess after them; the logits after the last fed."""
        start = self.fed
        self._mark(start, len(tokens))
        guess: list[int] = []
        wants: list[bool] = []
        room = self.llama.n_ctx() - start - len(tokens)
        if self.drafting and room > 0:
            context = np.concatenate(
                [self.llama.input_ids[:start], np.asarray(tokens, dtype=np.intc)]
            )
            guess, sources = propose(context, min(self.lengths.value, room), min_match=MIN_MATCH)
            wants = [bool(self._asked[i]) for i in sources]
            while guess and not wants[-1]:  # a guessed tail without logits serves no feed
                guess.pop()
                wants.pop()
        rows = self._evaluate(tokens, guess, wants)
        self.fed = start + len(tokens)
        kept = iter(rows[1:])
        self._draft = guess
        self._rows = [next(kept) if want else None for want in wants]
        return rows[0]

    def _evaluate(self, tokens: list[int], guess: list[int], wants: list[bool]) -> list[np.ndarray]:
        """Evaluate `tokens` then `guess` after the KV cache's end: the logits after the last
        of `tokens`, then after each guessed token whose `wants` is true."""
        llama = self.llama
        self.check_room(llama.n_tokens + len(tokens) + len(guess))
        vocab = llama.n_vocab()
        if not guess:
            llama.eval(tokens)
            self.passes += 1
            pointer = llama._ctx.get_logits()
            return [np.ctypeslib.as_array(pointer, shape=(vocab,)).copy()]
        if len(tokens) > 1:
            llama.eval(tokens[:-1])  # no logits needed before the last fed token
            self.passes += 1
        batch = [tokens[-1], *guess]
        flags = [True, *wants]
        start = llama.n_tokens
        llama._batch.set_batch(batch=batch, n_past=start, logits_all=False)
        for i, flag in enumerate(flags):
            llama._batch.batch.logits[i] = flag
        llama._ctx.decode(llama._batch)
        self.passes += 1
        llama.input_ids[start : start + len(batch)] = batch
        llama.n_tokens = start + len(batch)
        return [
            np.ctypeslib.as_array(llama._ctx.get_logits_ith(i), shape=(vocab,)).copy()
            for i, flag in enumerate(flags)
            if flag
        ]
