"""llama-cpp-python behind the schema filler: chat prompt, KV-cache reuse, vocabulary, logits.

`fill_answer` formats the conversation with the GGUF's own chat template (as llama-cpp-python's
chat completion does, so both decoders see the same prompt tokens), keeps the longest token prefix
already evaluated from the previous call (the shared system prompt of consecutive calls costs
nothing), and lets `schema_fill.SchemaFiller` write the answer.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np

from gamellm.llm.decoding.schema_fill import (
    FillDeadEnd,
    SchemaNotSupported,
    Vocabulary,
    fill_schema,
)
from gamellm.llm.types import BackendReply, Message, SamplingParams, ValueProbs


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

    # --- TokenModel ----------------------------------------------------------------------

    def pieces(self) -> list[bytes]:
        return self.vocab.pieces

    def end_token(self) -> int:
        return int(self.llama.token_eos())

    def tokenize(self, text: bytes) -> list[int]:
        return list(self.llama.tokenize(text, add_bos=False, special=False))

    def peek(self, tokens: list[int]) -> np.ndarray:
        """The logits after `tokens`, then the KV cache is cut back to where it was."""
        llama = self.llama
        before = llama.n_tokens
        logits = self.feed(tokens)
        if not llama._ctx.kv_cache_seq_rm(-1, before, -1):
            raise ValueError("the model's KV cache cannot be cut back")
        llama.n_tokens = before
        return logits

    def feed(self, tokens: list[int]) -> np.ndarray:
        llama = self.llama
        if llama.n_tokens + len(tokens) > llama.n_ctx():
            raise ValueError(
                f"Requested tokens ({llama.n_tokens + len(tokens)}) exceed context window of "
                f"{llama.n_ctx()}"
            )
        llama.eval(tokens)
        pointer = llama._ctx.get_logits()
        return np.ctypeslib.as_array(pointer, shape=(llama.n_vocab(),)).copy()

    # --- prompt --------------------------------------------------------------------------

    def prompt_tokens(self, messages: list[Message]) -> list[int]:
        result = self.formatter(messages=messages)
        return list(
            self.llama.tokenize(
                result.prompt.encode("utf-8"), add_bos=not result.added_special, special=True
            )
        )

    def start(self, tokens: list[int]) -> np.ndarray:
        """Evaluate the prompt, reusing the longest prefix already in the KV cache."""
        llama = self.llama
        cached = np.asarray(llama.input_ids[: llama.n_tokens])
        wanted = np.asarray(tokens, dtype=cached.dtype)
        overlap = min(len(cached), len(wanted))
        differ = np.flatnonzero(cached[:overlap] != wanted[:overlap])
        common = int(differ[0]) if differ.size else overlap
        common = min(common, len(wanted) - 1)  # re-evaluate one token at least, for logits
        if common < llama.n_tokens and not llama._ctx.kv_cache_seq_rm(-1, common, -1):
            llama.reset()
            common = 0
        llama.n_tokens = common
        return self.feed(tokens[common:])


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
    logits = adapter.start(prompt)
    probs: ValueProbs | None = {} if params.value_probs else None
    try:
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
    return BackendReply(
        text=text,
        prompt_tokens=len(prompt),
        completion_tokens=len(adapter.tokenize(text.encode("utf-8"))),
        finish_reason="stop",
        value_probs=probs,
    )
