"""The LLM layer over real things: the embedded SmolLM2 model, `python -m llama_cpp.server`
serving it over HTTP to the openai backend, and the `gamellm llm check` command."""

from __future__ import annotations

import json
import threading
from collections.abc import Iterator

import jsonschema
import pytest

from cli_run import run_cli
from gamellm.llm import make_client

pytestmark = pytest.mark.slow

ACTIONS = [
    "(keep lane, keep lane)",
    "(keep lane, overtake)",
    "(brake, keep lane)",
    "(brake, overtake)",
]
PAYOFF_TABLE = {
    "type": "object",
    "properties": {
        "payoffs": {
            "type": "array",
            "minItems": 4,
            "maxItems": 4,
            "items": {
                "type": "object",
                "properties": {
                    "joint_action": {"type": "integer", "minimum": 0, "maximum": 3},
                    "red": {"type": "integer", "minimum": -10, "maximum": 10},
                    "green": {"type": "integer", "minimum": -10, "maximum": 10},
                },
                "required": ["joint_action", "red", "green"],
                "additionalProperties": False,
            },
        }
    },
    "required": ["payoffs"],
    "additionalProperties": False,
}
PROMPT = [
    {
        "role": "system",
        "content": "You design payoffs of two-player games for a highway. Answer in JSON only.",
    },
    {
        "role": "user",
        "content": "Red drives ahead of Green in the same lane. Joint actions, numbered 0-3: "
        + "; ".join(f"{i}: {a}" for i, a in enumerate(ACTIONS))
        + ". For each joint action give integer payoffs from -10 to 10 for red and for green.",
    },
]


@pytest.fixture(autouse=True)
def _isolated(tmp_path, monkeypatch):
    monkeypatch.setenv("GAMELLM_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("GAMELLM_MODEL", raising=False)


def test_embedded_model_returns_a_schema_valid_payoff_table(tmp_path, monkeypatch):
    client = make_client(cache=True, transcript_path=str(tmp_path / "t.jsonl"))
    assert client.backend.name == "local"
    resp = client.complete(PROMPT, schema=PAYOFF_TABLE, max_tokens=200)
    jsonschema.validate(resp.data, PAYOFF_TABLE)
    assert resp.completion_tokens > 0 and resp.prompt_tokens > 0 and not resp.cached

    # The repeat comes from the cache, not the model: the model may not even be asked (this
    # replaces a wall-clock bound, which a busy machine could break).
    def no_model(*args, **kwargs):
        raise AssertionError("the cached answer went to the model")

    monkeypatch.setattr(client.backend, "generate", no_model)
    again = client.complete(PROMPT, schema=PAYOFF_TABLE, max_tokens=200)
    assert again.cached and again.data == resp.data
    assert again.prompt_tokens == resp.prompt_tokens and again.retries == 0
    assert client.stats.as_dict()["cached"] == 1
    records = [json.loads(line) for line in (tmp_path / "t.jsonl").read_text().splitlines()]
    assert [r["cached"] for r in records] == [False, True]


def test_embedded_model_is_shared_safely_between_threads():
    client = make_client(cache=False)
    schema = {"type": "object", "properties": {"n": {"type": "integer"}}, "required": ["n"]}
    results: list = []
    errors: list = []

    def ask(i: int) -> None:
        try:
            msgs = [{"role": "user", "content": f"Reply with a JSON object with n = {i}."}]
            results.append(client.complete(msgs, schema=schema, max_tokens=20).data)
        except Exception as exc:  # collected and asserted below
            errors.append(exc)

    threads = [threading.Thread(target=ask, args=(i,)) for i in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert errors == [] and len(results) == 2
    assert all(isinstance(r["n"], int) for r in results)
    assert client.stats.as_dict()["calls"] == 2


def test_backends_with_other_thread_counts_share_one_model_and_answer_alike():
    """The default thread count depends on how busy the machine is when a backend is made, so
    one process makes backends with different counts: they share one loaded model (not one
    copy each), each call runs on its own backend's count, and the answer does not change."""
    from gamellm.llm.backends.local import LocalBackend
    from gamellm.llm.types import SamplingParams

    one, two = LocalBackend(n_threads=1), LocalBackend(n_threads=2)
    assert one.load() is two.load()
    schema = {"type": "object", "properties": {"n": {"type": "integer"}}, "required": ["n"]}
    msgs = [{"role": "user", "content": "Reply with a JSON object with n = 3."}]
    answers = []
    for backend in (one, two, one):
        answers.append(backend.generate(msgs, schema, SamplingParams()).text)
        model = backend.load()
        assert (model.n_threads, model.n_threads_batch) == (backend.n_threads,) * 2
    assert answers[0] == answers[1] == answers[2]


@pytest.fixture
def llama_server(tmp_path) -> Iterator[str]:
    """`python -m llama_cpp.server` with the embedded model on a free loopback port."""
    from devtools.serve import EmbeddedServer

    with EmbeddedServer(log=tmp_path / "server.log", start_timeout_s=90) as url:
        yield url


def test_openai_backend_makes_a_structured_call_to_llama_cpp_server(llama_server, monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "dummy")
    client = make_client(f"openai:smollm2@{llama_server}", cache=False, timeout=120)
    resp = client.complete(PROMPT, schema=PAYOFF_TABLE, max_tokens=200)
    jsonschema.validate(resp.data, PAYOFF_TABLE)
    # llama.cpp's server rejects the json_schema form; auto-detection settles on its own form
    assert client.backend.dialect == "json_object"
    assert resp.completion_tokens > 0
    assert client.stats.as_dict()["failures"] == 0


def test_openai_backend_reads_value_probabilities_from_the_servers_logprobs(
    llama_server, monkeypatch
):
    monkeypatch.setenv("OPENAI_API_KEY", "dummy")
    client = make_client(f"openai:smollm2@{llama_server}", cache=False, timeout=120)
    schema = {
        "type": "object",
        "properties": {"pick": {"type": "string", "enum": ["A", "B", "C"]}},
        "required": ["pick"],
        "additionalProperties": False,
    }
    msgs = [{"role": "user", "content": "Pick A, B or C."}]
    resp = client.complete(msgs, schema=schema, max_tokens=20, value_probs=True)
    dist = resp.value_probs[("pick",)]
    assert sum(dist.values()) == pytest.approx(1.0) and resp.data["pick"] in dist


def test_cli_llm_check_with_the_embedded_model(tmp_path, capfd):
    env = {"GAMELLM_CACHE_DIR": str(tmp_path), "GAMELLM_MODEL": None}
    done = run_cli(["llm", "check", "--json"], capfd, env=env)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["ok"] and out["schema_valid"] and out["error"] is None
    assert out["model"].startswith("local:SmolLM2")
    assert "tokens/s" in done.stderr


def test_prompt_longer_than_the_context_is_a_clear_error():
    from gamellm.llm import LLMUnavailableError

    client = make_client(cache=False, n_ctx=256)
    long = [{"role": "user", "content": "payoff table row. " * 200}]
    with pytest.raises(LLMUnavailableError, match="GAMELLM_LOCAL_N_CTX"):
        client.complete(long, schema={"type": "object"}, max_tokens=10)


def test_fill_decoder_sees_the_prompt_the_grammar_decoder_sees_and_both_answer_validly():
    """The filler formats the chat like llama-cpp-python does (same prompt tokens, so the KV
    prefix of one is reused by the other), and both decoders answer the payoff schema."""
    from gamellm.llm.backends.local import LocalBackend
    from gamellm.llm.backends.local_fill import _adapter

    answers = {}
    for decoder in ("grammar", "fill"):
        client = make_client(cache=False, decoder=decoder)
        answers[decoder] = client.complete(PROMPT, schema=PAYOFF_TABLE, max_tokens=200)
        jsonschema.validate(answers[decoder].data, PAYOFF_TABLE)
    llama = LocalBackend().load()
    prompt = _adapter(llama).prompt_tokens(PROMPT)
    assert answers["fill"].prompt_tokens == answers["grammar"].prompt_tokens == len(prompt)
    assert list(llama.input_ids[: len(prompt)]) == prompt  # what was evaluated last
    assert answers["fill"].text.startswith('{"payoffs":[{"joint_action":')


def test_fill_decoder_falls_back_to_the_grammar_for_schemas_it_cannot_write(monkeypatch):
    from gamellm.llm.backends import local

    filled, grammar = [], []
    real_fill = local.fill_answer

    def spy_fill(*args, **kwargs):
        filled.append(real_fill(*args, **kwargs))
        return filled[-1]

    monkeypatch.setattr(local, "fill_answer", spy_fill)
    model = local.LocalBackend().load()
    real_grammar = model.create_chat_completion

    def spy_grammar(**kwargs):
        grammar.append(kwargs.get("response_format"))
        return real_grammar(**kwargs)

    monkeypatch.setattr(model, "create_chat_completion", spy_grammar)
    client = make_client(cache=False, decoder="fill")
    schema = {
        "type": "object",
        "properties": {"n": {"anyOf": [{"type": "integer"}, {"type": "null"}]}},
        "required": ["n"],
    }
    msgs = [{"role": "user", "content": "Reply with a JSON object with n = 4."}]
    data = client.complete(msgs, schema=schema, max_tokens=20).data
    jsonschema.validate(data, schema)
    assert filled == [None]  # the filler declined this schema ...
    assert len(grammar) == 1 and grammar[0]["type"] == "json_object"  # ... the grammar answered


def test_embedded_model_gives_value_probabilities_that_agree_with_its_answer():
    client = make_client(cache=False)
    schema = {
        "type": "object",
        "properties": {
            "scores": {
                "type": "array",
                "minItems": 2,
                "maxItems": 2,
                "items": {"type": "integer", "minimum": 0, "maximum": 10},
            },
            "pick": {"type": "string", "enum": ["A", "B", "C"]},
        },
        "required": ["scores", "pick"],
        "additionalProperties": False,
    }
    msgs = [{"role": "user", "content": "Score two options from 0 to 10, then pick A, B or C."}]
    resp = client.complete(msgs, schema=schema, max_tokens=40, value_probs=True)
    probs = resp.value_probs
    assert set(probs) == {("scores", 0), ("scores", 1), ("pick",)}
    for path, dist in probs.items():
        assert sum(dist.values()) == pytest.approx(1.0)
        given = resp.data[path[0]] if len(path) == 1 else resp.data[path[0]][path[1]]
        assert max(dist, key=dist.get) == given  # greedy decoding takes the most probable value
    assert set(probs[("scores", 0)]) <= set(range(11))
    assert set(probs[("pick",)]) == {"A", "B", "C"}


def test_unknown_decoder_is_a_configuration_error(monkeypatch):
    from gamellm.llm import LLMConfigError

    monkeypatch.setenv("GAMELLM_LOCAL_DECODER", "beam")
    with pytest.raises(LLMConfigError, match="GAMELLM_LOCAL_DECODER"):
        make_client(cache=False)


# a prompt whose answer changed with the KV cache reused at the last shared token (before the
# chunked reuse): fresh, it was 1..6 in every row; after itself, all ones
SCORE_TABLE_PROMPT = [
    {
        "role": "user",
        "content": "Score every pair of Red's options A..F and Green's options A..F from  0 to"
        ' 10 for the team. Answer {"scores": [[...], ...]}: 6 rows of 6 integers.',
    }
]


def test_guessed_continuations_save_passes_and_leave_the_cache_as_fed():
    """A 6x6 score table: with guesses the filler needs fewer forward passes (24 instead of 43
    when written), and on this prompt it writes the same answer as without. Both figures are
    regression guards: llama.cpp's logits for tokens evaluated in a batch differ slightly from
    one-at-a-time ones, so the answers need not agree on every prompt."""
    from gamellm.design.scores import table_schema
    from gamellm.llm.backends.local import LocalBackend
    from gamellm.llm.backends.local_fill import _adapter

    schema = table_schema([6, 6], ["Red", "Green"])
    llama = LocalBackend().load()
    feeder = _adapter(llama).feeder
    runs, default = {}, feeder.drafting
    try:
        for drafting in (False, True):
            feeder.drafting = drafting
            before = feeder.passes
            answer = make_client(cache=False).complete(
                SCORE_TABLE_PROMPT, schema=schema, max_tokens=200
            )
            runs[drafting] = (answer.data, feeder.passes - before)
            assert feeder.fed == llama.n_tokens  # no guessed token is left in the cache
    finally:
        feeder.drafting = default
    assert runs[True][0] == runs[False][0]
    assert runs[True][1] <= 0.6 * runs[False][1], runs


def test_an_answer_depends_on_its_prompt_not_on_the_calls_before_it():
    """One prompt asked with an empty KV cache, again right after itself, and after another
    prompt that shares most of it: the same answer each time (a prefix is reused only up to a
    chunk boundary, so the rest is evaluated in the same batches as in a fresh process)."""
    from gamellm.design.scores import table_schema
    from gamellm.llm.backends.local import LocalBackend

    schema = table_schema([6, 6], ["Red", "Green"])
    other = [{"role": "user", "content": SCORE_TABLE_PROMPT[0]["content"] + " Safety first."}]
    client = make_client(cache=False)

    def answer(prompt: list[dict[str, str]]) -> str:
        return client.complete(prompt, schema=schema, max_tokens=200).text

    LocalBackend().load().reset()
    fresh = answer(SCORE_TABLE_PROMPT)
    again = answer(SCORE_TABLE_PROMPT)
    answer(other)
    assert answer(SCORE_TABLE_PROMPT) == again == fresh
