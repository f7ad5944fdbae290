"""`NormalFormGame`: labelled players and actions, payoffs as an `(n_players, A1, ..., AN)` array.

A game is immutable and validated on construction, so every solver can trust it. It is built from
arrays, from a game file (`io`: JSON, YAML or Gambit `.nfg`), from a table of joint-action rows
(what a language model returns when it scores each joint action), or from nashpy / pygambit
(`interop`). Beside the float payoffs it keeps exact ones (`exact_payoffs`, fractions) for the
exact solvers: as given where the source is exact, else read off the floats as written.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.errors import InputError
from gamellm.games.normal_form import interop
from gamellm.games.normal_form.io import GameParts, game_dict, parts_from_dict, read_game_file
from gamellm.games.normal_form.nfg import nfg_text
from gamellm.games.normal_form.validation import (
    exact_array,
    first_bad_index,
    float_array,
    label_list,
    players_and_actions,
    to_fraction,
)

Profile = Sequence[NDArray[np.float64]]


@dataclass(frozen=True, eq=False)
class NormalFormGame:
    """A finite game in normal form.

    `payoffs[i][a1, ..., aN]` is player i's payoff (higher is better) when player j plays action
    index `aj`. Construct with `NormalFormGame(players, actions, payoffs)` or one of the
    `from_*` class methods; all of them validate and raise `InputError` naming the bad field.
    Payoffs given as `fractions.Fraction` objects are kept exactly (see `exact_payoffs`).
    """

    players: tuple[str, ...]
    actions: tuple[tuple[str, ...], ...]
    payoffs: np.ndarray
    name: str = ""
    comment: str = ""
    payoff_scale: float = 1.0  # max(1, max |payoff|), computed once
    payoff_ranges: np.ndarray | None = None  # per player max - min: tolerances are relative to it

    def __init__(
        self,
        players: Sequence[str],
        actions: Sequence[Sequence[str]],
        payoffs: Any,
        name: str = "",
        *,
        comment: str = "",
    ) -> None:
        players_t, actions_t = players_and_actions(players, actions)
        exact = exact_array("payoffs", payoffs)
        try:
            arr = float_array("payoffs", payoffs if exact is None else exact)
        except OverflowError:
            raise InputError("payoffs: a number is too large for a float") from None
        shape = (len(players_t), *(len(a) for a in actions_t))
        if arr.shape != shape:
            raise InputError(
                f"payoffs: expected shape {shape} from players/actions, got {arr.shape}"
            )
        if not np.all(np.isfinite(arr)):
            idx = first_bad_index(arr)
            raise InputError(
                f"payoffs[{players_t[idx[0]]}][{']['.join(map(str, idx[1:]))}]: "
                f"not a finite number ({arr[idx]})"
            )
        arr = np.ascontiguousarray(arr)
        arr.setflags(write=False)
        if exact is not None:
            exact.setflags(write=False)
        object.__setattr__(self, "players", players_t)
        object.__setattr__(self, "actions", tuple(actions_t))
        object.__setattr__(self, "payoffs", arr)
        object.__setattr__(self, "name", str(name))
        object.__setattr__(self, "comment", str(comment))
        object.__setattr__(self, "_exact", exact)
        scale = max(1.0, float(arr.max()), -float(arr.min()))
        object.__setattr__(self, "payoff_scale", scale)
        flat = arr.reshape(len(players_t), -1)
        ranges = flat.max(axis=1) - flat.min(axis=1)
        ranges.setflags(write=False)
        object.__setattr__(self, "payoff_ranges", ranges)

    @property
    def exact_payoffs(self) -> NDArray[np.object_]:
        """The payoffs as an object array of `fractions.Fraction`, same shape as `payoffs`.

        Exact as given where the game was built from exact numbers (a `.nfg` file, Fraction
        entries); otherwise each float read as the shortest decimal that is that float, i.e. the
        number as written in a JSON or YAML file (`0.1` is 1/10).
        """
        exact = self._exact  # type: ignore[attr-defined]
        if exact is None:
            exact = np.empty(self.payoffs.shape, dtype=object)
            exact.reshape(-1)[:] = [to_fraction(v) for v in self.payoffs.ravel().tolist()]
            exact.setflags(write=False)
            object.__setattr__(self, "_exact", exact)
        out: NDArray[np.object_] = exact
        return out

    def regret_tolerance(self, rtol: float) -> np.ndarray:
        """Per-player regret tolerance `rtol` times the payoff range (shift and scale free).

        A float round-off floor of 1e-13 x the payoff magnitude keeps a game with a tiny range
        on large payoffs (or a constant game) from demanding more than floats can give.
        """
        ranges = np.asarray(self.payoff_ranges, dtype=float)
        return np.asarray(rtol * ranges + 1e-13 * self.payoff_scale, dtype=float)

    # ----------------------------------------------------------------- basic properties
    @property
    def n_players(self) -> int:
        """Number of players N."""
        return len(self.players)

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of actions of each player, `(A1, ..., AN)`."""
        return tuple(len(a) for a in self.actions)

    @property
    def n_joint_actions(self) -> int:
        """Number of joint actions, `A1 * ... * AN`."""
        return math.prod(self.shape)

    def __repr__(self) -> str:
        dims = "x".join(map(str, self.shape))
        label = f" {self.name!r}" if self.name else ""
        return f"NormalFormGame{label}({dims}, players={list(self.players)})"

    def player_index(self, player: str | int) -> int:
        """Index of a player given by label or index; InputError if unknown."""
        if isinstance(player, int) and not isinstance(player, bool):
            if 0 <= player < self.n_players:
                return player
            raise InputError(f"player: index {player} out of range 0..{self.n_players - 1}")
        try:
            return self.players.index(str(player))
        except ValueError:
            raise InputError(
                f"player: unknown player {player!r} (players: {', '.join(self.players)})"
            ) from None

    def action_index(self, player: str | int, action: str | int) -> int:
        """Index of one player's action given by label or index; InputError if unknown."""
        i = self.player_index(player)
        acts = self.actions[i]
        if isinstance(action, int) and not isinstance(action, bool):
            if 0 <= action < len(acts):
                return action
            raise InputError(f"action of {self.players[i]}: index {action} out of range")
        try:
            return acts.index(str(action))
        except ValueError:
            raise InputError(
                f"action of {self.players[i]}: unknown action {action!r} "
                f"(actions: {', '.join(acts)})"
            ) from None

    def joint_index(self, joint: Mapping[str, str | int] | Sequence[str | int]) -> tuple[int, ...]:
        """Action indices of a joint action given as {player: action} or in player order."""
        if isinstance(joint, Mapping):
            unknown = [p for p in joint if str(p) not in self.players]
            if unknown:
                raise InputError(f"joint action: unknown player {unknown[0]!r}")
            missing = [p for p in self.players if p not in joint]
            if missing:
                raise InputError(f"joint action: no action for player {missing[0]!r}")
            return tuple(self.action_index(i, joint[p]) for i, p in enumerate(self.players))
        if isinstance(joint, str | bytes) or len(joint) != self.n_players:
            raise InputError(f"joint action: expected {self.n_players} actions in player order")
        return tuple(self.action_index(i, a) for i, a in enumerate(joint))

    def joint_labels(self, indices: Sequence[int]) -> dict[str, str]:
        """The joint action with these action indices as {player: action label}."""
        return {
            p: self.actions[i][int(a)]
            for i, (p, a) in enumerate(zip(self.players, indices, strict=True))
        }

    def payoff(self, joint: Mapping[str, str | int] | Sequence[str | int]) -> dict[str, float]:
        """Every player's payoff at one joint action."""
        idx = self.joint_index(joint)
        return {p: float(self.payoffs[(i, *idx)]) for i, p in enumerate(self.players)}

    # ----------------------------------------------------------------- mixed profiles
    def check_profile(self, profile: Sequence[Any]) -> tuple[np.ndarray, ...]:
        """Validate a mixed profile (one probability vector per player) and return float arrays."""
        if len(profile) != self.n_players:
            raise InputError(f"profile: expected {self.n_players} strategies, got {len(profile)}")
        out = []
        for i, s in enumerate(profile):
            arr = float_array(f"profile[{self.players[i]}]", s)
            if arr.shape != (self.shape[i],):
                raise InputError(
                    f"profile[{self.players[i]}]: expected {self.shape[i]} probabilities, "
                    f"got shape {arr.shape}"
                )
            if not np.all(np.isfinite(arr)) or np.any(arr < -1e-12) or abs(arr.sum() - 1) > 1e-6:
                raise InputError(f"profile[{self.players[i]}]: not a probability vector")
            out.append(arr)
        return tuple(out)

    def action_values(self, profile: Profile, player: int) -> np.ndarray:
        """Expected payoff of each pure action of `player` against the others' mixed strategies."""
        values = self.payoffs[player]
        # Contract the other players' axes from the last one down, so axis numbers stay valid.
        for j in reversed(range(self.n_players)):
            if j != player:
                values = np.tensordot(values, profile[j], axes=([j], [0]))
        return np.asarray(values, dtype=float)

    def expected_payoffs(self, profile: Profile) -> np.ndarray:
        """Each player's expected payoff under independent mixed strategies."""
        return np.array(
            [float(self.action_values(profile, i) @ profile[i]) for i in range(self.n_players)]
        )

    def regrets(self, profile: Profile) -> np.ndarray:
        """Each player's gain from the best unilateral pure deviation (0 at a Nash equilibrium)."""
        out = np.empty(self.n_players)
        for i in range(self.n_players):
            values = self.action_values(profile, i)
            out[i] = max(0.0, float(values.max() - values @ profile[i]))
        return out

    def pure_profile(self, indices: Sequence[int]) -> tuple[np.ndarray, ...]:
        """The mixed profile that plays the given action indices with probability one."""
        out = []
        for n, a in zip(self.shape, indices, strict=True):
            s = np.zeros(n)
            s[int(a)] = 1.0
            out.append(s)
        return tuple(out)

    def is_constant_sum(self, tol: float = 1e-9) -> bool:
        """True if the players' payoffs add up to the same constant at every joint action."""
        total = self.payoffs.sum(axis=0)
        scale = self.payoff_scale
        return bool(np.ptp(total) <= tol * scale)

    # ----------------------------------------------------------------- constructors
    @classmethod
    def from_arrays(
        cls,
        *matrices: Any,
        players: Sequence[str] | None = None,
        actions: Sequence[Sequence[str]] | None = None,
        name: str = "",
    ) -> NormalFormGame:
        """Build from one payoff array per player (e.g. `from_arrays(A, B)` for a bimatrix game).

        Labels default to `P1, P2, ...` and `a1, a2, ...` per player.
        """
        if len(matrices) == 1:
            stacked = float_array("payoffs", matrices[0])
        else:
            arrays = [float_array(f"payoffs[{k}]", m) for k, m in enumerate(matrices)]
            shapes = {a.shape for a in arrays}
            if len(shapes) != 1:
                raise InputError(f"payoffs: the players' arrays differ in shape: {sorted(shapes)}")
            stacked = np.stack(arrays)
        if stacked.ndim < 3:
            raise InputError(
                "payoffs: expected one array per player with one axis per player "
                f"(shape (N, A1, ..., AN)), got shape {stacked.shape}"
            )
        n = stacked.shape[0]
        if players is None:
            players = [f"P{i + 1}" for i in range(n)]
        if actions is None:
            actions = [[f"a{k + 1}" for k in range(m)] for m in stacked.shape[1:]]
        return cls(players, actions, stacked, name=name)

    @classmethod
    def from_parts(cls, parts: GameParts) -> NormalFormGame:
        """Build from what a game-file reader returns."""
        payoffs = parts.payoffs if parts.exact is None else parts.exact
        return cls(parts.players, parts.actions, payoffs, name=parts.name, comment=parts.comment)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> NormalFormGame:
        """Build from the game-file structure: players, actions, payoffs (by player or in order)."""
        return cls.from_parts(parts_from_dict(data))

    @classmethod
    def from_file(cls, path: str | Path) -> NormalFormGame:
        """Read a game file: JSON, YAML (`.yaml`/`.yml`) or Gambit strategic form (`.nfg`)."""
        return cls.from_parts(read_game_file(path))

    @classmethod
    def from_table(
        cls,
        players: Sequence[str],
        actions: Sequence[Sequence[str]] | Mapping[str, Sequence[str]],
        rows: Iterable[Mapping[str, Any]],
        name: str = "",
    ) -> NormalFormGame:
        """Build from joint-action rows, e.g. what a language model returns when scoring.

        Each row is `{"actions": {player: action} | [a1, ..., aN], "payoffs": {player: value} |
        [v1, ..., vN]}`. Every joint action must appear exactly once: a missing or repeated joint
        action is an `InputError` (payoffs are never invented).
        """
        players_t = label_list("players", players)
        if isinstance(actions, Mapping):
            missing = [p for p in players_t if p not in actions]
            if missing:
                raise InputError(f"actions: no action list for player {missing[0]!r}")
            actions = [actions[p] for p in players_t]
        # Validate labels by building an all-zero game first.
        shell = cls(players_t, actions, np.zeros((len(players_t), *(len(a) for a in actions))))
        values = np.full((shell.n_players, *shell.shape), np.nan)
        seen = np.zeros(shell.shape, dtype=bool)
        for r, row in enumerate(rows):
            if not isinstance(row, Mapping):
                raise InputError(f"rows[{r}]: expected an object with actions and payoffs")
            if "actions" not in row or "payoffs" not in row:
                key = "actions" if "actions" not in row else "payoffs"
                raise InputError(f"rows[{r}].{key}: missing field")
            try:
                idx = shell.joint_index(row["actions"])
            except InputError as exc:
                raise InputError(f"rows[{r}].actions: {exc}") from None
            if seen[idx]:
                raise InputError(
                    f"rows[{r}].actions: joint action {shell.joint_labels(idx)} appears twice"
                )
            pays = row["payoffs"]
            if isinstance(pays, Mapping):
                unknown = [p for p in pays if str(p) not in players_t]
                if unknown:
                    raise InputError(f"rows[{r}].payoffs: unknown player {unknown[0]!r}")
                missing = [p for p in players_t if p not in pays]
                if missing:
                    raise InputError(f"rows[{r}].payoffs: no payoff for player {missing[0]!r}")
                pays = [pays[p] for p in players_t]
            if isinstance(pays, str | bytes) or not isinstance(pays, Sequence):
                raise InputError(f"rows[{r}].payoffs: expected {{player: number}} or a list")
            if len(pays) != shell.n_players:
                raise InputError(
                    f"rows[{r}].payoffs: expected {shell.n_players} numbers, got {len(pays)}"
                )
            for i, v in enumerate(pays):
                if isinstance(v, bool) or not isinstance(v, int | float):
                    raise InputError(
                        f"rows[{r}].payoffs.{players_t[i]}: expected a number, got {v!r}"
                    )
                if not math.isfinite(v):
                    raise InputError(f"rows[{r}].payoffs.{players_t[i]}: not a finite number ({v})")
                values[(i, *idx)] = float(v)
            seen[idx] = True
        if not seen.all():
            missing_idx = tuple(int(k) for k in np.argwhere(~seen)[0])
            raise InputError(
                f"rows: no row for joint action {shell.joint_labels(missing_idx)} "
                f"({int((~seen).sum())} of {seen.size} missing)"
            )
        return cls(players_t, shell.actions, values, name=name)

    # ----------------------------------------------------------------- export
    def to_dict(self) -> dict[str, Any]:
        """The game-file structure (payoffs keyed by player), ready for `json.dump`."""
        return game_dict(self.players, self.actions, self.payoffs, self.name, self.comment)

    def to_nfg(self) -> str:
        """The game as a Gambit `.nfg` file (payoff-list layout, exact payoffs, labels kept)."""
        return nfg_text(self.players, self.actions, self.exact_payoffs, self.name, self.comment)

    def to_table(self) -> list[dict[str, Any]]:
        """One row per joint action: {"actions": {player: action}, "payoffs": {player: value}}."""
        rows = []
        for idx in itertools.product(*(range(n) for n in self.shape)):
            rows.append(
                {
                    "actions": self.joint_labels(idx),
                    "payoffs": {
                        p: float(self.payoffs[(i, *idx)]) for i, p in enumerate(self.players)
                    },
                }
            )
        return rows

    def with_payoffs(self, payoffs: Any) -> NormalFormGame:
        """Same players and actions, new payoff array (validated; Fraction entries stay exact)."""
        return NormalFormGame(
            self.players, self.actions, payoffs, name=self.name, comment=self.comment
        )

    # ----------------------------------------------------------------- factored form
    def to_factored(
        self, edges: Sequence[tuple[int, int]] | None = None, *, tol: float = 1e-9
    ) -> Any:
        """This game as a `gamellm.games.FactoredGame` over the pairs `edges` (None: every
        pair), where that is exact: InputError when the players' payoffs differ or a
        higher-order interaction is present (`gamellm.games.factored.factor_normal_form`)."""
        from gamellm.games.factored import factor_normal_form

        return factor_normal_form(self, edges, tol=tol)

    @classmethod
    def from_factored(cls, game: Any, *, max_cells: int = 10**6) -> NormalFormGame:
        """A `FactoredGame`'s joint table, every player paid the team value (InputError past
        `max_cells` joint actions; `gamellm.games.factored.to_normal_form`)."""
        from gamellm.games.factored import to_normal_form

        return to_normal_form(game, max_cells=max_cells)

    # ----------------------------------------------------------------- nashpy / pygambit
    def to_nashpy(self) -> Any:
        """A `nashpy.Game` (two players only; nashpy is an optional dependency)."""
        return interop.nashpy_game(self.payoffs)

    @classmethod
    def from_nashpy(
        cls,
        game: Any,
        players: Sequence[str] | None = None,
        actions: Sequence[Sequence[str]] | None = None,
        name: str = "",
    ) -> NormalFormGame:
        """Build from a `nashpy.Game` (its two payoff matrices)."""
        a, b = game.payoff_matrices
        return cls.from_arrays(a, b, players=players, actions=actions, name=name)

    def to_pygambit(self, exact: bool = False) -> Any:
        """A `pygambit.StrategicGame` with the same labels (the optional `gambit` extra).

        With `exact=True` the payoffs travel as `exact_payoffs` (fractions).
        """
        exact_payoffs = self.exact_payoffs if exact else None
        return interop.pygambit_game(
            self.players, self.actions, self.payoffs, self.name, exact_payoffs
        )

    @classmethod
    def from_pygambit(cls, game: Any) -> NormalFormGame:
        """Build from a strategic-form pygambit game (labels, title and exact payoffs kept)."""
        return cls.from_parts(interop.parts_from_pygambit(game))
