"""Schema-guided decoding that fills in a JSON skeleton instead of generating it.

For a JSON Schema of a fixed shape (objects with known properties, arrays, numbers and integers
with bounds, string enums, booleans, short free strings), everything but the values is known in
advance: braces, keys, commas, quotes. A grammar-constrained sampler still spends one forward pass
per structural token and checks the whole vocabulary against the grammar at every step. This
decoder instead *forces* the known text (evaluated in one batch, like prompt text) and lets the
model choose only where the schema leaves a choice, restricting its logits to the tokens that keep
the answer valid: digits that keep a number inside its bounds, prefixes of the allowed enum words,
the optional keys not used yet. The answer is compact JSON that always matches the schema's shape
(values are still validated by the client afterwards).

The decoder works against `TokenModel`, a small interface (vocabulary pieces, tokenize, feed
tokens and get the next logits); `local.py` adapts llama-cpp-python to it, and tests drive it with
a fake model to check that every output validates whatever the logits say.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Any, Protocol

import numpy as np

MAX_FREE_STRING_TOKENS = 96
MAX_ARRAY_ITEMS = 256
MAX_FRACTION_DIGITS = 6
MAX_INTEGER_DIGITS = 15
PROB_FLOOR = 1e-4  # a branch less likely than this is not evaluated for value probabilities
_NUMBER_CHARS = frozenset(b"0123456789.-")
_COMPLETE_NUMBER = re.compile(r"-?(0|[1-9][0-9]*)(\.[0-9]+)?")
_IGNORED_KEYWORDS = frozenset(
    {"title", "description", "default", "examples", "$schema", "$id", "$comment"}
)
_SUPPORTED_KEYWORDS = {
    "object": {"type", "properties", "required", "additionalProperties"},
    "array": {"type", "items", "minItems", "maxItems"},
    "number": {"type", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"},
    "integer": {"type", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"},
    "string": {"type", "enum", "maxLength", "minLength"},
    "boolean": {"type"},
    "null": {"type"},
}


class SchemaNotSupported(ValueError):
    """The schema uses something this decoder cannot fill in (the caller falls back)."""


class FillDeadEnd(RuntimeError):
    """No token continues the answer validly (the caller falls back to another decoder)."""


class TokenModel(Protocol):
    """What the decoder needs from a language model."""

    def pieces(self) -> Sequence[bytes]:
        """Every token id's text as bytes (b"" for control tokens)."""
        ...

    def end_token(self) -> int:
        """The end-of-answer token."""
        ...

    def tokenize(self, text: bytes) -> list[int]:
        """Tokens of plain text (no special tokens, no BOS)."""
        ...

    def feed(self, tokens: list[int]) -> np.ndarray:
        """Append tokens to the context and return the logits of the next token."""
        ...

    def peek(self, tokens: list[int]) -> np.ndarray:
        """The logits after `tokens`, leaving the context as it was (used only to compute the
        probabilities of values the answer does not take)."""
        ...


@dataclass
class Vocabulary:
    """Lookups over a model's token pieces, built once per model."""

    pieces: list[bytes]
    by_piece: dict[bytes, int] = field(default_factory=dict)
    numeric: list[tuple[int, bytes]] = field(default_factory=list)
    plain: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    plain_chars: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    _starting: dict[bytes, np.ndarray] = field(default_factory=dict)

    @classmethod
    def build(cls, pieces: Sequence[bytes]) -> Vocabulary:
        vocab = cls(list(pieces))
        plain = []
        for token, piece in enumerate(vocab.pieces):
            if not piece:
                continue
            vocab.by_piece.setdefault(piece, token)
            if set(piece) <= _NUMBER_CHARS:
                vocab.numeric.append((token, piece))
            if _plain_string_piece(piece):
                plain.append(token)
        vocab.plain = np.array(plain, dtype=np.intp)
        vocab.plain_chars = np.array(
            [len(vocab.pieces[t].decode("utf-8")) for t in plain], dtype=np.intp
        )
        return vocab

    def starting_with(self, firsts: bytes) -> np.ndarray:
        """Ids of tokens whose text starts with one of the bytes in `firsts`."""
        if firsts not in self._starting:
            ids = [t for t, p in enumerate(self.pieces) if p and p[0] in firsts]
            self._starting[firsts] = np.array(ids, dtype=np.intp)
        return self._starting[firsts]


def _plain_string_piece(piece: bytes) -> bool:
    """A token that can sit inside a JSON string as is: valid UTF-8, no quote, backslash or
    control character."""
    if b'"' in piece or b"\\" in piece or any(b < 0x20 for b in piece):
        return False
    try:
        piece.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


# --------------------------------------------------------------------------- schema support


def _resolve(schema: Any, root: dict[str, Any], depth: int = 0) -> dict[str, Any]:
    if not isinstance(schema, dict):
        raise SchemaNotSupported("every subschema must be an object")
    ref = schema.get("$ref")
    if ref is None:
        return schema
    if depth > 16 or not isinstance(ref, str):
        raise SchemaNotSupported("recursive or odd $ref")
    for prefix in ("#/$defs/", "#/definitions/"):
        if ref.startswith(prefix):
            defs = root.get(prefix[2:-1], {})
            target = defs.get(ref[len(prefix) :]) if isinstance(defs, dict) else None
            if target is not None:
                return _resolve(target, root, depth + 1)
    raise SchemaNotSupported(f"unresolvable $ref {ref!r}")


def _kind(schema: dict[str, Any]) -> str:
    if "enum" in schema:
        return "enum"
    if "const" in schema:
        return "const"
    kind = schema.get("type")
    if not isinstance(kind, str) or kind not in _SUPPORTED_KEYWORDS:
        raise SchemaNotSupported(f"type {kind!r}")
    return kind


def check_supported(schema: Any, root: dict[str, Any] | None = None, depth: int = 0) -> None:
    """Raise SchemaNotSupported unless `schema` can be filled in by this decoder."""
    root = schema if root is None else root
    node = _resolve(schema, root)
    if depth > 32:
        raise SchemaNotSupported("schema nested too deeply")
    kind = _kind(node)
    keys = set(node) - _IGNORED_KEYWORDS - {"$defs", "definitions", "$ref"}
    if kind in ("enum", "const"):
        values = node["enum"] if kind == "enum" else [node["const"]]
        if not isinstance(values, list) or not values:
            raise SchemaNotSupported("empty enum")
        if keys - {"enum", "const", "type"}:
            raise SchemaNotSupported(f"enum with {sorted(keys)}")
        return
    extra = keys - _SUPPORTED_KEYWORDS[kind]
    if extra:
        raise SchemaNotSupported(f"{kind} with {', '.join(sorted(extra))}")
    if kind == "object":
        if "properties" not in node and node.get("additionalProperties") is not False:
            raise SchemaNotSupported("free-form object (no properties)")
        props = node.get("properties", {})
        if not isinstance(props, dict):
            raise SchemaNotSupported("properties must be an object")
        required = node.get("required", [])
        if any(name not in props for name in required):
            raise SchemaNotSupported("a required property has no schema")
        for sub in props.values():
            check_supported(sub, root, depth + 1)
    elif kind == "array":
        if not isinstance(node.get("items"), dict):
            raise SchemaNotSupported("array items must be one schema")
        low, high = _array_bounds(node)
        if low < 1 and low != high:
            raise SchemaNotSupported("variable-length array that may be empty")
        if high < low:
            raise SchemaNotSupported("array with maxItems < minItems")
        check_supported(node["items"], root, depth + 1)


def _array_bounds(node: dict[str, Any]) -> tuple[int, int]:
    low = int(node.get("minItems", 0))
    high = int(node.get("maxItems", max(low, MAX_ARRAY_ITEMS)))
    return low, min(high, max(low, MAX_ARRAY_ITEMS))


def _number_bounds(node: dict[str, Any]) -> tuple[float, float]:
    low, high = -math.inf, math.inf
    for key, is_low in (("minimum", True), ("exclusiveMinimum", True)):
        value = node.get(key)
        if isinstance(value, int | float) and not isinstance(value, bool) and is_low:
            low = max(low, float(value))
    for key in ("maximum", "exclusiveMaximum"):
        value = node.get(key)
        if isinstance(value, int | float) and not isinstance(value, bool):
            high = min(high, float(value))
    return low, high


# --------------------------------------------------------------------------- numbers


@dataclass(frozen=True)
class NumberRule:
    """Which digit strings a bounded number (or integer) may grow into."""

    low: float
    high: float
    integer: bool

    @property
    def max_int_digits(self) -> int:
        biggest = max(abs(self.low), abs(self.high))
        if not math.isfinite(biggest):
            return MAX_INTEGER_DIGITS
        return max(1, len(str(int(biggest))))

    def _reachable(self, start: float, end: float | None, sign: float) -> bool:
        """Whether digits appended to a prefix, whose magnitudes fill [start, end) (just
        `start` when end is None), can land inside [low, high]. `end` is computed exactly by
        the caller (4.998 + 0.001 in floats is above 4.999, and would admit -4.998 for -4.999)."""
        if end is None:
            return self.low <= sign * start <= self.high
        if sign > 0:
            return start <= self.high and end > self.low
        return -start >= self.low and -end < self.high

    def prefix_ok(self, text: str) -> bool:
        """`text` is the start of at least one number inside the bounds."""
        negative = text.startswith("-")
        body = text[1:] if negative else text
        if negative and self.low >= 0:
            return False
        if "-" in body or body.count(".") > 1:
            return False
        sign = -1.0 if negative else 1.0
        if "." in body:
            whole, frac = body.split(".")
            if self.integer or not whole.isdigit() or (frac and not frac.isdigit()):
                return False
            if (len(whole) > 1 and whole[0] == "0") or len(frac) > MAX_FRACTION_DIGITS:
                return False
            base = Decimal(f"{whole}.{frac or '0'}")
            end = None if len(frac) == MAX_FRACTION_DIGITS else base + Decimal(1).scaleb(-len(frac))
            return self._reachable(float(base), None if end is None else float(end), sign)
        if not body:
            return True
        if not body.isdigit() or (len(body) > 1 and body[0] == "0"):
            return False
        if len(body) > self.max_int_digits:
            return False
        value = int(body)
        if body == "0":
            return self._reachable(0.0, None if self.integer else 1.0, sign)
        for extra in range(self.max_int_digits - len(body) + 1):
            scale = 10**extra
            if self.integer:
                # the integers value*scale .. (value+1)*scale - 1, as a half-open range
                if self._reachable(float(value * scale), (value + 1) * scale - 0.5, sign):
                    return True
            elif self._reachable(float(value * scale), float((value + 1) * scale), sign):
                return True
        return False

    @property
    def small(self) -> bool:
        """Few enough values to give each a probability (a score range, not a measurement)."""
        return math.isfinite(self.low) and math.isfinite(self.high) and self.high - self.low < 64

    def complete(self, text: str) -> bool:
        """`text` is a whole number inside the bounds."""
        if not _COMPLETE_NUMBER.fullmatch(text) or (self.integer and "." in text):
            return False
        return self.low <= float(text) <= self.high


# --------------------------------------------------------------------------- the decoder


class SchemaFiller:
    """Fill in one answer for `schema` with `model`; see the module docstring."""

    def __init__(
        self,
        model: TokenModel,
        vocab: Vocabulary,
        temperature: float = 0.0,
        top_p: float = 1.0,
        seed: int | None = None,
        value_probs: dict[tuple[str | int, ...], dict[Any, float]] | None = None,
    ) -> None:
        self.model = model
        self.vocab = vocab
        self.temperature = temperature
        self.top_p = top_p
        self.rng = np.random.default_rng(seed)
        #: when given, filled with the model's probability of each allowed value at the
        #: bounded-integer and enum leaves, keyed by the leaf's path (see `gamellm.llm.value_probs`)
        self.value_probs = value_probs
        self.path: list[str | int] = []
        self.out = bytearray()
        self._pending = bytearray()
        self._unfed: list[int] = []
        self._logits: np.ndarray | None = None
        self.chosen_tokens = 0

    # --- low level ---------------------------------------------------------------------

    def start(self, logits: np.ndarray) -> None:
        """Begin after the prompt, whose next-token logits are given."""
        self._logits = logits

    def force(self, text: bytes) -> None:
        self.out += text
        self._pending += text

    def _next_logits(self) -> np.ndarray:
        tokens = self._unfed + (self.model.tokenize(bytes(self._pending)) if self._pending else [])
        self._unfed, self._pending = [], bytearray()
        if tokens:
            self._logits = self.model.feed(tokens)
        if self._logits is None:
            raise RuntimeError("SchemaFiller.start was not called")
        return self._logits

    def _commit(self, token: int) -> bytes:
        piece = self.vocab.pieces[token]
        self.out += piece
        self._unfed.append(token)
        self.chosen_tokens += 1
        return piece

    def _pick(self, scores: list[float]) -> int:
        """Index of the chosen candidate: the best at temperature 0, else nucleus sampling."""
        values = np.asarray(scores, dtype=np.float64)
        if self.temperature <= 0.0 or len(values) == 1 or not np.isfinite(values.max()):
            return int(np.argmax(values))
        z = (values - values.max()) / self.temperature
        probs = np.exp(z)
        probs /= probs.sum()
        order = np.argsort(-probs)
        keep = order[: int(np.searchsorted(np.cumsum(probs[order]), self.top_p) + 1)]
        kept = probs[keep] / probs[keep].sum()
        return int(keep[self.rng.choice(len(keep), p=kept)])

    def _end_score(self, logits: np.ndarray, followers: bytes | None) -> float:
        """How much the model wants to stop here: its best token that starts what follows."""
        if followers is None:
            return float(logits[self.model.end_token()])
        ids = self.vocab.starting_with(followers)
        return float(logits[ids].max()) if ids.size else -math.inf

    def _pick_token(
        self,
        logits: np.ndarray,
        tokens: Sequence[int] | np.ndarray,
        can_end: bool,
        followers: bytes | None,
    ) -> int | None:
        """The model's choice among `tokens`, or None when it ends the value here instead."""
        ids = np.asarray(tokens, dtype=np.intp)
        scores = logits[ids].astype(np.float64).tolist() if ids.size else []
        if can_end:
            scores.append(self._end_score(logits, followers))
        if not scores:
            raise FillDeadEnd("no token continues the answer within the schema")
        pick = self._pick(scores)
        return None if pick == len(ids) else int(ids[pick])

    # --- choices -------------------------------------------------------------------------

    def choose(self, options: Sequence[bytes], followers: bytes | None) -> int:
        """Let the model pick one of `options` token by token; once only one option fits what
        it has chosen so far, the rest is forced. `followers` are the bytes that may come next
        (used when one option is a prefix of another)."""
        done = b""
        alive = list(range(len(options)))
        while True:
            alive = [i for i in alive if options[i].startswith(done)]
            if len(alive) == 1:
                self.force(options[alive[0]][len(done) :])
                return alive[0]
            if all(options[i] != done for i in alive):
                shared = _token_safe_prefix([options[i][len(done) :] for i in alive])
                if shared:
                    self.force(shared)
                    done += shared
                    continue
            logits = self._next_logits()
            tokens: list[int] = []
            for i in alive:
                rest = options[i][len(done) :]
                for n in range(1, len(rest) + 1):
                    token = self.vocab.by_piece.get(rest[:n])
                    if token is not None and token not in tokens:
                        tokens.append(token)
            finished = [i for i in alive if options[i] == done]
            token = self._pick_token(logits, tokens, bool(finished), followers)
            if token is None:
                return finished[0]
            done += self._commit(token)

    def number(self, rule: NumberRule, followers: bytes | None) -> float | int:
        """Digits chosen by the model, always a number inside the rule's bounds."""
        if self.value_probs is not None and rule.integer and rule.small:
            self.value_probs[tuple(self.path)] = self._integer_probs(rule, followers)
        text = ""
        while True:
            tokens = [t for t, p in self.vocab.numeric if rule.prefix_ok(text + p.decode())]
            can_end = rule.complete(text)
            if len(tokens) == 1 and not can_end:  # e.g. the "." after a leading "0"
                piece = self.vocab.pieces[tokens[0]]
                self.force(piece)
                text += piece.decode()
                continue
            if not tokens and can_end:
                return int(text) if rule.integer else float(text)
            token = self._pick_token(self._next_logits(), tokens, can_end, followers)
            if token is None:
                return int(text) if rule.integer else float(text)
            text += self._commit(token).decode()

    # --- value probabilities --------------------------------------------------------------

    def _softmax(self, logits: np.ndarray, tokens: Sequence[int], end: float | None) -> np.ndarray:
        scores = [float(logits[t]) for t in tokens] + ([end] if end is not None else [])
        values = np.asarray(scores, dtype=np.float64)
        if not np.isfinite(values.max()):
            return np.full(len(values), 1.0 / max(len(values), 1))
        weights = np.exp(values - values.max())
        return np.asarray(weights / weights.sum(), dtype=np.float64)

    def _integer_probs(self, rule: NumberRule, followers: bytes | None) -> dict[Any, float]:
        """P(value) of every integer the rule allows: the model's probabilities of the digit
        tokens that spell it (and of ending there), renormalised over what the schema allows.
        Branches the greedy answer does not take are evaluated with `peek`."""
        out: dict[Any, float] = {}

        def visit(text: str, logits: np.ndarray, path: list[int], weight: float) -> None:
            tokens = [t for t, p in self.vocab.numeric if rule.prefix_ok(text + p.decode())]
            can_end = rule.complete(text)
            end = self._end_score(logits, followers) if can_end else None
            probs = self._softmax(logits, tokens, end)
            if can_end:
                out[int(text)] = out.get(int(text), 0.0) + weight * float(probs[-1])
            for token, p in zip(tokens, probs[: len(tokens)], strict=True):
                share = weight * float(p)
                if share < PROB_FLOOR:
                    continue
                child = text + self.vocab.pieces[token].decode()
                grows = any(rule.prefix_ok(child + q.decode()) for _, q in self.vocab.numeric)
                if not grows:
                    if rule.complete(child):
                        out[int(child)] = out.get(int(child), 0.0) + share
                    continue
                visit(child, self.model.peek([*path, token]), [*path, token], share)

        visit("", self._next_logits(), [], 1.0)
        total = sum(out.values())
        return {v: p / total for v, p in sorted(out.items())} if total > 0 else {}

    def _choice_probs(self, options: Sequence[bytes], followers: bytes | None) -> dict[int, float]:
        """P(option) for options that are each one token of their own (else {})."""
        tokens = [self.vocab.by_piece.get(option) for option in options]
        if any(t is None for t in tokens) or len(set(tokens)) != len(tokens):
            return {}
        probs = self._softmax(self._next_logits(), [int(t) for t in tokens if t is not None], None)
        return {i: float(p) for i, p in enumerate(probs)}

    def free_string(self, max_chars: int | None, min_chars: int) -> None:
        """A string's characters (the quotes are forced around it): any plain token, until the
        model prefers the closing quote or the length limit is reached."""
        chars = 0
        limit = MAX_FREE_STRING_TOKENS * 4 if max_chars is None else int(max_chars)
        for _ in range(MAX_FREE_STRING_TOKENS):
            if chars >= limit:
                return
            tokens = self.vocab.plain[self.vocab.plain_chars <= limit - chars]
            can_end = chars >= min_chars or not tokens.size
            token = self._pick_token(self._next_logits(), tokens, can_end, b'"')
            if token is None:
                return
            chars += len(self._commit(token).decode("utf-8"))

    # --- the schema walk ---------------------------------------------------------------

    def value(self, schema: Any, root: dict[str, Any], followers: bytes | None) -> None:
        node = _resolve(schema, root)
        kind = _kind(node)
        if kind in ("enum", "const"):
            values = node["enum"] if kind == "enum" else [node["const"]]
            if all(isinstance(v, str) for v in values):
                self.force(b'"')
                options = [_json(v)[1:-1] for v in values]
                if self.value_probs is not None:
                    probs = self._choice_probs(options, b'"')
                    if probs:
                        self.value_probs[tuple(self.path)] = {
                            values[i]: p for i, p in probs.items()
                        }
                self.choose(options, b'"')
                self.force(b'"')
            else:
                self.choose([_json(v) for v in values], followers)
        elif kind == "object":
            self._object(node, root)
        elif kind == "array":
            self._array(node, root)
        elif kind in ("number", "integer"):
            low, high = _number_bounds(node)
            self.number(NumberRule(low, high, kind == "integer"), followers)
        elif kind == "string":
            self.force(b'"')
            self.free_string(node.get("maxLength"), int(node.get("minLength", 0)))
            self.force(b'"')
        elif kind == "boolean":
            self.choose([b"true", b"false"], followers)
        else:
            self.force(b"null")

    def _object(self, node: dict[str, Any], root: dict[str, Any]) -> None:
        props: dict[str, Any] = node.get("properties", {})
        required = [name for name in props if name in set(node.get("required", []))]
        optional = [name for name in props if name not in required]
        self.force(b"{")
        first = True
        for name in required:
            self.force((b"" if first else b",") + _json(name) + b":")
            self.path.append(name)
            self.value(props[name], root, b",}")
            self.path.pop()
            first = False
        while optional:
            sep = b"" if first else b","
            options = [sep + _json(name) + b":" for name in optional] + [b"}"]
            pick = self.choose(options, None)
            if pick == len(optional):
                return
            name = optional.pop(pick)
            self.path.append(name)
            self.value(props[name], root, b",}")
            self.path.pop()
            first = False
        self.force(b"}")

    def _array(self, node: dict[str, Any], root: dict[str, Any]) -> None:
        low, high = _array_bounds(node)
        self.force(b"[")
        for index in range(high):
            if index:
                if index >= low and self.choose([b",", b"]"], None) == 1:
                    return
                if index < low:
                    self.force(b",")
            self.path.append(index)
            self.value(node["items"], root, b",]")
            self.path.pop()
        self.force(b"]")


def _word_byte(byte: int) -> bool:
    return byte >= 0x80 or chr(byte).isalnum()


def _token_safe_prefix(rests: list[bytes]) -> bytes:
    """The text all `rests` start with, cut back so that forcing it does not split a word or
    leave a trailing space (a tokenizer would join those with what follows)."""
    shared = rests[0]
    for rest in rests[1:]:
        n = 0
        while n < min(len(shared), len(rest)) and shared[n] == rest[n]:
            n += 1
        shared = shared[:n]
    n = len(shared)
    while n > 0:
        last = shared[n - 1]
        if last == 0x20 or (
            _word_byte(last) and any(len(r) > n and _word_byte(r[n]) for r in rests)
        ):
            n -= 1
            continue
        break
    return shared[:n]


def _json(value: Any) -> bytes:
    return json.dumps(value, ensure_ascii=False, separators=(",", ":")).encode("utf-8")


def fill_schema(
    model: TokenModel,
    vocab: Vocabulary,
    prompt_logits: np.ndarray,
    schema: dict[str, Any],
    temperature: float = 0.0,
    top_p: float = 1.0,
    seed: int | None = None,
    value_probs: dict[tuple[str | int, ...], dict[Any, float]] | None = None,
) -> tuple[str, int]:
    """The answer (compact JSON text) and how many tokens the model chose (the rest forced);
    with `value_probs` given, it is filled with the model's probability of every allowed value
    at each bounded-integer and enum leaf."""
    check_supported(schema)
    filler = SchemaFiller(model, vocab, temperature, top_p, seed, value_probs)
    filler.start(prompt_logits)
    filler.value(schema, schema, None)
    return filler.out.decode("utf-8"), filler.chosen_tokens
