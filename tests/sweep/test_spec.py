"""The sweep file: expansion (product, exclusions, collapsed axes, stable ids), validation with
one-line errors naming the key, the JSON Schema, and the dry run."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest
import yaml
from sweep_helpers import worker_env_changes

from cli_run import run_cli
from gamellm.errors import InputError
from gamellm.sweep import SCHEMA, expand, load_sweep, parse_sweep

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sweep_small.yaml"

BASE = {
    "seed": 7,
    "models": {"first": {"spec": "null:first"}, "rand": {"spec": "null:random"}},
    "tasks": {"poacher": {"episodes": 3}, "transport": {"episodes": 2}},
    "grid": {
        "tasks": ["poacher", "transport"],
        "planners": ["random", "single", "heuristic", "game-llm", "direct-llm"],
        "models": ["first", "rand"],
        "scoring": ["greedy", "expected"],
    },
}


def spec_of(**changes):
    data = json.loads(json.dumps(BASE))
    for dotted, value in changes.items():
        node = data
        *head, last = dotted.split(".")
        for key in head:
            node = node.setdefault(key, {})
        if value is None:
            node.pop(last, None)
        else:
            node[last] = value
    return data


def ids(data):
    return [c.id for c in expand(parse_sweep(data)).cells]


def test_lists_expand_to_their_product_and_axes_apply_to_llm_planners_only():
    expansion = expand(parse_sweep(BASE))
    cells = expansion.cells
    # non-LLM planners: one cell per task (model and scoring do not apply); single is
    # transport's only (random is both tasks', a reference row of transport's)
    plain = [c.id for c in cells if c.model is None]
    assert plain == [
        "poacher--random--seed-7",
        "poacher--heuristic--seed-7",
        "transport--random--seed-7",
        "transport--single--seed-7",
        "transport--heuristic--seed-7",
    ]
    assert expansion.not_applicable == 1
    llm = [c for c in cells if c.model is not None]
    assert len(llm) == 2 * 2 * 2 * 2  # tasks x LLM planners x scoring x models
    assert "poacher--game-llm--rand--scoring-expected--seed-7" in {c.id for c in llm}
    cell = next(c for c in llm if c.id == "transport--game-llm--first--scoring-expected--seed-7")
    assert cell.params["design"]["prune"] == 5  # the task's default design underneath
    assert cell.params["spec"] == "null:first" and cell.params["episodes"] == 2
    assert cell.label() == "game-llm (scoring=expected)"


def test_game_axes_multiply_game_llm_cells_only():
    data = spec_of(**{"grid.tasks": ["poacher"], "grid.models": ["first"], "tasks.transport": None})
    data["grid"]["planners"] = ["direct-llm", "game-llm"]
    data["grid"].update(prune=[0, 4], concept=["team", "nash"], scoring=["greedy"])
    cells = ids(data)
    direct = [c for c in cells if "--direct-llm--" in c]
    game = [c for c in cells if "--game-llm--" in c]
    assert direct == ["poacher--direct-llm--first--seed-7"]  # reads neither prune nor concept
    assert len(game) == 4 and "poacher--game-llm--first--concept-nash--prune-4--seed-7" in game


def test_exclusions_remove_matching_cells_only():
    data = spec_of(
        exclude=[
            {"planners": "direct-llm", "scoring": "expected"},
            {"tasks": "transport", "models": ["rand"]},
        ]
    )
    expansion = expand(parse_sweep(data))
    got = {c.id for c in expansion.cells}
    assert not any("direct-llm" in i and "expected" in i for i in got)
    assert not any(i.startswith("transport") and "--rand--" in i for i in got)
    assert "transport--heuristic--seed-7" in got  # uses no model: not matched by models
    # direct-llm x expected x 2 models x 2 tasks, and transport x rand x 2 LLM planners x 2
    # scorings, one combination in both
    assert expansion.excluded == 4 + 4 - 1


def test_ids_are_stable_when_an_axis_gains_a_value():
    before = set(ids(spec_of(**{"grid.scoring": ["greedy"]})))
    after = set(ids(spec_of(**{"grid.scoring": ["greedy", "expected"], "seed": [7, 8]})))
    assert before < after
    assert "poacher--game-llm--first--seed-7" in before  # defaults are not spelled out


def test_a_list_of_seeds_is_an_axis_and_tuning_cells_follow():
    data = spec_of(
        seed=[1, 2],
        tuning={
            "scenarios": ["tune_no_overtake"],
            "tuners": ["baseline"],
            "seeds": [0, 3],
            "rounds": 2,
        },
    )
    got = ids(data)
    assert "poacher--random--seed-1" in got and "poacher--random--seed-2" in got
    assert got[-2:] == [
        "tune--tune_no_overtake--baseline--seed-0",
        "tune--tune_no_overtake--baseline--seed-3",
    ]


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        (
            {"grid.planners": ["random", "heuristic", "gme-llm"]},
            "grid.planners[2]: unknown planner 'gme-llm' (poacher: random, heuristic",
        ),
        ({"grid.tasks": ["poacher", "chess"]}, "grid.tasks[1]: unknown task 'chess'"),
        ({"grid.models": ["first", "gpt"]}, "grid.models[1]: no model 'gpt' under models:"),
        ({"grid.models": None}, "grid.models: needed by the LLM planner(s) game-llm, direct-llm"),
        (
            {"grid.scoring": ["greedy", "best"]},
            "grid.scoring[1]: expected one of greedy, expected",
        ),
        ({"grid.votes": [0]}, "grid.votes[0]: Input should be greater than or equal to 1, got 0"),
        ({"grid.votes": [1, 3]}, "is not a valid design: votes above 1 needs temperature above 0"),
        ({"grid.concept": ["foo"]}, "grid.concept[0]: expected one of nash, pure, team"),
        (
            {"models.first.calls_per_minute": float("nan")},
            "models.first.calls_per_minute: Input should be a finite number, got nan",
        ),
        ({"grid.temperature": [float("inf")]}, "grid.temperature[0]: Input should be a finite"),
        ({"grid.planners": ["random", "random"]}, "grid.planners[1]: 'random' is listed twice"),
        ({"grid.colour": ["red"]}, "unknown key 'colour' in grid; known keys: concept, hints"),
        ({"grid": None}, "the file needs a grid: section, a tuning: section, or both"),
        ({"episodes": "many"}, "episodes: Input should be a valid integer, got 'many'"),
        ({"models.first.spec": "nonsense:x"}, "models.first.spec:"),
        ({"models.first.concurrency": 0}, "models.first.concurrency: Input should be greater"),
        ({"models.first.budget": -1}, "models.first.budget: Input should be greater than or equal"),
        ({"models.first.rate": 5}, "unknown key 'rate' in models.first; known keys: budget"),
        ({"tasks.transport.episodes": 30}, "tasks.transport.episodes: expected 1..24, got 30"),
        (
            {"tasks.poacher.options": {"samples": 0}},
            "tasks.poacher.options.samples: must be at least 1, got 0",
        ),
        (
            {"tasks.poacher.options": {"samples": True}},
            "tasks.poacher.options.samples: expected a value, got True",
        ),
        (
            {"tasks.poacher.options": {"colour": 1}},
            "tasks.poacher.options.colour: poacher has no such option (known: samples, team)",
        ),
        ({"tasks.chess": {"episodes": 1}}, "tasks.chess: not one of grid.tasks"),
        ({"exclude": [{"planners": "oracle"}]}, "exclude[0].planners: 'oracle' is not in grid"),
        ({"exclude": [{"votes": 1}]}, "exclude[0].votes: the grid has no votes axis"),
        (
            {"exclude": [{"planners": "single", "tasks": "poacher"}]},
            "exclude[0]: matches no cell of the grid",
        ),
        (
            {"tuning": {"scenarios": ["highway"], "tuners": ["baseline"]}},
            "tuning.scenarios[0]: scenario 'highway' has no expect: block",
        ),
        ({"tuning": {"scenarios": ["tune_merge"]}}, "tuning.models: needed by the llm tuner"),
        (
            {"tuning": {"scenarios": ["tune_merge"], "tuners": ["baseline"], "rounds": 0}},
            "tuning.rounds: Input should be greater than or equal to 1, got 0",
        ),
        ({"tuning": {"scenarios": ["nowhere"], "tuners": ["baseline"]}}, "tuning.scenarios[0]:"),
    ],
)
def test_bad_files_are_one_line_errors_naming_the_key(changes, message):
    with pytest.raises(InputError) as caught:
        expand(parse_sweep(spec_of(**changes)))
    text = str(caught.value)
    assert message in text, text
    assert "\n" not in text


def test_yaml_problems_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("grid:\n  tasks: [poacher\n")
    with pytest.raises(InputError, match=r"bad.yaml: not valid YAML .* line"):
        load_sweep(bad)
    bad.write_text("- just\n- a list\n")
    with pytest.raises(InputError, match="a sweep file is a mapping"):
        load_sweep(bad)
    with pytest.raises(InputError, match="cannot read the sweep file"):
        load_sweep(tmp_path / "missing.yaml")


def test_the_json_schema_accepts_the_example_and_rejects_what_the_loader_rejects():
    data = yaml.safe_load(EXAMPLE.read_text())
    jsonschema.Draft202012Validator(SCHEMA).validate(data)
    load_sweep(EXAMPLE)
    for bad in (
        spec_of(**{"grid.votes": [0]}),
        spec_of(**{"models.first.x": 1}),
        spec_of(grid=None),
    ):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.Draft202012Validator(SCHEMA).validate(bad)


def test_the_registry_serves_the_schema_the_loader_checks():
    from gamellm.schemas import schema

    published = schema("sweep")
    assert published["properties"] == json.loads(json.dumps(SCHEMA["properties"]))
    assert published["title"] and published["description"]


def test_dry_run_prints_cells_episodes_and_calls_and_writes_nothing(tmp_path, capfd):
    path = tmp_path / "sweep.yaml"
    data = spec_of(
        **{
            "grid.tasks": ["poacher"],
            "grid.scoring": None,
            "grid.planners": ["random", "heuristic", "game-llm", "direct-llm"],
        },
        tuning={
            "scenarios": ["tune_no_overtake"],
            "tuners": ["llm", "baseline"],
            "models": ["first"],
            "rounds": 3,
        },
    )
    data.pop("tasks")
    data["tasks"] = {"poacher": {"episodes": 3}}
    path.write_text(yaml.safe_dump(data))
    done = run_cli(
        ["sweep", str(path), "--dry-run", "--json", "--out", str(tmp_path / "out")],
        capfd,
        env=worker_env_changes(),
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    plan = json.loads(done.stdout)
    assert plan["dry_run"] is True
    header = next(line for line in done.stderr.splitlines() if line.startswith("cell "))
    assert [word.strip() for word in header.split("|")] == [
        "cell",
        "kind",
        "model",
        "episodes",
        "model calls expected",
    ]
    assert [c["id"] for c in plan["cells"]] == [
        "poacher--random--seed-7",
        "poacher--heuristic--seed-7",
        "poacher--game-llm--first--seed-7",
        "poacher--game-llm--rand--seed-7",
        "poacher--direct-llm--first--seed-7",
        "poacher--direct-llm--rand--seed-7",
        "tune--tune_no_overtake--llm--first--seed-0",
        "tune--tune_no_overtake--baseline--seed-0",
    ]
    assert plan["episodes"] == 6 * 3 and plan["tuning_runs"] == 2
    by_id = {c["id"]: c for c in plan["cells"]}
    # one pilot episode with null:first: every LLM decision costs at least one call
    assert by_id["poacher--direct-llm--first--seed-7"]["model_calls"] >= 3
    assert by_id["tune--tune_no_overtake--llm--first--seed-0"]["model_calls"] == 9
    expected_first = sum(c["model_calls"] for c in plan["cells"] if c["model"] == "first")
    assert plan["model_calls"]["first"] == expected_first
    assert plan["skipped"] == {"not_applicable": 0, "excluded": 0}
    assert (
        "poacher--game-llm--rand--seed-7" in done.stderr and "model calls expected" in done.stderr
    )
    assert not (tmp_path / "out").exists()


def test_bad_file_exits_2_with_one_line_and_no_traceback(tmp_path, capfd):
    path = tmp_path / "sweep.yaml"
    path.write_text(
        yaml.safe_dump(spec_of(**{"grid.planners": ["random", "heuristic", "gme-llm"]}))
    )
    for extra in ([], ["--dry-run"]):
        done = run_cli(
            ["sweep", str(path), *extra, "--out", str(tmp_path / "o")],
            capfd,
            env=worker_env_changes(),
        )
        assert done.returncode == 2
        assert done.stderr.strip().splitlines() == [
            "gamellm sweep: error: grid.planners[2]: unknown planner 'gme-llm' (poacher: random,"
            " heuristic, direct-llm, game-llm, game-rollout, oracle, game-noisy; transport: single,"
            " heuristic, direct-llm, game-llm, game-rollout, oracle, random, game-noisy)"
        ]
        assert not (tmp_path / "o").exists()


def test_a_file_wide_episode_count_leaves_a_task_whose_options_fix_its_count_alone(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "seed: 0\nepisodes: 64\ntasks: {transport: {options: {generated: 3}}}\n"
        "grid: {tasks: [transport, poacher], planners: [heuristic]}\n"
    )
    counts = {t: s.episodes for t, s in load_sweep(path).tasks.items()}
    assert counts == {"transport": 3, "poacher": 64}


def test_a_misspelt_key_in_a_file_is_named_with_its_line_and_the_closest_key(tmp_path):
    path = tmp_path / "typo.yaml"
    path.write_text("seed: 7\ngrid:\n  tasks: poacher\n  planners: [random]\n  scorng: [greedy]\n")
    with pytest.raises(InputError) as caught:
        load_sweep(path)
    text = str(caught.value)
    assert text.startswith(f"{path}: unknown key 'scorng' in grid (did you mean 'scoring'?)")
    assert "(line 5, column 3)" in text


def test_an_exclusion_must_name_a_value_and_only_max_decisions_may_be_null():
    with pytest.raises(InputError, match=r"exclude\[0\]: must name at least one axis value"):
        parse_sweep(spec_of(exclude=[{}]))
    with pytest.raises(InputError, match="episodes: expected a value, got null"):
        parse_sweep({**spec_of(), "episodes": None})
    data = spec_of()
    data["grid"]["votes"] = None
    with pytest.raises(InputError, match=r"grid.votes: expected a value, got null"):
        parse_sweep(data)
    spec = parse_sweep({**spec_of(), "max_decisions": None})  # null: no cap
    assert all(t.max_decisions is None for t in spec.tasks.values())


def test_ids_spell_values_as_the_file_wrote_them():
    data = spec_of(**{"grid.tasks": ["poacher"], "grid.scoring": None, "tasks.transport": None})
    data["grid"].update(planners=["game-llm"], models=["first"], votes=2, temperature=[1, 0.5])
    data["grid"]["prune"] = [0, 2]
    assert ids(data) == [
        "poacher--game-llm--first--votes-2--temperature-1--seed-7",
        "poacher--game-llm--first--votes-2--temperature-0.5--seed-7",
        "poacher--game-llm--first--prune-2--votes-2--temperature-1--seed-7",
        "poacher--game-llm--first--prune-2--votes-2--temperature-0.5--seed-7",
    ]
