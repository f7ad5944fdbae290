"""The batched simulator gives exactly what its previous implementation gave.

The previous `tick` (and `perceive`, `_targets`, `region_done`, the rollout loop) is kept frozen
in benchmarks/poacher_rollout.py, the benchmark that times the two; here both run side by side on
random batches (configurations, teams, positions, coverage, actions and active masks drawn at
random, with ties and repeated rows on purpose) and on real rollouts, and every state array and
return value must be equal: decision banks are checked by content hash and recorded results
depend on every bit.
"""

from __future__ import annotations

from collections.abc import Iterator
from types import ModuleType

import numpy as np
import pytest

from benchmark_peers import benchmark_module
from gamellm.tasks.poacher import dynamics, rollout
from gamellm.tasks.poacher.config import N_ACTIONS, PoacherConfig, responder_mask, team_names
from gamellm.tasks.poacher.dynamics import (
    BatchState,
    geometry,
    initial_state,
    legal_mask,
    region_done,
    run_until_decision,
    spawn,
    tick,
)
from gamellm.tasks.poacher.env import PoacherEnv
from gamellm.tasks.poacher.heuristic import HeuristicPlanner

CONFIGS = [
    PoacherConfig(),
    PoacherConfig(cells_per_region=3),  # no word per region row: the gathered path
    PoacherConfig(cells_per_region=2, perception_radius=40.0),
    PoacherConfig(cells_per_region=8, perception_radius=90.0, max_ticks=60),
    PoacherConfig(cells_per_region=5, map_size=200.0, team_speed=6.0, perception_radius=30.0),
    PoacherConfig(cells_per_region=1, perception_radius=250.0),  # the whole park in view
]
TEAMS = [
    ("responder", "drone"),
    ("responder", "responder", "drone"),
    ("drone", "responder", "drone", "responder"),
]


@pytest.fixture(scope="module")
def peer() -> Iterator[ModuleType]:
    with benchmark_module("poacher_rollout") as module:
        yield module


def assert_same(new: BatchState, old: BatchState) -> None:
    for name, value in old.__dict__.items():
        got = getattr(new, name)
        assert got.dtype == value.dtype, name
        assert np.array_equal(got, value), name


def random_batch(config: PoacherConfig, roles: tuple[str, ...], n: int, seed: int) -> BatchState:
    """Episodes in every kind of situation: some at the start, others anywhere with random
    coverage and knowledge; positions snapped to cell centres, region centres and midpoints
    (ties between cells), runs of identical rows, a few finished episodes."""
    rng = np.random.default_rng(seed)
    geo = geometry(config)
    rhino, poacher = spawn(config, rng, n)
    state = initial_state(config, geo, rhino, poacher, np.array([r == "responder" for r in roles]))
    members = len(roles)
    moved = rng.random(n) < 0.8
    team = rng.uniform(0.0, config.map_size, size=(n, members, 2))
    snap = rng.random((n, members)) < 0.4
    half = config.map_size / (6 * config.cells_per_region)
    team[snap] = np.round(team[snap] / half) * half
    at_centre = rng.random((n, members)) < 0.1
    team[at_centre] = geo.region_centres[rng.integers(0, 9, size=int(at_centre.sum()))]
    state.team[moved] = team[moved]
    density = rng.random((n, 1))
    state.covered |= moved[:, None] & (rng.random(state.covered.shape) < density)
    full = rng.random((n, 9)) < 0.2  # whole regions searched
    state.covered[:, geo.region_cells.ravel()] |= np.repeat(full, geo.region_cells.shape[1], 1)
    state.detected |= moved[:, None] & (rng.random((n, 2)) < 0.3)
    state.seen_by |= state.detected[:, None, :] & (rng.random((n, members, 2)) < 0.5)
    state.actions = rng.integers(0, N_ACTIONS, size=(n, members))
    state.tick = rng.integers(0, 50, size=n) * moved
    state.outcome[rng.random(n) < 0.05] = 1
    # runs of identical rows, as a rollout's samples of one joint action
    copies = np.repeat(np.arange(n), rng.integers(1, 6, size=n))[:n]
    state = state.take(copies)
    state.rhino = rng.uniform(0.0, config.map_size, size=(n, 2))
    state.poacher = rng.uniform(0.0, config.map_size, size=(n, 2))
    return state


@pytest.mark.parametrize("config", CONFIGS)
@pytest.mark.parametrize("roles", TEAMS)
@pytest.mark.slow
def test_tick_equals_the_frozen_peer_on_random_batches(peer, config, roles):
    check_ticks(peer, config, roles, 700)


@pytest.mark.parametrize("size", [1, 2, 33])
@pytest.mark.slow
def test_tick_equals_the_frozen_peer_on_small_batches(peer, size):
    """Small batches (PoacherEnv's is one episode) skip the search for alike episodes."""
    for config in CONFIGS[:2]:
        for roles in TEAMS:
            check_ticks(peer, config, roles, size)


def check_ticks(peer, config: PoacherConfig, roles: tuple[str, ...], size: int) -> None:
    """Random batches through tick, decisions and run_until_decision, new against old."""
    geo = geometry(config)
    rng = np.random.default_rng(7)
    new = random_batch(config, roles, size, seed=len(roles) * 100 + config.cells_per_region)
    old = new.copy()
    assert np.array_equal(region_done(new, geo), peer.old_region_done(old, geo))
    for step in range(40):
        active = rng.random(new.size) < 0.9 if step % 3 == 0 else None
        due = tick(new, config, geo, active)
        assert np.array_equal(due, peer.old_tick(old, config, geo, active))
        assert_same(new, old)
        if due.any():  # new decisions, as a planner would take them (both the same)
            at = np.flatnonzero(due)
            sub_new, sub_old = new.take(at), old.take(at)
            assert np.array_equal(legal_mask(sub_new, geo), legal_mask(sub_old, geo))
            new.covered[at], old.covered[at] = sub_new.covered, sub_old.covered
            codes = rng.integers(0, N_ACTIONS, size=(at.size, len(roles)))
            new.actions[at], old.actions[at] = codes, codes
    # and to the next decision in one go, with part of the batch held back
    active = rng.random(new.size) < 0.7
    due = run_until_decision(new, config, geo, active)
    assert np.array_equal(due, peer.old_run_until_decision(old, config, geo, active))
    assert_same(new, old)


@pytest.mark.parametrize("config", CONFIGS[:3])
def test_initial_state_and_perceive_equal_the_frozen_peer(peer, config, monkeypatch):
    geo = geometry(config)
    rng = np.random.default_rng(3)
    rhino, poacher = spawn(config, rng, 300)
    responders = np.array([True, False, True])
    new = initial_state(config, geo, rhino, poacher, responders)
    with monkeypatch.context() as patch:
        patch.setattr(dynamics, "perceive", peer.old_perceive)
        patch.setattr(dynamics, "_reached", peer._old_reached)
        old = initial_state(config, geo, rhino, poacher, responders)
    assert_same(new, old)
    new = random_batch(config, ("responder", "drone", "drone"), 500, seed=11)
    old = new.copy()
    assert np.array_equal(dynamics.perceive(new, config, geo), peer.old_perceive(old, config, geo))
    assert_same(new, old)


def _decisions(roles: tuple[str, ...], seed: int, count: int):
    """Observations and legal actions of the heuristic's episode, `count` decisions at most."""
    env = PoacherEnv(team=roles)
    observations, infos = env.reset(seed=seed)
    planner = HeuristicPlanner()
    while env.agents and count:
        legal = {a: infos[a]["legal_actions"] for a in env.agents}
        obs = observations[env.agents[0]]
        yield obs, legal
        observations, _, _, _, infos = env.step(planner.act(obs, legal))
        count -= 1


@pytest.mark.parametrize(
    ("roles", "seed"),
    [(TEAMS[0], 200000), (TEAMS[0], 5), (TEAMS[1], 200001), (TEAMS[2], 17)],
)
@pytest.mark.slow
def test_rollouts_equal_the_frozen_peer(peer, roles, seed):
    """pair_outcomes (the rollout planner's and the reference values' loop) on belief samples,
    at the first decisions of real episodes; joint actions drawn from the legal ones."""
    rng = np.random.default_rng(seed)
    responders = responder_mask(team_names(roles))
    for obs, legal in _decisions(roles, seed, 3):
        labels = legal[next(iter(legal))]
        codes = [rollout.ACTION_LABELS.index(label) for label in labels]
        pairs = rng.choice(codes, size=(12, len(roles)))
        rhino, poacher = rollout.belief_samples(obs, rng, 40)
        for smart in (True, False):
            new = rollout.pair_outcomes(obs, pairs, rhino, poacher, smart, responders=responders)
            old = peer.old_pair_outcomes(obs, pairs, rhino, poacher, smart, responders=responders)
            assert np.array_equal(new, old)


def test_the_benchmark_peer_swaps_back(peer):
    """The benchmark's context manager restores today's functions."""
    before = (rollout.pair_outcomes, dynamics.region_done)
    with peer.peer():
        assert rollout.pair_outcomes is peer.old_pair_outcomes
    assert (rollout.pair_outcomes, dynamics.region_done) == before
