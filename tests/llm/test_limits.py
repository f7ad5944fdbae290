"""Per-model call limits: the bookkeeping, the client hook, and the local limiter against a
loopback server that records how many requests it serves at once (`devtools.loopback`)."""

from __future__ import annotations

import time

import pytest
from devtools.loopback import LoopbackServer, call_many

from gamellm.llm import CallBudgetExceeded, LLMClient
from gamellm.llm.backends.scripted import ScriptedBackend
from gamellm.llm.limits import Limits, LimitState, LocalLimiter

SCHEMA = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}


@pytest.fixture
def server():
    with LoopbackServer() as srv:
        yield srv


def test_limit_state_counts_slots_a_window_and_a_budget():
    state = LimitState("m", Limits(concurrency=2, calls_per_minute=18, budget=4, period_s=10))
    a, _ = state.try_acquire(0.0)
    b, _ = state.try_acquire(0.0)
    blocked, wait = state.try_acquire(0.0)
    assert a is not None and b is not None and blocked is None and wait == float("inf")
    state.release(a)
    c, _ = state.try_acquire(1.0)
    state.release(b)
    state.release(c)
    blocked, wait = state.try_acquire(2.0)  # 18 a minute: 3 grants per window of 10 s
    assert blocked is None and wait == pytest.approx(8.0)
    d, _ = state.try_acquire(10.5)  # the first grant left the window
    assert d is not None and state.spent == 4 and state.max_out == 2
    state.release(d)
    with pytest.raises(CallBudgetExceeded, match="model m: its budget of 4 call"):
        state.try_acquire(100.0)
    assert state.exhausted


def test_a_resumed_limiter_starts_from_the_calls_already_spent_and_expires_dead_holders():
    state = LimitState("m", Limits(concurrency=1, budget=3), spent=2)
    ticket, _ = state.try_acquire(0.0)
    assert ticket is not None and state.exhausted
    with pytest.raises(CallBudgetExceeded):
        state.try_acquire(1.0)
    state2 = LimitState("m", Limits(concurrency=1))
    state2.try_acquire(0.0)
    assert state2.try_acquire(1.0)[0] is None
    assert state2.expire(100.0, lease_s=50.0) == 1
    assert state2.try_acquire(100.0)[0] is not None


def test_limits_are_validated():
    with pytest.raises(ValueError):
        Limits(concurrency=0)
    with pytest.raises(ValueError):
        Limits(calls_per_minute=0)
    with pytest.raises(ValueError):
        Limits(budget=-1)
    assert not Limits().limited and Limits(budget=0).limited


@pytest.mark.slow
def test_the_local_limiter_bounds_concurrent_calls_to_a_server(server):
    assert call_many(server.url, None, threads=8, calls=3) == 24
    unlimited = server.max_in_flight
    assert unlimited > 2  # without a limiter the threads overlap: the check below can fail
    server.max_in_flight = 0
    limiter = LocalLimiter("m", Limits(concurrency=2))
    assert call_many(server.url, limiter, threads=8, calls=3) == 24
    assert server.max_in_flight == 2
    assert limiter.snapshot() == {"spent": 24, "in_flight": 0, "max_in_flight": 2}


@pytest.mark.slow
def test_calls_per_minute_spread_the_calls_over_the_window():
    # 120 calls per minute counted in windows of 0.5 s: one call per half second
    limiter = LocalLimiter("m", Limits(calls_per_minute=120, period_s=0.5))
    client = LLMClient(ScriptedBackend(['{"a": 1}'] * 4), cache=False, limiter=limiter)
    started = time.monotonic()
    for i in range(4):
        client.complete([{"role": "user", "content": str(i)}], schema=SCHEMA)
    assert time.monotonic() - started >= 1.4


def test_the_budget_counts_backend_requests_and_cache_hits_are_free(tmp_path):
    limiter = LocalLimiter("m", Limits(budget=2))
    backend = ScriptedBackend(['{"a": 1}', "not json", '{"a": 2}', '{"a": 3}'])
    client = LLMClient(backend, cache=True, cache_dir=str(tmp_path), limiter=limiter)
    ask = [{"role": "user", "content": "same"}]
    assert client.complete(ask, schema=SCHEMA).data == {"a": 1}
    assert client.complete(ask, schema=SCHEMA).cached  # a hit: no request, no budget
    assert limiter.snapshot()["spent"] == 1
    # a re-ask is a request too: "not json" then the re-ask spends the second call...
    with pytest.raises(CallBudgetExceeded, match="budget of 2 call"):
        client.complete([{"role": "user", "content": "other"}], schema=SCHEMA)
    assert limiter.snapshot() == {"spent": 2, "in_flight": 0, "max_in_flight": 1}
    assert limiter.exhausted


def test_a_failing_request_gives_its_slot_back():
    class Down:
        name, model = "down", "m"

        def cache_identity(self):
            return "down"

        def generate(self, messages, schema, params):
            raise RuntimeError("connection refused")

    limiter = LocalLimiter("m", Limits(concurrency=1))
    client = LLMClient(Down(), cache=False, limiter=limiter)
    for _ in range(3):  # would block forever on the second call if the slot leaked
        with pytest.raises(RuntimeError):
            client.complete([{"role": "user", "content": "x"}], schema=SCHEMA)
    assert limiter.snapshot()["in_flight"] == 0
