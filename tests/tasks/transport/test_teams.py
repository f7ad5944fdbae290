"""Teams of three and four (`--agents N`): starts, names, claims, the rollout's search, the
reference values and a bank."""

from __future__ import annotations

import numpy as np
import pytest

from gamellm.errors import InputError
from gamellm.harness.bank import build_bank
from gamellm.tasks.transport import task as transport_task
from gamellm.tasks.transport.env import TransportEnv
from gamellm.tasks.transport.heuristic import _claims, heuristic_actions
from gamellm.tasks.transport.houses import generate_layout, generate_record
from gamellm.tasks.transport.layouts import AGENT_NAMES, MAX_AGENTS
from gamellm.tasks.transport.observation import known_world
from gamellm.tasks.transport.perception import describe
from gamellm.tasks.transport.rollout import TransportRolloutPlanner, expected_value
from gamellm.tasks.transport.task import TASK, TransportOptions
from gamellm.tasks.transport.world import TransportWorld


def test_names_and_starts_for_every_agent_of_a_generated_house():
    assert AGENT_NAMES == ("Alice", "Bob", "Carol", "Dave") and MAX_AGENTS == 4
    layout = generate_layout(200000)
    assert len(layout.starts) == MAX_AGENTS
    for n in (2, 3, 4):
        env = TransportEnv(layout, n)
        _, infos = env.reset(seed=1)
        assert env.agents == list(AGENT_NAMES[:n]) and set(infos) == set(AGENT_NAMES[:n])
        assert [a.pos for a in env.world.agents] == list(layout.starts[:n])


def test_extra_starts_do_not_move_the_house_or_the_first_two_starts():
    """Carol's and Dave's starts are drawn last: the rest of the record is the two-agent one."""
    for seed in (0, 200000, 300000):
        record = generate_record(seed)
        assert sorted(record["agent_start"]) == ["0", "1", "2", "3"]
        layout = generate_layout(seed)
        assert layout.starts[:2] == tuple(tuple(record["agent_start"][k]) for k in ("0", "1"))


def test_the_test_layouts_give_two_starts_so_a_larger_team_is_refused():
    layout = transport_task.test_layouts()[0]
    assert len(layout.starts) == 2
    with pytest.raises(InputError, match="start positions for 2 agents, not 3"):
        TransportWorld(layout, 3)
    with pytest.raises(InputError, match="agents 3: the TDW-MAT test layouts"):
        TransportOptions(agents=3)
    with pytest.raises(InputError, match="expected at most 4"):
        TransportOptions(agents=5, generated=1)
    assert "agents" not in TransportOptions().fingerprint()
    assert TransportOptions(agents=3, generated=2).fingerprint()["agents"] == 3


def test_the_scene_names_the_whole_team():
    env = TransportEnv(generate_layout(200000), 3)
    obs, _ = env.reset(seed=1)
    assert "Alice, Bob and Carol share one plan" in describe(obs["Alice"])
    env2 = TransportEnv(generate_layout(200000), 2)
    obs2, _ = env2.reset(seed=1)
    assert "Alice and Bob share one plan" in describe(obs2["Alice"])


@pytest.mark.parametrize("n", [3, 4])
def test_the_heuristic_team_never_sends_two_agents_after_one_object(n):
    """The claims: an object one agent goes for is left to it (rooms too, while there are
    unexplored ones to share: the first decision; later, walks to the bed's room may meet)."""
    env = TransportEnv(generate_layout(200001), n)
    obs, _ = env.reset(seed=200001)
    first = heuristic_actions(known_world(obs["Alice"]))
    rooms = [_claims(act)[1] for act in first]
    assert None not in rooms and len(set(rooms)) == n
    steps = 0
    while env.agents and steps < 200:
        world = known_world(obs["Alice"])
        joint = heuristic_actions(world)
        goals = [_claims(a.action) for a in world.agents if a.action is not None]
        goals += [_claims(act) for k, act in enumerate(joint) if world.idle(k)]
        items = [i for i, _ in goals if i is not None]
        assert len(items) == len(set(items))
        names = world.possible_agents
        labels = {name: world.label(act) for name, act in zip(names, joint, strict=True)}
        obs, _, _, _, _ = env.step(labels)
        steps += 1
    assert env.world.delivered > 0


def test_game_rollout_is_exact_for_two_and_ascends_for_a_larger_idle_team():
    """Two agents: every joint action of the 6 x 6 candidates is scored (as before the knob).
    Three idle agents (216 joint actions): coordinate ascent from the heuristic's joint action,
    never below it, scoring far fewer joint actions."""
    for n, search in ((2, "exact"), (3, "coordinate ascent")):
        env = TransportEnv(generate_layout(200002), n)
        obs, _ = env.reset(seed=200002)
        planner = TransportRolloutPlanner(samples=2)
        planner.reset(200002)
        world = known_world(obs["Alice"])
        worlds = planner.worlds(obs["Alice"])
        planner.decisions = 0
        chosen = planner.choose_in(world, worlds)
        table = planner.last_table
        assert table is not None and table["search"] == search
        assert table["value"] >= table["heuristic_value"]
        assert expected_value(worlds, chosen) == pytest.approx(table["value"])
        if n == 2:
            assert table["joint_actions"] == 36
        else:
            assert table["joint_actions"] < 6**3 / 4


def test_reference_values_of_a_team_of_three_cover_every_joint_action():
    options = TransportOptions(agents=3, generated=1)
    env = TASK.make_env(options, 0, 300000, "heuristic")
    obs, infos = env.reset(seed=300000)
    legal = {a: list(infos[a]["legal_actions"][:2]) for a in env.agents}  # 2 x 2 x 2
    table = TASK.reference_table(obs["Alice"], legal, 2, [300000, 0])
    assert table.agents == ("Alice", "Bob", "Carol") and table.value.shape == (2, 2, 2)
    assert np.all((table.value >= 0) & (table.value <= 1))
    full = TASK.full_information_table(env, legal, 2, [300000, 0])
    assert full.value.shape == (2, 2, 2) and np.all(full.stderr == 0)


@pytest.mark.slow
def test_a_bank_of_a_team_of_three_repeats():
    options = TASK.bank_options().replace(agents=3)
    one = build_bank(TASK, 3, seed=300000, samples=2, options=options)
    two = build_bank(TASK, 3, seed=300000, samples=2, options=options)
    assert one.content_hash == two.content_hash
    assert all(list(s.options) == ["Alice", "Bob", "Carol"] for s in one.states)
