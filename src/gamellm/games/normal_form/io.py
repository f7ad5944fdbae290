"""Game files: JSON/YAML and Gambit `.nfg`, read into plain parts (labels and payoff arrays).

The readers return `GameParts`, never a game object, so that `NormalFormGame` depends on the
formats and not the other way round; `NormalFormGame.from_file` / `from_dict` build the game.
The format follows the file's extension: `.yaml`/`.yml` YAML, `.nfg` Gambit, anything else JSON.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, TypeVar

import numpy as np
from numpy.typing import NDArray
from pydantic import (
    BeforeValidator,
    ConfigDict,
    Field,
    WithJsonSchema,
    field_validator,
    model_validator,
)
from typing_extensions import TypeAliasType

from gamellm.errors import InputError
from gamellm.games.normal_form.nfg import parse_nfg
from gamellm.games.normal_form.parts import GameParts
from gamellm.games.normal_form.validation import first_bad_index, float_array
from gamellm.readers import load_json, load_yaml, positions_of
from gamellm.typed import Name, Number, Positions, Problem, Strict, Text, parse, register_format

__all__ = [
    "MIN_PLAYERS",
    "REQUIRED_FIELDS",
    "GameFile",
    "GameParts",
    "game_dict",
    "parse_game_text",
    "parts_from_dict",
    "read_game_file",
]

#: The fields every JSON/YAML game file must have, and the fewest players a game has.
REQUIRED_FIELDS: tuple[str, ...] = ("players", "actions", "payoffs")
MIN_PLAYERS = 2


def _label_text(label: Any) -> Any:
    """A number label as its text, a string label without its outer blanks."""
    if isinstance(label, int | float) and not isinstance(label, bool):
        return str(label)
    return label.strip() if isinstance(label, str) else label


Label = Annotated[
    Name,
    BeforeValidator(_label_text),
    WithJsonSchema(
        {
            "title": "label",
            "description": "A player or action name: a string with a non-blank character, or a "
            "number (read as its text). Labels of one list are unique.",
            "anyOf": [{"type": "string", "pattern": r"\S"}, {"type": "number"}],
        }
    ),
]
ActionList = Annotated[list[Label], Field(min_length=1, json_schema_extra={"uniqueItems": True})]
if TYPE_CHECKING:
    PayoffArray = Any
else:
    PayoffArray = TypeAliasType(
        "PayoffArray",
        Annotated[
            Number | list["PayoffArray"],
            Field(
                title="payoff array",
                description="One player's payoffs: a number per joint action, nested one list "
                "level per player (rows are the first player's actions). Its shape must be the "
                "players' action counts and every entry finite.",
            ),
        ],
    )

T = TypeVar("T")
EachPlayer = (
    Annotated[list[T], Field(min_length=MIN_PLAYERS)]
    | Annotated[dict[str, T], Field(json_schema_extra={"minProperties": MIN_PLAYERS})]
)
"""One value per player: a list in player order, or a mapping keyed by player."""


def _in_order(value: Any, players: tuple[str, ...], what: str) -> list[Any]:
    """`value` (a list in player order, or a mapping keyed by player) as a list in order."""
    if isinstance(value, dict):
        unknown = [p for p in value if p not in players]
        if unknown:
            raise Problem((unknown[0],), f"unknown player (players: {', '.join(players)})")
        missing = [p for p in players if p not in value]
        if missing:
            raise Problem((), f"no {what} for player {missing[0]!r}")
        return [value[p] for p in players]
    if len(value) != len(players):
        raise Problem((), f"expected one {what} per player ({len(players)}), got {len(value)}")
    return list(value)


def _unique(labels: list[str], path: tuple[str | int, ...]) -> None:
    for k, label in enumerate(labels):
        if label in labels[:k]:
            raise Problem((*path, k), f"duplicate label {label!r}")


class GameFile(Strict):
    """A finite game in strategic form as JSON (.json or any other extension) or YAML (.yaml,
    .yml): players, their actions and one payoff array per player. Gambit's .nfg files are read
    too; they are Gambit's own text format, not JSON, and have no schema here."""

    model_config = ConfigDict(title="Normal-form game file")

    name: Text | None = None
    """The game's name (default: the file's name without its extension)."""
    comment: Text | None = None
    """Free text kept with the game (Gambit's comment when written as .nfg)."""
    players: Annotated[
        list[Label], Field(min_length=MIN_PLAYERS, json_schema_extra={"uniqueItems": True})
    ]
    """The players' names, in order; at least two."""
    actions: EachPlayer[ActionList]
    """Each player's actions: a list of action lists in player order, or an object keyed by
    player name (every player once)."""
    payoffs: EachPlayer[PayoffArray]
    """Each player's payoff array: a list in player order, or an object keyed by player name
    (every player once)."""

    @field_validator("payoffs", mode="before")
    @classmethod
    def _numbers(cls, value: Any) -> Any:
        """Each array rectangular and of numbers, said once per array (not per union branch)."""
        items = value.items() if isinstance(value, dict) else enumerate(value or ())
        if isinstance(value, dict | list):
            for key, array in items:
                try:
                    arr = float_array("", array)
                except InputError as exc:
                    raise Problem((key,), str(exc).removeprefix(": ")) from None
                if not np.all(np.isfinite(arr)):
                    idx = first_bad_index(arr)
                    raise Problem((key, *idx), f"not a finite number ({arr[idx]})")
        return value

    @model_validator(mode="after")
    def _shapes(self) -> GameFile:
        players = tuple(self.players)
        _unique(list(players), ("players",))
        try:
            actions = _in_order(self.actions, players, "action list")
        except Problem as exc:
            raise Problem(("actions", *exc.path), exc.text) from None
        for i, acts in enumerate(actions):
            key: str | int = players[i] if isinstance(self.actions, dict) else i
            _unique(acts, ("actions", key))
        try:
            arrays = _in_order(self.payoffs, players, "payoff array")
        except Problem as exc:
            raise Problem(("payoffs", *exc.path), exc.text) from None
        shape = tuple(len(a) for a in actions)
        for i, value in enumerate(arrays):
            key = players[i] if isinstance(self.payoffs, dict) else i
            arr = np.asarray(value, dtype=float)
            if arr.shape != shape:
                raise Problem(
                    ("payoffs", key), f"expected shape {shape} from actions, got {arr.shape}"
                )
        return self

    def parts(self) -> GameParts:
        """The game's labels and payoff array (n, A1, ..., An)."""
        players = tuple(self.players)
        actions = tuple(tuple(a) for a in _in_order(self.actions, players, "action list"))
        arrays = _in_order(self.payoffs, players, "payoff array")
        payoffs = np.stack([np.asarray(a, dtype=float) for a in arrays])
        return GameParts(players, actions, payoffs, self.name or "", comment=self.comment or "")


register_format("game", GameFile, "a game file", "a normal-form game file (.json, .yaml)")


def parts_from_dict(
    data: Any, where: str = "game", *, positions: Positions | None = None
) -> GameParts:
    """Validate the game-file structure (players, actions, payoffs by player or in order);
    `where` names the source in an error, `positions` adds the line and column."""
    try:
        return parse(GameFile, data, where, positions=positions, kind="a game file").parts()
    except InputError:
        # the driving formats register when their package is imported, which a game alone
        # does not need: import them on this error path only, so that a scenario given here
        # is named as one
        import gamellm.games.trajectory.loading  # noqa: F401

        return parse(GameFile, data, where, positions=positions, kind="a game file").parts()


def parse_game_text(text: str, source: str, suffix: str = ".json") -> GameParts:
    """Parse the text of a game file; `suffix` picks the format (.yaml/.yml, .nfg, else JSON)."""
    if suffix.lower() == ".nfg":
        return parse_nfg(text, source)
    if suffix.lower() in (".yaml", ".yml"):
        data = load_yaml(text, f"game file {source!r}")
    else:
        data = load_json(text, f"game file {source!r}")
    return parts_from_dict(data, Path(source).name, positions=positions_of(text))


def read_game_file(path: str | Path) -> GameParts:
    """Read a game file (format by extension); a file without a name or title gets its stem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"game file {str(path)!r}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise InputError(f"game file {str(path)!r}: not UTF-8 text") from None
    parts = parse_game_text(text, str(path), path.suffix)
    return parts if parts.name else parts._replace(name=path.stem)


def game_dict(
    players: Sequence[str],
    actions: Sequence[Sequence[str]],
    payoffs: NDArray[np.float64],
    name: str = "",
    comment: str = "",
) -> dict[str, Any]:
    """The game-file structure (payoffs keyed by player), ready for `json.dump`."""
    out: dict[str, Any] = {}
    if name:
        out["name"] = name
    if comment:
        out["comment"] = comment
    out["players"] = list(players)
    out["actions"] = [list(a) for a in actions]
    out["payoffs"] = {p: payoffs[i].tolist() for i, p in enumerate(players)}
    return out
