"""The published scenario and parameter-file schemas (the loaders' models) agree with the
loaders, both ways."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml
from jsonschema import Draft202012Validator

from gamellm.errors import InputError
from gamellm.games.trajectory import (
    PARAM_FIELDS,
    SolverOptions,
    list_scenarios,
    load_scenario,
    scenario_from_dict,
    validate_params,
)
from gamellm.games.trajectory.dynamics import DYNAMICS
from gamellm.typed import schema_of


def scenario_file_schema():
    return schema_of("scenario")


def params_file_schema():
    return schema_of("params")


SCENARIO_DIR = (
    Path(__file__).resolve().parents[3] / "src" / "gamellm" / "games" / "trajectory" / "scenarios"
)
SCENARIO = Draft202012Validator(scenario_file_schema())
PARAMS = Draft202012Validator(params_file_schema())


def highway() -> dict[str, Any]:
    return yaml.safe_load((SCENARIO_DIR / "highway.yaml").read_text(encoding="utf-8"))


def test_the_schemas_are_valid_draft_2020_12_schemas():
    Draft202012Validator.check_schema(scenario_file_schema())
    Draft202012Validator.check_schema(params_file_schema())


def test_the_schemas_are_built_from_the_code():
    props = scenario_file_schema()["properties"]
    assert props["dynamics"]["enum"] == list(DYNAMICS)
    solver = scenario_file_schema()["$defs"]["SolverFile"]["properties"]
    assert {k: v["default"] for k, v in solver.items()} == SolverOptions.scenario_fields()
    player = params_file_schema()["$defs"]["PlayerParamsFile"]
    assert list(player["properties"]) == list(PARAM_FIELDS)


@pytest.mark.parametrize("name", list_scenarios())
def test_every_shipped_scenario_passes_the_schema(name):
    data = yaml.safe_load((SCENARIO_DIR / f"{name}.yaml").read_text(encoding="utf-8"))
    errors = [f"{list(e.path)}: {e.message}" for e in SCENARIO.iter_errors(data)]
    assert not errors
    load_scenario(name)


EXAMPLE_SCENARIOS = sorted(
    (Path(__file__).resolve().parents[3] / "examples" / "scenarios").glob("*.yaml")
)


@pytest.mark.parametrize("path", EXAMPLE_SCENARIOS, ids=lambda p: p.name)
def test_every_example_scenario_passes_the_schema_and_the_loader(path):
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert not list(SCENARIO.iter_errors(data))
    load_scenario(str(path))


def _set(data: dict[str, Any], path: str, value: Any) -> None:
    *parents, last = path.split(".")
    node: Any = data
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if value is KeyError:
        del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


@pytest.mark.parametrize(
    "path, value",
    [
        ("dt", KeyError),
        ("dt", 0),
        ("horizon", 1),
        ("horizon", 401),
        ("horizon", "20"),
        ("name", 5),
        ("dynamics", "bicycle"),
        ("road", KeyError),
        ("road.walls", KeyError),
        ("road.walls", [0.2]),
        ("road.lanes", {}),
        ("road.lanes", {"left": "high"}),
        ("road.lower_edge", [[0.0, -0.2]]),
        ("players", []),
        ("players.0.x0", [0.5, 0.1, 0.0]),
        ("players.0.x0", KeyError),
        ("players.0.name", ""),
        ("players.0.radius", 0),
        ("players.0.color", 3),
        ("players.0.params", {"w_lane": 1e6}),
        ("players.0.params", {"w_lan": 1.0}),
        ("players.0.params", {"w_lane": "heavy"}),
        ("players.0.params", ["w_lane", 1.0]),
        ("obstacles", [{"x": 1.0, "y": 0.0}]),
        ("obstacles", {"x": 1.0, "y": 0.0, "radius": 0.1}),
        ("control_bounds", {"yaw": [-1, 1]}),
        ("control_bounds", {"steer": [-1]}),
        ("solver", {"tolerance": 1e-3}),
        ("solver", {"tol": -1}),
        ("solver", {"max_outer": True}),
        ("solver", "fast"),
    ],
)
def test_structurally_bad_scenarios_fail_both(path, value):
    data = highway()
    _set(data, path, value)
    with pytest.raises(InputError):
        scenario_from_dict(copy.deepcopy(data), source="bad.yaml")
    assert not SCENARIO.is_valid(data), f"the schema accepts {path} = {value!r}"


@pytest.mark.parametrize(
    "path, value",
    [
        ("obstacles", None),
        ("solver", None),
        ("solver", {"tol": 1e-4, "max_inner": 30}),
        ("control_bounds", {"steer": [-1.0, 1.0]}),
        ("players.0.params", None),
        ("players.0.radius", KeyError),
        ("road.speed_limits", KeyError),
        ("road.lower_edge", [[0.0, -0.3], [1.0, -0.2]]),
        ("dynamics", "unicycle"),
    ],
)
def test_accepted_variants_pass_both(path, value):
    data = highway()
    _set(data, path, value)
    scenario_from_dict(copy.deepcopy(data), source="ok.yaml")
    assert SCENARIO.is_valid(data)


def test_parameter_files_pass_or_fail_with_the_loader():
    sc = load_scenario("highway")
    good = [
        {"Green": {"target_lane": "right", "w_lane": 0.05}},
        {"Red": {"target_speed": 0.6}, "Green": None},
        {},
    ]
    for data in good:
        validate_params(data, sc)
        assert PARAMS.is_valid(data), data
    bad = [
        {"Green": {"w_lane": 2e3}},
        {"Green": {"w_lane": 0.0}},
        {"Green": {"speed": 1.0}},
        {"Green": {"target_speed": "fast"}},
        {"Green": {"target_lane": 1}},
        {"Green": [0.9]},
        ["Green"],
    ]
    for data in bad:
        with pytest.raises(InputError):
            validate_params(data, sc)
        assert not PARAMS.is_valid(data), data
