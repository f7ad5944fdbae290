"""Stop-the-Poacher environment, perception text and the task-specific planners."""

from __future__ import annotations

import numpy as np
import pytest

from gamellm.errors import InputError
from gamellm.harness import play_episode
from gamellm.harness.records import EpisodeJob
from gamellm.planners import DesignOptions, RandomPlanner
from gamellm.tasks.poacher.batch import run_episodes
from gamellm.tasks.poacher.belief import sample_hidden
from gamellm.tasks.poacher.config import ACTION_LABELS, GO_POACHER, GO_RHINO, REGIONS, PoacherConfig
from gamellm.tasks.poacher.dynamics import BatchState, Geometry, legal_mask
from gamellm.tasks.poacher.env import PoacherEnv
from gamellm.tasks.poacher.heuristic import HeuristicPlanner, heuristic_actions
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.perception import describe
from gamellm.tasks.poacher.rollout import RolloutPlanner
from gamellm.tasks.poacher.task import TASK

CFG = PoacherConfig()
GEO = Geometry.of(CFG)
CENTRE = CFG.map_size / 2


def reset(env: PoacherEnv, seed: int, **where):
    """The team's first observation (the animals placed by hand when given)."""
    observations, _ = env.reset(seed=seed, options=where or None)
    return observations["Responder"] if observations else env.observe()


def step(env: PoacherEnv, joint: dict):
    """The team's observation after one joint action."""
    observations, _, _, _, _ = env.step(joint)
    return observations["Responder"]


def play(env: PoacherEnv, planner, seed: int, **where) -> list:
    obs = reset(env, seed, **where)
    planner.reset(seed)
    steps = []
    while env.agents:
        joint = planner.act(obs, env.legal_actions())
        steps.append((obs.tick, joint["Responder"], joint["Drone"]))
        obs = step(env, joint)
    return steps


# ----------------------------------------------------------------------------- determinism


@pytest.mark.parametrize("planner_cls", [RandomPlanner, HeuristicPlanner])
def test_same_seed_same_episode(planner_cls):
    a = play(PoacherEnv(), planner_cls(), 7)
    env = PoacherEnv()
    b = play(env, planner_cls(), 7)
    assert a == b and a
    outcome_b = env.outcome
    env2 = PoacherEnv()
    play(env2, planner_cls(), 7)
    assert env2.outcome == outcome_b


def test_different_seeds_spawn_differently():
    env = PoacherEnv()
    env.reset(seed=1)
    first = env.state().rhino.copy()
    env.reset(seed=2)
    assert not np.allclose(first, env.state().rhino)


def test_episode_record_is_deterministic():
    job = EpisodeJob("random", 0, 11)
    a = play_episode(TASK, PoacherOptions(), DesignOptions(), job)
    b = play_episode(TASK, PoacherOptions(), DesignOptions(), job)
    assert without_timing(a) == without_timing(b)
    assert a.seed == 11 and a.decisions == len(a["actions"])


# ----------------------------------------------------------------------------- outcomes


def test_poached_when_poacher_starts_next_to_rhino_far_away():
    env = PoacherEnv()
    play(env, HeuristicPlanner(), 0, rhino=(10.0, 10.0), poacher=(10.0, 25.0))
    assert env.outcome == "poached"
    assert env.tick_count == int(np.ceil((15.0 - CFG.capture_radius) / CFG.poacher_speed))


def test_intercepted_when_poacher_is_seen_near_the_responder():
    env = PoacherEnv()
    obs = reset(env, 0, rhino=(5.0, 5.0), poacher=(CENTRE + 40.0, CENTRE))
    assert obs.poacher is not None and obs.rhino is None
    assert "go to Poacher" in env.legal_actions()["Responder"]
    assert "go to Rhino" not in env.legal_actions()["Responder"]
    step(env, {"Responder": "go to Poacher", "Drone": "explore N"})
    assert env.outcome == "intercepted"
    # closing speed is team + poacher speed (the Poacher walks towards the SW corner, i.e. us)
    closing = CFG.team_speed + CFG.poacher_speed * np.cos(np.arctan2(CENTRE - 5, CENTRE + 35))
    assert env.tick_count <= int(np.ceil((40.0 - CFG.capture_radius) / closing)) + 1


def test_secured_when_responder_reaches_the_rhino_first():
    env = PoacherEnv()
    reset(env, 0, rhino=(CENTRE, CENTRE + 50.0), poacher=(295.0, 5.0))
    obs = step(env, {"Responder": "go to Rhino", "Drone": "go to Rhino"})
    assert env.outcome == "secured", describe(obs)
    assert env.tick_count == int(np.ceil((50.0 - CFG.capture_radius) / CFG.team_speed))


def test_drone_cannot_secure_or_intercept():
    env = PoacherEnv()
    reset(env, 0, rhino=(CENTRE, CENTRE + 50.0), poacher=(CENTRE, 5.0))
    # The Drone sits on the Rhino; the Responder walks away: the Poacher still gets there.
    step(env, {"Responder": "explore NW", "Drone": "go to Rhino"})
    while env.agents:
        step(env, {"Responder": "explore NW", "Drone": "go to Rhino"})
    assert env.outcome == "poached"


def test_illegal_action_is_rejected():
    env = PoacherEnv()
    reset(env, 3, rhino=(5.0, 5.0), poacher=(295.0, 295.0))
    with pytest.raises(ValueError, match="not legal"):
        step(env, {"Responder": "go to Rhino", "Drone": "explore N"})
    with pytest.raises(ValueError, match="not legal"):
        step(env, {"Responder": "fly away", "Drone": "explore N"})


def test_decision_comes_when_explored_region_is_completely_searched():
    env = PoacherEnv()
    reset(env, 0, rhino=(5.0, 295.0), poacher=(5.0, 150.0))
    obs = step(env, {"Responder": "explore SE", "Drone": "explore SE"})
    assert "SE" in obs.searched and not env.done
    assert obs.rhino is None and obs.poacher is None


def test_bad_config_is_an_input_error():
    with pytest.raises(InputError, match="poacher_speed"):
        PoacherConfig(team_speed=2.0, poacher_speed=3.0)
    with pytest.raises(InputError, match="capture_radius"):
        PoacherConfig(capture_radius=1.0)


# ----------------------------------------------------------------------------- perception


def test_perception_text_reports_knowledge_not_hidden_positions():
    env = PoacherEnv()
    obs = reset(env, 0, rhino=(12.0, 13.0), poacher=(CENTRE + 30.0, CENTRE + 20.0))
    text = describe(obs)
    assert "Rhino: not perceived yet." in text
    assert "(12, 13)" not in text
    assert f"({CENTRE + 30:.0f}, {CENTRE + 20:.0f}) m in region C" in text
    assert "Responder: at (150, 150) m in region C" in text
    obs = step(env, {"Responder": "explore N", "Drone": "explore S"})
    assert "tick 0: Responder explore N, Drone explore S" in describe(obs)


# ----------------------------------------------------------------------------- heuristic


def _state(searched: list[str], rhino=None, poacher=None, responder=(CENTRE, CENTRE)):
    covered = np.zeros((1, GEO.centres.shape[0]), dtype=bool)
    for name in searched:
        covered[0, GEO.region_cells[REGIONS.index(name)]] = True
    far = (1e6, 1e6)
    return BatchState(
        team=np.array([[responder, (CENTRE, CENTRE)]], dtype=float),
        rhino=np.array([rhino or far], dtype=float),
        poacher=np.array([poacher or far], dtype=float),
        covered=covered,
        detected=np.array([[rhino is not None, poacher is not None]]),
        seen_by=np.array([[[rhino is not None, poacher is not None]] * 2]),
        outcome=np.zeros(1, dtype=np.int8),
        tick=np.zeros(1, dtype=np.int64),
        actions=np.zeros((1, 2), dtype=np.int64),
        responder=np.array([[True, False]]),
    )


def _heuristic(state):
    codes = heuristic_actions(state, legal_mask(state, GEO), GEO)[0]
    return ACTION_LABELS[codes[0]], ACTION_LABELS[codes[1]]


def test_heuristic_exploration_order():
    responder_seen, drone_seen = [], []
    searched: list[str] = []
    for _ in range(4):
        r, d = _heuristic(_state(searched))
        responder_seen.append(r.split()[1])
        drone_seen.append(d.split()[1])
        searched += [r.split()[1], d.split()[1]]
    assert responder_seen == ["S", "SW", "W", "NW"]
    assert drone_seen == ["N", "NE", "E", "SE"]
    # a region the other agent happened to finish is skipped
    assert _heuristic(_state(["S"]))[0] == "explore SW"


def test_heuristic_goes_to_what_was_seen_then_to_the_closest():
    assert _heuristic(_state([], rhino=(10.0, 10.0))) == ("go to Rhino", "go to Rhino")
    assert _heuristic(_state([], poacher=(10.0, 10.0))) == ("go to Poacher", "go to Poacher")
    near_rhino = _state([], rhino=(CENTRE + 10, CENTRE), poacher=(10.0, 10.0))
    assert _heuristic(near_rhino) == ("go to Rhino", "go to Rhino")
    near_poacher = _state([], rhino=(10.0, 10.0), poacher=(CENTRE + 10, CENTRE))
    assert _heuristic(near_poacher) == ("go to Poacher", "go to Poacher")
    assert ACTION_LABELS[GO_RHINO] == "go to Rhino" and ACTION_LABELS[GO_POACHER] == "go to Poacher"


def test_heuristic_planner_matches_batch_function_in_an_episode():
    env = PoacherEnv()
    steps = play(env, HeuristicPlanner(), 5, rhino=(5.0, 295.0), poacher=(295.0, 150.0))
    assert steps[0][1:] == ("explore S", "explore N")
    assert steps[-1][1:] == ("go to Poacher", "go to Poacher")


# ----------------------------------------------------------------------------- rollout


def test_hidden_samples_are_consistent_with_what_was_perceived():
    env = PoacherEnv()
    obs = reset(env, 4, rhino=(20.0, 280.0), poacher=(40.0, 200.0))
    obs = step(env, {"Responder": "explore SE", "Drone": "explore E"})
    assert obs.rhino is None and obs.poacher is None
    rng = np.random.default_rng(0)
    rhino, poacher = sample_hidden(obs, rng, 64)
    assert rhino.shape[0] > 0
    track = obs.team_track.reshape(-1, 2)
    for point in rhino:  # the Rhino stands still: it was never near any team position
        assert np.min(np.linalg.norm(track - point, axis=1)) > CFG.perception_radius
    for point in poacher:  # the Poacher is not within reach of the team now
        assert np.min(np.linalg.norm(obs.team - point, axis=1)) > CFG.perception_radius
    assert not np.allclose(rhino[0], rhino[1])  # genuinely sampled


def outcome_from_positions(env: PoacherEnv) -> str:
    """The outcome the rules give for the final positions (paper §4.2.1): the Responder on the
    Poacher intercepts, else on the Rhino secures, else the Poacher on the Rhino poaches; an
    episode that reached max_ticks counts as poached."""
    where = env.state()
    cap = env.config.capture_radius
    responder = where.team[0]
    if np.linalg.norm(responder - where.poacher) <= cap:
        return "intercepted"
    if np.linalg.norm(responder - where.rhino) <= cap:
        return "secured"
    if np.linalg.norm(where.poacher - where.rhino) <= cap or env.tick_count >= CFG.max_ticks:
        return "poached"
    return "running"


@pytest.mark.slow
def test_rollout_planner_plays_a_legal_episode():
    env = PoacherEnv()
    planner = RolloutPlanner(samples=4)
    steps = play(env, planner, 9)  # env.step raises on an illegal action
    assert steps and not env.agents
    # the outcome is the one the final positions give, reached after the last decision
    assert env.outcome == outcome_from_positions(env) != "running"
    assert env.tick_count > steps[-1][0]
    assert [tick for tick, *_ in steps] == sorted({tick for tick, *_ in steps})
    assert len(planner.decision_seconds) == len(steps) == len(env.history)
    # the harness's record of the same episode (same planner, samples and seed) agrees
    record = play_episode(
        TASK, PoacherOptions(rollout_samples=4), DesignOptions(), EpisodeJob("game-rollout", 0, 9)
    )
    assert record.outcome == env.outcome and record.decisions == len(steps)
    assert record["ticks"] == env.tick_count
    assert record["actions"] == [list(step) for step in steps]


# ----------------------------------------------------------------------------- batched runner


def without_timing(record) -> dict:
    data = record.to_json()
    for key in ("decision_s", "elapsed_s"):
        data.pop(key)
    return data


@pytest.mark.parametrize("planner", ["random", "heuristic"])
@pytest.mark.slow
def test_batched_episodes_equal_one_at_a_time(planner):
    options = PoacherOptions()
    jobs = [EpisodeJob(planner, i, 500 + i) for i in range(60)]
    batched = run_episodes(options, jobs)
    single = [play_episode(TASK, options, DesignOptions(), job) for job in jobs]
    assert [without_timing(a) for a in batched] == [without_timing(b) for b in single]


def test_batched_episodes_respect_max_decisions():
    options = PoacherOptions()
    jobs = [EpisodeJob("heuristic", i, i) for i in range(10)]
    batched = run_episodes(options, jobs, max_decisions=1)
    single = [play_episode(TASK, options, DesignOptions(), job, max_decisions=1) for job in jobs]
    assert [without_timing(a) for a in batched] == [without_timing(b) for b in single]
    assert any(r.outcome == "capped" for r in batched)
