"""Value probabilities: read from OpenAI-style logprobs, carried by the client, cached."""

from __future__ import annotations

import math

import pytest

from gamellm.llm import LLMClient, LLMConfigError, make_client
from gamellm.llm.types import BackendReply
from gamellm.llm.value_probs import expected_value, from_json, from_logprobs, to_json

SCHEMA = {
    "type": "object",
    "properties": {
        "scores": {
            "type": "array",
            "minItems": 2,
            "maxItems": 2,
            "items": {"type": "integer", "minimum": 0, "maximum": 10},
        },
        "pick": {"type": "string", "enum": ["A", "B"]},
    },
    "required": ["scores", "pick"],
}
ASK = [{"role": "user", "content": "x"}]


def lp(p: float) -> float:
    return math.log(p)


def test_distributions_come_from_the_alternatives_of_the_first_token_of_each_value():
    text = '{"scores": [7, 10], "pick": "B"}'
    tokens = [
        ('{"scores": [', [('{"scores": [', 0.0)]),
        ("7", [("7", lp(0.6)), ("8", lp(0.3)), ("x", lp(0.1))]),
        (", ", [(", ", 0.0)]),
        ("10", [("10", lp(0.5)), ("9", lp(0.25)), ("1", lp(0.25))]),
        ('], "pick": "', [('], "pick": "', 0.0)]),
        ("B", [("B", lp(0.8)), ("A", lp(0.2))]),
        ('"}', [('"}', 0.0)]),
    ]
    probs = from_logprobs(text, tokens, SCHEMA)
    assert probs[("scores", 0)] == pytest.approx({7: 0.6 / 0.9, 8: 0.3 / 0.9})
    assert probs[("scores", 1)] == pytest.approx({10: 0.5, 9: 0.25, 1: 0.25})
    assert probs[("pick",)] == pytest.approx({"B": 0.8, "A": 0.2})
    assert expected_value(probs[("scores", 0)]) == pytest.approx((7 * 0.6 + 8 * 0.3) / 0.9)


def test_a_value_sharing_its_token_with_what_comes_before_is_still_found():
    text = '{"scores":[ 3,4],"pick":"A"}'
    tokens = [
        ('{"scores":[', [('{"scores":[', 0.0)]),
        (" 3", [(" 3", lp(0.5)), (" 4", lp(0.5))]),
        (",4", [(",4", 0.0)]),
        ('],"pick":"A', [('],"pick":"A', lp(0.9)), ('],"pick":"B', lp(0.1))]),
        ('"}', [('"}', 0.0)]),
    ]
    probs = from_logprobs(text, tokens, SCHEMA)
    assert probs[("scores", 0)] == pytest.approx({3: 0.5, 4: 0.5})
    assert probs[("scores", 1)] == {4: 1.0}  # no alternatives listed: certain
    assert probs[("pick",)] == pytest.approx({"A": 0.9, "B": 0.1})


def test_tokens_that_do_not_spell_the_answer_are_refused():
    with pytest.raises(ValueError, match="spell"):
        from_logprobs('{"pick": "A"}', [('{"pick": "B"}', [])], SCHEMA)


def test_json_form_round_trips():
    probs = {("scores", 0): {1: 0.5, 2: 0.5}, ("pick",): {"A": 1.0}}
    assert from_json(to_json(probs)) == probs


def test_a_backend_without_probabilities_is_a_configuration_error():
    client = make_client("scripted", replies=['{"scores": [1, 2], "pick": "A"}'])
    with pytest.raises(LLMConfigError, match="--scoring greedy"):
        client.complete(ASK, schema=SCHEMA, value_probs=True)


class CountingBackend:
    """A backend that answers with probabilities and counts its calls."""

    name = "counting"
    model = "counting"

    def __init__(self) -> None:
        self.calls = 0

    def cache_identity(self) -> str:
        return "counting"

    def generate(self, messages, schema, params):
        self.calls += 1
        probs = {("scores", 0): {1: 0.25, 3: 0.75}} if params.value_probs else None
        return BackendReply('{"scores": [3, 2], "pick": "A"}', 5, 5, "stop", probs)


def test_the_cache_keeps_probabilities_and_keys_them_apart(tmp_path):
    backend = CountingBackend()
    client = LLMClient(backend, cache=True, cache_dir=str(tmp_path))
    first = client.complete(ASK, schema=SCHEMA, value_probs=True)
    again = client.complete(ASK, schema=SCHEMA, value_probs=True)
    assert backend.calls == 1 and again.cached
    assert again.value_probs == first.value_probs == {("scores", 0): {1: 0.25, 3: 0.75}}
    plain = client.complete(ASK, schema=SCHEMA)  # a plain call is another request
    assert backend.calls == 2 and plain.value_probs is None
