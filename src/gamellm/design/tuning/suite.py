"""Tuning suites: many scenarios with `expect:` blocks and ground truth, generated from a seed.

A suite file (YAML, the `suite` format) lists scenarios drawn from the behaviour templates
(`behaviours`): each entry holds the scenario itself (the `scenario` format, with its goal and
expect block), the ground truth in stage 1's vocabulary ({car: {lane, speed, ahead_of}}) and the
template's own parameters, which meet the expect block. `generate_suite` writes one from a seed
and checks every entry with the real solver (a draw whose own parameters miss is drawn again);
entries with seeds at or above `heldout_from` form the held-out part, the others the tuning part.

gamellm ships one suite, `drive-suite` (`suites/drive-suite.yaml`); `load_suite("drive-suite")`,
`load_suite("drive-suite:heldout")` and `load_suite("PATH[:tuning]")` read it or another file.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import ConfigDict, Field, model_validator

from gamellm.design.tuning.behaviours import TEMPLATES, Template, draw
from gamellm.design.tuning.expectations import check_expectation
from gamellm.design.tuning.scene import motion_of
from gamellm.design.tuning.schema import check_params
from gamellm.design.tuning.session import scenario_expectation
from gamellm.errors import InputError
from gamellm.games.trajectory import TrajectoryGame, solve_game
from gamellm.games.trajectory.loading import ScenarioFile, scenario_from_dict
from gamellm.games.trajectory.params import PlayerParamsFile
from gamellm.games.trajectory.scenario import Scenario
from gamellm.readers import load_yaml, positions_of
from gamellm.typed import Name, Problem, Strict, Text, parse, register_format

SUITE_FORMAT: Literal["gamellm.suite/1"] = "gamellm.suite/1"
SHIPPED = "drive-suite"
PARTS = ("tuning", "heldout")
Part = Literal["tuning", "heldout"]
#: Seeds at or above this are held out (the project's rule: comparisons on seeds >= 200000).
HELDOUT_FROM = 200_000
#: The shipped suite: this many draws of every template in each part.
SHIPPED_COUNTS: dict[str, int] = {"tuning": 2, "heldout": 5}
MAX_DRAWS = 20


class Fact(Strict):
    """What a car's motion is meant to be, in stage 1's words."""

    lane: Text
    """The lane the car aims for and ends in (stage 1's `lane` slot)."""
    speed: Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)]
    """The speed the car aims at, in m/s (stage 1's `speed` slot)."""
    ahead_of: list[Name] = Field(default_factory=list)
    """The cars it ends the drive ahead of (stage 1's `place` slots must put it in front of
    them); the pairs the scenario leaves open are not listed."""


class SuiteEntry(Strict):
    """One scenario of a suite: the scenario, its ground truth and the template's parameters."""

    id: Name
    """The entry's name, unique in the suite (the scenario's name too)."""
    template: Template
    """The behaviour template it was drawn from."""
    seed: Annotated[int, Field(strict=True, ge=0)]
    """The seed it was drawn with."""
    part: Part
    """tuning (seed below the suite's heldout_from) or heldout."""
    scenario: ScenarioFile
    """The driving scenario, with its goal and expect block; its cars carry no parameters."""
    truth: dict[str, Fact]
    """Car -> the intended motion (lane, speed, whom it ends ahead of): what stage 1 should say."""
    params: dict[str, PlayerParamsFile]
    """Car -> the template's own parameters, which meet the expect block."""


class SuiteFile(Strict):
    """A tuning suite (gamellm tune --suite): driving scenarios with expect blocks and ground
    truth, drawn from behaviour templates by seed and split into a tuning and a held-out part."""

    model_config = ConfigDict(title="Tuning suite")

    format: Literal["gamellm.suite/1"]
    """The version of this layout."""
    name: Name
    """The suite's name."""
    seed: Annotated[int, Field(strict=True, ge=0)]
    """The generator's seed."""
    heldout_from: Annotated[int, Field(strict=True, ge=0)]
    """Entries with a seed at or above this form the held-out part."""
    scenarios: Annotated[list[SuiteEntry], Field(min_length=1)]
    """The entries, tuning part first."""

    @model_validator(mode="after")
    def _consistent(self) -> SuiteFile:
        seen: set[str] = set()
        for i, entry in enumerate(self.scenarios):
            if entry.id in seen:
                raise Problem(("scenarios", i, "id"), f"duplicate id {entry.id!r}")
            seen.add(entry.id)
            part = "heldout" if entry.seed >= self.heldout_from else "tuning"
            if entry.part != part:
                raise Problem(
                    ("scenarios", i, "part"),
                    f"seed {entry.seed} makes it {part} (heldout_from {self.heldout_from})",
                )
        return self


register_format("suite", SuiteFile, "a tuning suite", "a tuning suite for gamellm tune (.yaml)")


@dataclass(frozen=True)
class Case:
    """One loaded suite entry: the built scenario, ground truth and template parameters."""

    id: str
    template: str
    seed: int
    part: str
    scenario: Scenario
    truth: dict[str, dict[str, Any]]
    params: dict[str, dict[str, Any]]

    @property
    def goal(self) -> str:
        return " ".join(str(self.scenario.raw.get("goal") or "").split())


@dataclass(frozen=True)
class Suite:
    """A loaded suite (or one part of it)."""

    name: str
    part: str | None
    source: str
    cases: tuple[Case, ...]

    @property
    def label(self) -> str:
        return self.name if self.part is None else f"{self.name}:{self.part}"


def suites_dir() -> Path:
    return Path(str(resources.files("gamellm.design.tuning") / "suites"))


def shipped_suites() -> list[str]:
    return sorted(p.stem for p in suites_dir().glob("*.yaml"))


def _split(spec: str) -> tuple[str, str | None]:
    base, sep, part = spec.rpartition(":")
    if sep and part in PARTS:
        return base, part
    if sep and "/" not in part and "." not in part and base and not Path(spec).exists():
        raise InputError(f"--suite: unknown part {part!r} of {base!r} (parts: {', '.join(PARTS)})")
    return spec, None


def load_suite(spec: str) -> Suite:
    """The suite named by `spec`: a shipped name or a path, optionally `:tuning` / `:heldout`.

    Every problem is one InputError line: an unknown name, a file that is not a suite (an
    unknown key is named with its line), a scenario, truth or parameters that do not fit."""
    base, part = _split(spec)
    path = Path(base)
    if not path.exists():
        shipped = suites_dir() / f"{base}.yaml"
        if path.suffix in {".yaml", ".yml"} or not shipped.exists():
            known = ", ".join(shipped_suites())
            raise InputError(f"--suite: no file or shipped suite {base!r} (shipped: {known})")
        path = shipped
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"--suite: cannot read {path}: {exc.strerror or exc}") from None
    data = load_yaml(text, f"suite file {path.name}")
    try:
        model = parse(SuiteFile, data, path.name, kind="a tuning suite")
    except InputError:  # read the file's positions (slow on a long file) only to say where
        positions = positions_of(text)
        model = parse(SuiteFile, data, path.name, positions=positions, kind="a tuning suite")
    cases = []
    for i, (entry, raw) in enumerate(zip(model.scenarios, data["scenarios"], strict=True)):
        if part is not None and entry.part != part:
            continue
        where = f"{path.name}: scenarios[{i}] ({entry.id})"
        cases.append(_case(entry, raw, where, str(path)))
    if not cases:
        raise InputError(f"--suite: {spec!r} holds no scenario")
    return Suite(model.name, part, str(path), tuple(cases))


def _case(entry: SuiteEntry, raw: dict[str, Any], where: str, source: str) -> Case:
    scenario_raw = dict(raw["scenario"])
    scenario_raw.setdefault("name", entry.id)
    try:
        scenario = scenario_from_dict(scenario_raw, source=f"{source}#{entry.id}")
        scenario_expectation(scenario)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    if not scenario.raw.get("goal") or not scenario.raw.get("expect"):
        raise InputError(f"{where}: the scenario needs a goal and an expect block")
    players = set(scenario.players)
    lanes = set(scenario.road.lanes)
    truth = {car: fact.model_dump() for car, fact in entry.truth.items()}
    for car, fact in truth.items():
        if car not in players:
            raise InputError(f"{where}: truth.{car}: unknown player")
        if fact["lane"] not in lanes:
            raise InputError(f"{where}: truth.{car}.lane: unknown lane {fact['lane']!r}")
        for other in fact["ahead_of"]:
            if other not in players or other == car:
                raise InputError(f"{where}: truth.{car}.ahead_of: {other!r} is not another player")
    if set(truth) != players:
        raise InputError(f"{where}: truth: needs every player ({', '.join(sorted(players))})")
    try:
        end_order(truth, list(scenario.players))
    except ValueError as exc:
        raise InputError(f"{where}: truth: {exc}") from None
    try:
        params = check_params(
            {car: p.model_dump(exclude_unset=True) for car, p in entry.params.items()}, scenario
        )
    except ValueError as exc:
        raise InputError(f"{where}: params: {exc}") from None
    return Case(entry.id, entry.template, entry.seed, entry.part, scenario, truth, params)


def end_order(truth: Mapping[str, Mapping[str, Any]], cars: Sequence[str]) -> list[str]:
    """The cars from the front at the end of the drive, as the truth's `ahead_of` has them:
    every listed pair in order, the rest in `cars`' order (pass them front first). A cycle is
    a ValueError that names its cars."""
    behind: dict[str, set[str]] = {car: set() for car in cars}  # car -> the cars ahead of it
    for car, fact in truth.items():
        for other in fact.get("ahead_of", []):
            behind[other].add(car)
    order: list[str] = []
    left = list(cars)
    while left:
        free = next((car for car in left if not behind[car] - set(order)), None)
        if free is None:
            raise ValueError(f"{', '.join(left)} are each said to end ahead of one another")
        order.append(free)
        left.remove(free)
    return order


# ---------------------------------------------------------------------------------------------
# Checking and generating


def meets(scenario: Scenario, params: dict[str, dict[str, Any]]) -> tuple[bool, str]:
    """Whether `params` meet the scenario's expect block with the real solver, and the
    check's feedback."""
    result = solve_game(TrajectoryGame(scenario), params=params)
    solved = bool(getattr(result, "success", False))
    motion = motion_of(result, scenario) if solved else None
    check = check_expectation(scenario_expectation(scenario), motion, solved, result.message)
    return check.ok, check.feedback()


def _draw_checked(template: str, seed: int, name: str) -> dict[str, Any]:
    """An entry drawn from `template` at `seed`; draws again (seed, attempt) until the
    template's own parameters meet it."""
    for attempt in range(MAX_DRAWS):
        drawn = draw(template, seed if attempt == 0 else seed * MAX_DRAWS + attempt, name)
        scenario = scenario_from_dict(drawn.scenario)
        ok, _ = meets(scenario, check_params(drawn.params, scenario))
        if ok:
            return {"scenario": drawn.scenario, "truth": drawn.truth, "params": drawn.params}
    raise RuntimeError(f"template {template}: no solvable draw at seed {seed}")


def generate_suite(
    seed: int = 0,
    counts: dict[str, int] | None = None,
    templates: Sequence[str] = TEMPLATES,
    name: str = SHIPPED,
) -> dict[str, Any]:
    """A suite mapping (the `suite` format): `counts[part]` draws of every template per part,
    their seeds derived from `seed` (held-out seeds from HELDOUT_FROM)."""
    counts = counts or SHIPPED_COUNTS
    entries = []
    for part in PARTS:
        base = (HELDOUT_FROM if part == "heldout" else 1) + 1000 * seed
        for t_index, template in enumerate(templates):
            for k in range(counts.get(part, 0)):
                entry_seed = base + 100 * t_index + k
                entry_id = f"{template}-{entry_seed}"
                drawn = _draw_checked(template, entry_seed, entry_id)
                entries.append(
                    {"id": entry_id, "template": template, "seed": entry_seed, "part": part} | drawn
                )
    suite = {
        "format": SUITE_FORMAT,
        "name": name,
        "seed": seed,
        "heldout_from": HELDOUT_FROM,
        "scenarios": entries,
    }
    parse(SuiteFile, suite, "generated suite")
    return suite


def suite_yaml(suite: dict[str, Any]) -> str:
    """The suite as YAML text, with a header that says how it was made."""
    header = (
        f"# Tuning suite {suite['name']}: generate_suite(seed={suite['seed']}) of\n"
        "# gamellm.design.tuning.suite wrote it; do not edit it by hand. Regenerate with\n"
        "#   python -m gamellm.design.tuning.suite \\\n"
        "#     > src/gamellm/design/tuning/suites/drive-suite.yaml\n"
    )
    entries = [
        {**e, "truth": {car: _Flow(fact) for car, fact in e["truth"].items()}}
        for e in suite["scenarios"]
    ]
    body = yaml.dump(
        {**suite, "scenarios": entries},
        Dumper=_NoAliases,
        sort_keys=False,
        default_flow_style=None,
        width=100,
    )
    return header + body


class _Flow(dict[str, Any]):
    """A mapping written on one line (a car's ground truth)."""


class _NoAliases(yaml.SafeDumper):
    """Writes a mapping that occurs twice in full (no &anchors): every entry reads alone."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


_NoAliases.add_representer(
    _Flow, lambda dumper, data: dumper.represent_mapping("tag:yaml.org,2002:map", data, True)
)


if __name__ == "__main__":  # pragma: no cover - the generator's command line
    import sys

    sys.stdout.write(suite_yaml(generate_suite(int(sys.argv[1]) if len(sys.argv) > 1 else 0)))


__all__ = [
    "HELDOUT_FROM",
    "SHIPPED",
    "Case",
    "Fact",
    "Suite",
    "SuiteEntry",
    "SuiteFile",
    "generate_suite",
    "load_suite",
    "meets",
    "shipped_suites",
    "suite_yaml",
]
