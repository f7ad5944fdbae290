"""Game files: JSON/YAML and Gambit `.nfg`, read into plain parts (labels and payoff arrays).

The readers return `GameParts`, never a game object, so that `NormalFormGame` depends on the
formats and not the other way round; `NormalFormGame.from_file` / `from_dict` build the game.
The format follows the file's extension: `.yaml`/`.yml` YAML, `.nfg` Gambit, anything else JSON.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.errors import InputError
from gamellm.games.normal_form.nfg import parse_nfg
from gamellm.games.normal_form.parts import GameParts
from gamellm.games.normal_form.validation import first_bad_index, float_array, label_list
from gamellm.readers import load_json, load_yaml

__all__ = [
    "MIN_PLAYERS",
    "REQUIRED_FIELDS",
    "GameParts",
    "game_dict",
    "parse_game_text",
    "parts_from_dict",
    "read_game_file",
]

#: The fields every JSON/YAML game file must have, and the fewest players a game has.
REQUIRED_FIELDS: tuple[str, ...] = ("players", "actions", "payoffs")
MIN_PLAYERS = 2


def _action_lists(actions: Any, players: tuple[str, ...]) -> tuple[tuple[str, ...], ...]:
    if isinstance(actions, Mapping):  # {player: [actions]} is accepted as well
        unknown = [p for p in actions if str(p) not in players]
        if unknown:
            raise InputError(f"actions: unknown player {unknown[0]!r}")
        missing = [p for p in players if p not in actions]
        if missing:
            raise InputError(f"actions: no action list for player {missing[0]!r}")
        actions = [actions[p] for p in players]
    if isinstance(actions, str | bytes) or not isinstance(actions, Sequence):
        raise InputError("actions: expected one list of action labels per player")
    if len(actions) != len(players):
        raise InputError(
            f"actions: expected {len(players)} action lists (one per player), got {len(actions)}"
        )
    out = []
    for i, acts in enumerate(actions):
        labels = label_list(f"actions[{i}] ({players[i]})", acts)
        if not labels:
            raise InputError(f"actions[{i}] ({players[i]}): empty action list")
        out.append(labels)
    return tuple(out)


def parts_from_dict(data: Any) -> GameParts:
    """Validate the game-file structure: players, actions, payoffs (by player or in order)."""
    if not isinstance(data, Mapping):
        raise InputError(
            f"game: expected an object with players/actions/payoffs, got {type(data).__name__}"
        )
    for key in REQUIRED_FIELDS:
        if key not in data:
            raise InputError(f"{key}: missing field")
    players = label_list("players", data["players"])
    if len(players) < MIN_PLAYERS:
        raise InputError(
            f"players: a game needs at least {MIN_PLAYERS} players, got {len(players)}"
        )
    actions = _action_lists(data["actions"], players)
    raw = data["payoffs"]
    if isinstance(raw, Mapping):
        unknown = [p for p in raw if str(p) not in players]
        if unknown:
            raise InputError(
                f"payoffs: unknown player {unknown[0]!r} (players: {', '.join(players)})"
            )
        missing = [p for p in players if p not in raw]
        if missing:
            raise InputError(f"payoffs: no payoffs for player {missing[0]!r}")
        per_player = [raw[p] for p in players]
    elif isinstance(raw, Sequence) and not isinstance(raw, str | bytes):
        if len(raw) != len(players):
            raise InputError(
                f"payoffs: expected one array per player ({len(players)}), got {len(raw)}"
            )
        per_player = list(raw)
    else:
        raise InputError("payoffs: expected {player: nested list} or a list in player order")
    shape = tuple(len(a) for a in actions)
    arrays = []
    for p, value in zip(players, per_player, strict=True):
        arr = float_array(f"payoffs.{p}", value)
        if arr.shape != shape:
            raise InputError(f"payoffs.{p}: expected shape {shape} from actions, got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            idx = first_bad_index(arr)
            raise InputError(
                f"payoffs.{p}[{']['.join(map(str, idx))}]: not a finite number ({arr[idx]})"
            )
        arrays.append(arr)
    name = data.get("name", "")
    comment = data.get("comment", "")
    return GameParts(
        players,
        actions,
        np.stack(arrays),
        str(name) if name is not None else "",
        comment=str(comment) if comment is not None else "",
    )


def parse_game_text(text: str, source: str, suffix: str = ".json") -> GameParts:
    """Parse the text of a game file; `suffix` picks the format (.yaml/.yml, .nfg, else JSON)."""
    if suffix.lower() == ".nfg":
        return parse_nfg(text, source)
    if suffix.lower() in (".yaml", ".yml"):
        data = load_yaml(text, f"game file {source!r}")
    else:
        data = load_json(text, f"game file {source!r}")
    return parts_from_dict(data)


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
