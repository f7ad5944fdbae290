"""Transport's reference values (decision banks, the probe, game-noisy): the stored observation
round-trips, and every joint action is scored on belief samples by game-rollout's rollout."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gamellm.harness.bank import build_bank
from gamellm.harness.codec import from_data, to_data
from gamellm.harness.episode import build_planner
from gamellm.planners import DesignOptions
from gamellm.tasks.transport.env import TransportEnv
from gamellm.tasks.transport.houses import generate_layout
from gamellm.tasks.transport.observation import TransportObservation, known_world
from gamellm.tasks.transport.rollout import (
    belief_worlds,
    joint_options,
    nothing_unseen,
    omniscient,
    reference_rng,
    rollout_rate,
)
from gamellm.tasks.transport.task import TASK, TransportOptions
from gamellm.tasks.transport.task import test_layouts as layouts

OPTIONS = TransportOptions()


def decisions(planner: str, layout, seed: int):
    """(env, observation, legal actions) at each decision of one episode of `planner` (the env
    stays at a decision until the next one is asked for)."""
    agents = 1 if planner == "single" else 2
    env = TransportEnv(layout, agents)
    chooser = build_planner(TASK, planner, OPTIONS, None, DesignOptions())
    chooser.reset(seed)
    observations, infos = env.reset(seed=seed)
    while env.agents:
        legal = {a: list(infos[a]["legal_actions"]) for a in env.agents}
        obs = observations[env.agents[0]]
        yield env, obs, legal
        observations, _, _, _, infos = env.step(chooser.act(obs, legal))


def first(planner: str, layout, seed: int, where):
    """The first decision of an episode where `where(observation, legal)` holds."""
    found = (d for d in decisions(planner, layout, seed) if where(d[1], d[2]))
    decision = next(found, None)
    assert decision is not None, "no such decision"
    return decision


def legal_labels(obs: TransportObservation) -> dict[str, list[str]]:
    return known_world(obs).legal_actions()


@pytest.mark.parametrize("planner", ["heuristic", "random", "single"])
@pytest.mark.parametrize("house", ["test-3", "test-17", "generated-300001"])
@pytest.mark.slow
def test_a_stored_observation_gives_the_same_prompt_and_options(planner, house):
    kind, number = house.split("-")
    layout = layouts()[int(number)] if kind == "test" else generate_layout(int(number))
    assert TASK.observation_type is TransportObservation
    count = 0
    for _, obs, legal in decisions(planner, layout, 300000):
        stored = json.loads(json.dumps(to_data(obs)))
        back = from_data(TransportObservation, stored)
        assert TASK.prompt(back, legal) == TASK.prompt(obs, legal)
        assert legal_labels(back) == legal_labels(obs)
        assert to_data(back) == stored  # stored once, the same on every later round
        count += 1
    assert count > 10


def first_decision(layout_index: int = 5, seed: int = 300000):
    env, obs, legal = next(decisions("heuristic", layouts()[layout_index], seed))
    return env, obs, legal


def test_every_joint_action_of_the_legal_labels_is_scored_in_order():
    _, obs, legal = first_decision()
    assert not nothing_unseen(obs)
    table = TASK.reference_table(obs, legal, samples=4, seed=(300000, 0))
    assert table.agents == ("Alice", "Bob")
    assert {a: list(o) for a, o in table.options.items()} == legal  # no option pruned
    assert table.value.shape == (len(legal["Alice"]), len(legal["Bob"]))
    assert table.samples == 4
    assert np.all((table.value >= 0) & (table.value <= 1))
    assert np.all(table.stderr >= 0) and table.stderr.max() > 0
    assert table.spread > 0  # some joint actions are better than others


def test_a_busy_agent_has_its_one_option_and_one_agent_a_vector():
    _, obs, legal = first(
        "heuristic", layouts()[2], 300002, lambda _, legal: ["continue"] in legal.values()
    )
    table = TASK.reference_table(obs, legal, samples=3, seed=(1,))
    assert table.value.shape == tuple(len(legal[a]) for a in table.agents)
    assert 1 in table.value.shape
    _, obs, legal = next(decisions("single", layouts()[2], 300002))
    table = TASK.reference_table(obs, legal, samples=3, seed=(1,))
    assert table.agents == ("Alice",) and table.value.shape == (len(legal["Alice"]),)


def test_deterministic_under_its_seed():
    _, obs, legal = first_decision()
    one = TASK.reference_table(obs, legal, samples=4, seed=(7, 3))
    two = TASK.reference_table(obs, legal, samples=4, seed=(7, 3))
    other = TASK.reference_table(obs, legal, samples=4, seed=(7, 4))
    assert np.array_equal(one.value, two.value) and np.array_equal(one.stderr, two.stderr)
    assert not np.array_equal(one.value, other.value)


def test_a_value_is_the_mean_rollout_on_the_same_sampled_houses():
    _, obs, legal = first_decision()
    samples, seed = 5, (300000, 0)
    table = TASK.reference_table(obs, legal, samples, seed)
    worlds = belief_worlds(obs, samples, reference_rng(seed))
    world = known_world(obs)
    _, per_agent = joint_options(world, legal)
    for i, j in [(0, 0), (1, 2), (len(legal["Alice"]) - 1, len(legal["Bob"]) - 1)]:
        joint = [per_agent[0][i], per_agent[1][j]]
        rates = [rollout_rate(w, joint) for w in worlds]
        labels = {"Alice": legal["Alice"][i], "Bob": legal["Bob"][j]}
        assert table.value_of(labels) == pytest.approx(np.mean(rates), abs=1e-12)
        assert table.stderr[i, j] == pytest.approx(np.std(rates, ddof=1) / np.sqrt(samples))


def test_the_known_world_is_exact_when_nothing_that_matters_is_unseen():
    layout = layouts()[4]
    env = TransportEnv(layout, 2, full_information=True)
    observations, infos = env.reset(seed=300004)
    obs = observations["Alice"]
    legal = {a: list(infos[a]["legal_actions"]) for a in env.agents}
    assert nothing_unseen(obs)
    table = TASK.reference_table(obs, legal, samples=16, seed=(0,))
    assert table.samples == 1 and not table.stderr.any()
    # every target seen (no full information): also one exact world
    _, obs, legal = first(
        "heuristic",
        layout,
        300004,
        lambda obs, _: sum(it.target for it in obs.items) == obs.house.n_targets,
    )
    assert not obs.full_information and nothing_unseen(obs)
    table = TASK.reference_table(obs, legal, samples=16, seed=(0,))
    assert table.samples == 1 and not table.stderr.any()
    joint = [known_world(obs).parse(k, legal[a][0]) for k, a in enumerate(table.agents)]
    assert table.value[(0,) * len(table.agents)] == rollout_rate(known_world(obs), joint)


def test_the_full_information_table_plays_the_true_house_with_everything_known():
    env, obs, legal = first("heuristic", layouts()[9], 300009, lambda obs, _: obs.frame > 0)
    assert sum(it.target for it in obs.items) < obs.house.n_targets  # some targets unseen
    before = env.world.clone()
    table = TASK.full_information_table(env, legal, samples=16, seed=(0,))
    assert table.samples == 1 and not table.stderr.any()
    assert {a: list(o) for a, o in table.options.items()} == legal
    assert np.all((table.value >= 0) & (table.value <= 1))
    truth = omniscient(env.state())
    assert all(truth.known) and truth.full_information
    _, per_agent = joint_options(truth, legal)
    for cell in [(0, 0), tuple(n - 1 for n in table.value.shape)]:
        joint = [per_agent[k][i] for k, i in enumerate(cell)]
        assert table.value[cell] == rollout_rate(truth, joint)
    # the episode's world is untouched: the team still knows only what it saw
    assert env.world.known == before.known and env.world.frame == before.frame
    assert env.world.delivered == before.delivered


def test_labels_that_are_not_legal_are_refused():
    _, obs, legal = first_decision()
    with pytest.raises(ValueError, match="not legal"):
        TASK.reference_table(obs, {**legal, "Bob": ["fly to the moon"]}, samples=2, seed=(0,))
    with pytest.raises(ValueError, match="samples"):
        TASK.reference_table(obs, legal, samples=0, seed=(0,))


def test_bank_planners_are_the_tasks_own_and_build():
    assert TASK.has_reference
    assert TASK.default_bank == ("gamellm.tasks.transport", "data/bank.json.gz")
    assert TASK.reference_samples >= 16
    for name in TASK.bank_planners:
        assert build_planner(TASK, name, OPTIONS, None, DesignOptions()).name == name
    # random plays in banks, and in the command by name only (a floor reference row, never in
    # `--planner all`)
    assert "random" in TASK.bank_planners and "random" not in TASK.planners
    assert "random" in TASK.reference_planners()


def test_a_small_bank_is_built_from_generated_houses_and_repeats():
    assert TASK.bank_options().generated is not None
    one = build_bank(TASK, 4, seed=300000, samples=2)
    two = build_bank(TASK, 4, seed=300000, samples=2)
    assert one.content_hash == two.content_hash
    assert [s.planner for s in one.states] and one.states[0].planner == TASK.bank_planners[0]
    layout = generate_layout(one.states[0].seed)
    assert one.states[0].observation["house"]["name"] == layout.name
