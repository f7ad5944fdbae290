"""llama-cpp-python behind the schema filler: chat prompt, KV-cache reuse, vocabulary, logits.

`fill_answer` formats the conversation with the GGUF's own chat template (as llama-cpp-python's
chat completion does, so both decoders see the same prompt tokens), keeps what the previous call
evaluated of the same prefix up to a chunk boundary (`LlamaTokens.start`: the shared system
prompt of consecutive calls is not evaluated again), and lets `schema_fill.SchemaFiller` write
the answer. Its feeds go through
`local_drafts.DraftingFeeder`, which evaluates a guess of the next tokens with each of them
(`GAMELLM_LOCAL_DRAFTS=0` turns the guesses off).
"""

from __future__ import annotations

import ctypes
import os
from typing import Any

import numpy as np

from gamellm.llm.backends.local_drafts import DraftingFeeder
from gamellm.llm.decoding.schema_fill import (
    FillDeadEnd,
    SchemaNotSupported,
    Vocabulary,
    fill_schema,
)
from gamellm.llm.types import BackendReply, Message, SamplingParams, ValueProbs

#: prompt chunk size (positions); a reused prefix ends on a multiple of it
PROMPT_CHUNK = 64


class LlamaTokens:
    """`schema_fill.TokenModel` over one loaded `llama_cpp.Llama` (built once per model)."""

    def __init__(self, llama: Any) -> None:
        import llama_cpp

        self.llama = llama
        buffer = ctypes.create_string_buffer(256)
        vocab = llama._model.vocab
        pieces: list[bytes] = []
        for token in range(llama.n_vocab()):
            size = llama_cpp.llama_token_to_piece(vocab, token, buffer, 256, 0, False)
            pieces.append(buffer.raw[:size] if size > 0 else b"")
        self.vocab = Vocabulary.build(pieces)
        self.formatter = _chat_formatter(llama)
        self.feeder = DraftingFeeder(llama, drafting=_drafting())

    # --- TokenModel ----------------------------------------------------------------------

    def pieces(self) -> list[bytes]:
        return self.vocab.pieces

    def end_token(self) -> int:
        return int(self.llama.token_eos())

    def tokenize(self, text: bytes) -> list[int]:
        return list(self.llama.tokenize(text, add_bos=False, special=False))

    def peek(self, tokens: list[int]) -> np.ndarray:
        return self.feeder.peek(tokens)

    def feed(self, tokens: list[int]) -> np.ndarray:
        return self.feeder.feed(tokens)

    # --- prompt --------------------------------------------------------------------------

    def prompt_tokens(self, messages: list[Message]) -> list[int]:
        result = self.formatter(messages=messages)
        return list(
            self.llama.tokenize(
                result.prompt.encode("utf-8"), add_bos=not result.added_special, special=True
            )
        )

    def start(self, tokens: list[int]) -> np.ndarray:
        """Evaluate the prompt in chunks that start at multiples of `PROMPT_CHUNK` positions,
        reusing the KV cache up to the last chunk start within the prefix it already holds.

        llama.cpp's results for a token depend on which tokens share its batch, so a prefix
        reused at an arbitrary point would make the answer depend on the previous call. With
        every chunk the same whatever came before, the answer depends on the prompt alone."""
        llama = self.llama
        self.feeder.check_room(len(tokens))
        cached = np.asarray(llama.input_ids[: llama.n_tokens])
        wanted = np.asarray(tokens, dtype=cached.dtype)
        overlap = min(len(cached), len(wanted))
        differ = np.flatnonzero(cached[:overlap] != wanted[:overlap])
        common = int(differ[0]) if differ.size else overlap
        common = min(common, len(wanted) - 1)  # re-evaluate one token at least, for logits
        common -= common % PROMPT_CHUNK
        if common < llama.n_tokens and not llama._ctx.kv_cache_seq_rm(-1, common, -1):
            llama.reset()
            common = 0
        llama.n_tokens = common
        last_chunk = (len(tokens) - 1) // PROMPT_CHUNK * PROMPT_CHUNK
        for chunk in range(common, last_chunk, PROMPT_CHUNK):
            llama.eval(tokens[chunk : chunk + PROMPT_CHUNK])
        self.feeder.begin()  # the grammar decoder may have used the model since the last fill
        return self.feed(tokens[max(common, last_chunk) :])


def _drafting() -> bool:
    """Guessed tokens (on by default); GAMELLM_LOCAL_DRAFTS=0 turns them off."""
    value = os.environ.get("GAMELLM_LOCAL_DRAFTS", "1").strip().lower()
    return value not in ("0", "false", "no")


def _chat_formatter(llama: Any) -> Any:
    """The GGUF's chat template as llama-cpp-python builds it; None when the file has none."""
    from llama_cpp import llama_chat_format

    template = llama.metadata.get("tokenizer.chat_template")
    if not template:
        return None
    model = llama._model
    eos, bos = llama.token_eos(), llama.token_bos()
    return llama_chat_format.Jinja2ChatFormatter(
        template=template,
        eos_token=model.token_get_text(eos) if eos != -1 else "",
        bos_token=model.token_get_text(bos) if bos != -1 else "",
        stop_token_ids=[eos],
    )


_adapters: dict[int, LlamaTokens] = {}


def _adapter(llama: Any) -> LlamaTokens:
    key = id(llama)
    if key not in _adapters or _adapters[key].llama is not llama:
        _adapters[key] = LlamaTokens(llama)
    return _adapters[key]


def fill_answer(
    llama: Any, messages: list[Message], schema: dict[str, Any], params: SamplingParams
) -> BackendReply | None:
    """The answer written by the schema filler, or None when it cannot write this schema (the
    caller then uses llama.cpp's grammar). Call with the model's lock held."""
    adapter = _adapter(llama)
    if adapter.formatter is None:
        return None
    prompt = adapter.prompt_tokens(messages)
    probs: ValueProbs | None = {} if params.value_probs else None
    try:
        logits = adapter.start(prompt)
        text, _chosen = fill_schema(
            adapter,
            adapter.vocab,
            logits,
            schema,
            params.temperature,
            params.top_p,
            params.seed,
            value_probs=probs,
        )
    except (SchemaNotSupported, FillDeadEnd):
        # Nothing is lost: the grammar decoder reuses the prompt just evaluated (same tokens).
        return None
    finally:
        adapter.feeder.drop()  # the cache holds what was fed, as llama-cpp-python expects
    return BackendReply(
        text=text,
        prompt_tokens=len(prompt),
        completion_tokens=len(adapter.tokenize(text.encode("utf-8"))),
        finish_reason="stop",
        value_probs=probs,
    )
