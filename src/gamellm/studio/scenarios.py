"""Scenarios for the tuning page: the shipped ones, YAML a person uploads or edits, the drawing.

An uploaded or edited scenario is parsed with safe YAML that also refuses anchors and aliases
(a few bytes of aliases can expand to gigabytes once the document is copied), then validated by
the trajectory package exactly as `gamellm tune FILE.yaml` would, so an error reads as the CLI
words it; `locate` finds the line of the field the error names, for the page to show it there.
`scene_view` is what the page draws: road edges (polylines such as a ramp included), lanes,
obstacles, each car's start, radius and colour, and the parameter table's fields and bounds.
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from gamellm.design.tuning.schema import lane_names, required_fields
from gamellm.design.tuning.session import scenario_expectation
from gamellm.errors import InputError
from gamellm.games.trajectory import PARAM_FIELDS, list_scenarios, load_scenario, param_bounds
from gamellm.games.trajectory.loading import scenario_from_dict
from gamellm.games.trajectory.plot import player_colors
from gamellm.games.trajectory.scenario import Scenario
from gamellm.readers import UniqueKeyLoader, load_yaml, positions_of
from gamellm.studio.files import RunsTree

UPLOAD_NAME = "scenario.yaml"  # an uploaded scenario's copy inside its run folder
MAX_SCENARIO_BYTES = 1024 * 1024
MAX_PLAYERS = 6
_STEP = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


class _NoAliasLoader(UniqueKeyLoader):
    """Safe YAML without anchors and aliases."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise InputError(
                f"scenario: anchors and aliases are not allowed in an uploaded scenario "
                f"(line {event.start_mark.line + 1})"
            )
        event = self.peek_event()
        if getattr(event, "anchor", None):
            raise InputError(
                f"scenario: anchors and aliases are not allowed in an uploaded scenario "
                f"(line {event.start_mark.line + 1})"
            )
        return super().compose_node(parent, index)


def shipped_dir() -> Path:
    return Path(str(resources.files("gamellm.games.trajectory") / "scenarios"))


def shipped() -> list[dict[str, Any]]:
    """The shipped scenarios with their goal and players, tuning scenarios first."""
    out = []
    for name in list_scenarios():
        scenario = load_scenario(name)
        goal = scenario.raw.get("goal")
        out.append(
            {
                "name": name,
                "goal": " ".join(goal.split()) if isinstance(goal, str) else None,
                "players": scenario.players,
                "expect": [c.describe() for c in scenario_expectation(scenario)],
            }
        )
    return sorted(out, key=lambda s: (not s["name"].startswith("tune_"), s["name"]))


def shipped_text(name: str) -> str:
    """The YAML text of a shipped scenario (InputError naming the known ones otherwise)."""
    if name not in list_scenarios():
        known = ", ".join(list_scenarios())
        raise InputError(f"scenario: no shipped scenario {name!r} (shipped: {known})")
    return (shipped_dir() / f"{name}.yaml").read_text(encoding="utf-8")


def parse_text(text: str, source: str = UPLOAD_NAME) -> Scenario:
    """Validate YAML text as a scenario, as `load_scenario` would a file (InputError)."""
    data = load_yaml(text, f"scenario file {Path(source).name}", loader=_NoAliasLoader)
    scenario = scenario_from_dict(data, source=source, positions=positions_of(text))
    if len(scenario.players) > MAX_PLAYERS:
        raise InputError(f"players: at most {MAX_PLAYERS} cars in the studio")
    scenario_expectation(scenario)  # a bad `expect:` block fails now, naming its field
    return scenario


def locate(text: str, field: str | None) -> int | None:
    """The 1-based line of `field` ("players[1].x0", "road.lanes.left") in YAML `text`."""
    if not field:
        return None
    try:
        node = yaml.compose(text, Loader=_NoAliasLoader)
    except (yaml.YAMLError, InputError):
        return None
    line = None
    for key, index in _STEP.findall(field):
        if node is None:
            break
        if key and isinstance(node, yaml.MappingNode):
            match = next((v for k, v in node.value if getattr(k, "value", None) == key), None)
            if match is None:
                break
            key_node = next(k for k, v in node.value if v is match)
            line, node = key_node.start_mark.line + 1, match
        elif index and isinstance(node, yaml.SequenceNode) and int(index) < len(node.value):
            node = node.value[int(index)]
            line = node.start_mark.line + 1
        else:
            break
    return line


def _hex(colour: str) -> str:
    from matplotlib.colors import to_hex

    return str(to_hex(colour))


def scene_view(scenario: Scenario) -> dict[str, Any]:
    """Everything the page draws and edits for this scenario, as plain JSON."""
    road = scenario.road
    edges = {}
    for which in ("lower", "upper"):
        xs, ys = road.edge_profile(which)
        edges[which] = [[float(x), float(y)] for x, y in zip(xs, ys, strict=True)]
    bounds = param_bounds(scenario)
    goal = scenario.raw.get("goal")
    return {
        "name": scenario.name,
        "dt": scenario.dt,
        "horizon": scenario.horizon,
        "lanes": [{"name": n, "y": y} for n, y in road.lanes.items()],
        "walls": list(road.walls),
        "edges": edges,
        "speed_limits": list(road.speed_limits),
        "obstacles": [{"x": o.x, "y": o.y, "radius": o.radius} for o in scenario.obstacles],
        "players": [
            {"name": spec.name, "x0": list(spec.x0), "radius": spec.radius, "color": _hex(c)}
            for spec, c in zip(scenario.player_specs, player_colors(scenario), strict=True)
        ],
        "goal": " ".join(goal.split()) if isinstance(goal, str) else None,
        "expect": [c.describe() for c in scenario_expectation(scenario)],
        "fields": list(PARAM_FIELDS),
        "required": required_fields(),
        "bounds": {k: list(v) for k, v in bounds.items()},
        "lane_names": lane_names(scenario),
    }


def scenario_of_run(tree: RunsTree, run: str, stored: dict[str, Any]) -> Scenario:
    """The scenario a tuning run was started with, read only from places the studio may read:
    the run's own scenario.yaml, a file below the runs folder (both through `tree`, no link
    followed), or a shipped scenario. InputError, naming no server path, otherwise."""
    arguments = stored.get("arguments") or {}
    name = arguments.get("scenario")
    source = stored.get("scenario_source")
    copy = f"{run}/{UPLOAD_NAME}"
    if tree.is_file(copy):
        return parse_text(tree.read_text(copy, MAX_SCENARIO_BYTES), str(tree.path(copy)))
    if isinstance(source, str) and source:
        below = tree.name_below(source)
        if below is not None:
            try:
                text = tree.read_text(below, MAX_SCENARIO_BYTES)
            except OSError:
                raise InputError(
                    f"scenario: cannot read {below} (missing, or a link the studio does not follow)"
                ) from None
            return parse_text(text, str(tree.path(below)))
        file_name = source.replace("\\", "/").rpartition("/")[2]
        shipped_name = isinstance(name, str) and name in list_scenarios()
        if not (shipped_name and file_name == f"{name}.yaml"):
            raise InputError(
                f"scenario: the run's scenario file {file_name} lies outside the runs folder; "
                f"copy it into the run folder as {UPLOAD_NAME} to open the run here"
            )
    if isinstance(name, str) and name in list_scenarios():
        return load_scenario(name)
    raise InputError(f"scenario: cannot find the scenario {name!r} of this run")
