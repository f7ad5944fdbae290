"""Guessed continuations: `propose` copies what followed the longest earlier match, and the
`DraftingFeeder` returns exactly the logits a plain evaluation would, whatever the guesses were,
leaving the KV cache holding exactly the fed tokens (checked against a fake llama whose logits
are a function of the tokens before them, and whose cache refuses holes)."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gamellm.llm.backends.local_drafts import DraftingFeeder
from gamellm.llm.decoding.drafts import MAX_DRAFT, MIN_DRAFT, DraftLength, propose

# --------------------------------------------------------------------------- propose


def test_the_longest_earlier_match_wins_over_a_more_recent_shorter_one():
    # "1 2 3" occurred at the start (followed by 4); "3" alone occurred later (followed by 9)
    tokens, sources = propose([1, 2, 3, 4, 3, 9, 1, 2, 3], 2)
    assert tokens == [4, 3] and sources == [3, 4]


def test_among_equally_long_matches_the_most_recent_wins():
    tokens, _ = propose([7, 1, 5, 7, 1, 6, 7, 1], 1)
    assert tokens == [6]


def test_a_repeating_pattern_runs_on_past_the_end_of_the_context():
    tokens, sources = propose([5, 1, 0, 7, 1, 0, 7, 1], 7)
    assert tokens == [0, 7, 1, 0, 7, 1, 0]
    assert sources == [5, 6, 7, 5, 6, 7, 5]  # the guess's own tokens come from the period


def test_no_guess_when_the_last_token_never_occurred_before_or_none_is_wanted():
    assert propose([1, 2, 3], 4) == ([], [])
    assert propose([1, 2, 9, 2], 2) == ([9, 2], [2, 3])
    assert propose([1, 2, 9, 2], 2, min_match=2) == ([], [])  # only "2" occurred before
    assert propose([1], 4) == ([], [])
    assert propose([3, 1, 3], 0) == ([], [])


def test_the_window_limits_the_search_and_sources_index_the_whole_context():
    context = [4, 8, 0, 0, 0, 0, 0, 4]
    assert propose(context, 1) == ([8], [1])
    assert propose(context, 1, window=5) == ([], [])  # the first 4 is outside the window


def test_draft_length_doubles_when_used_whole_and_shrinks_to_what_was_used():
    length = DraftLength(start=4)
    length.used(4, 4)
    assert length.value == 8
    for _ in range(5):
        length.used(length.value, length.value)
    assert length.value == MAX_DRAFT
    length.used(3, MAX_DRAFT)
    assert length.value == 4
    length.used(0, 4)
    assert length.value == MIN_DRAFT
    length.used(0, 0)  # nothing offered: nothing learnt
    assert length.value == MIN_DRAFT


# --------------------------------------------------------------------------- the feeder

VOCAB = 12


def logits_after(history: list[int]) -> np.ndarray:
    """The fake model's logits after `history`: a fixed function of every token before."""
    seed = hash(tuple(history)) % (2**32)
    return np.random.default_rng(seed).standard_normal(VOCAB).astype(np.float32)


class FakeLlama:
    """The parts of `llama_cpp.Llama` the feeder uses, with a KV cache that must stay dense."""

    def __init__(self, n_ctx: int = 400) -> None:
        self._n_ctx = n_ctx
        self.n_tokens = 0
        self.input_ids = np.zeros(n_ctx, dtype=np.intc)
        self.kv: list[int] = []  # what the cache really holds
        self.rows: dict[int, np.ndarray] = {}
        self.last: np.ndarray | None = None
        self.passes = 0
        fake = self

        class Ctx:
            def kv_cache_seq_rm(self, seq: int, start: int, end: int) -> bool:
                assert seq == -1 and end == -1
                del fake.kv[start:]
                return True

            def get_logits(self) -> Any:
                return fake.last

            def get_logits_ith(self, i: int) -> Any:
                return fake.rows[i]

            def decode(self, batch: Any) -> None:
                fake._decode(batch.tokens, batch.n_past, batch.batch.logits)

        class Batch:
            def set_batch(self, batch: list[int], n_past: int, logits_all: bool) -> None:
                self.tokens, self.n_past = list(batch), n_past
                self.batch = SimpleNamespace(logits=[logits_all] * (len(batch) - 1) + [True])

        self._ctx, self._batch = Ctx(), Batch()

    def n_ctx(self) -> int:
        return self._n_ctx

    def n_vocab(self) -> int:
        return VOCAB

    def eval(self, tokens: list[int]) -> None:
        self._ctx.kv_cache_seq_rm(-1, self.n_tokens, -1)
        flags = [False] * (len(tokens) - 1) + [True]
        self._decode(list(tokens), self.n_tokens, flags)
        self.input_ids[self.n_tokens : self.n_tokens + len(tokens)] = tokens
        self.n_tokens += len(tokens)

    def _decode(self, tokens: list[int], n_past: int, flags: list[bool]) -> None:
        assert n_past == len(self.kv), "a token evaluated after a hole in the KV cache"
        self.passes += 1
        self.rows = {}
        for i, token in enumerate(tokens):
            self.kv.append(token)
            if flags[i]:
                self.rows[i] = logits_after(self.kv)
                self.last = self.rows[i]


def test_a_repeating_answer_is_fed_in_fewer_passes_with_the_same_logits():
    llama = FakeLlama()
    feeder = DraftingFeeder(llama)
    plain = DraftingFeeder(FakeLlama(), drafting=False)
    stream = [[9, 9, 9, 3]] + [[1], [0, 2]] * 30
    fed: list[int] = []
    for tokens in stream:
        fed += tokens
        assert np.array_equal(feeder.feed(tokens), logits_after(fed))
        assert np.array_equal(plain.feed(tokens), logits_after(fed))
    assert feeder.passes < plain.passes / 3 and feeder.guessed_tokens > len(fed) / 2
    feeder.drop()
    assert llama.kv == fed and llama.n_tokens == len(fed)
    assert list(llama.input_ids[: llama.n_tokens]) == fed


feeds = st.lists(
    st.tuples(
        st.sampled_from(["feed", "peek"]),
        st.lists(st.integers(0, 3), min_size=1, max_size=4),
    ),
    min_size=1,
    max_size=40,
)


@settings(max_examples=150, deadline=None)
@given(feeds)
def test_feeds_and_peeks_return_plain_logits_and_leave_the_fed_tokens(operations):
    llama = FakeLlama()
    feeder = DraftingFeeder(llama)
    fed = [5, 6, 7]
    feeder.feed(list(fed))
    for kind, tokens in operations:
        if kind == "feed":
            fed += tokens
            assert np.array_equal(feeder.feed(tokens), logits_after(fed))
        else:
            assert np.array_equal(feeder.peek(tokens), logits_after(fed + tokens))
    feeder.drop()
    assert llama.kv == fed and list(llama.input_ids[: llama.n_tokens]) == fed


def test_begin_takes_the_model_as_another_decoder_left_it():
    llama = FakeLlama()
    feeder = DraftingFeeder(llama)
    for tokens in ([1, 2], [1], [2], [1]):
        feeder.feed(tokens)
    feeder.drop()
    llama.eval([3, 3])  # e.g. llama-cpp-python's own generation, after the fill
    feeder.begin()
    assert feeder.fed == llama.n_tokens == 7
    assert np.array_equal(feeder.feed([1]), logits_after([1, 2, 1, 2, 1, 3, 3, 1]))


def test_a_guess_never_runs_past_the_context():
    llama = FakeLlama(n_ctx=12)
    feeder = DraftingFeeder(llama)
    for tokens in ([1, 2], [1, 2], [1, 2], [1, 2], [1, 2], [1]):
        feeder.feed(tokens)
    assert llama.n_tokens <= 12
    with pytest.raises(ValueError, match="exceed context window"):
        feeder.feed([2, 1])
