"""`FactoredGame`: a common-interest game whose team value is unary plus pairwise scores.

The value of a joint action `(a_1, ..., a_N)` is `sum_i unary[i][a_i] + sum_(i,j) pairwise[(i,
j)][a_i, a_j]` over the declared pairs `i < j` (the edges of the interaction graph), and every
player's payoff is that value. A language model then scores `sum_i A_i + sum_(i,j) A_i * A_j`
numbers instead of one per joint action (`prod_i A_i`), and the solvers work on the graph
instead of the joint table.

The game is immutable and validated on construction (every check raises `InputError` naming the
field), so the solvers can trust it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.errors import InputError
from gamellm.games.factored.file import FactoredGameFile, FactoredPairFile
from gamellm.games.normal_form.validation import first_bad_index, float_array, players_and_actions
from gamellm.typed import parse

Edge = tuple[int, int]


def _frozen(arr: NDArray[np.float64]) -> NDArray[np.float64]:
    out = np.array(arr, dtype=np.float64, copy=True)
    out.setflags(write=False)
    return out


def _finite(field: str, arr: NDArray[np.float64]) -> None:
    if not np.all(np.isfinite(arr)):
        idx = first_bad_index(arr)
        raise InputError(f"{field}[{']['.join(map(str, idx))}]: not a finite number ({arr[idx]})")


def _edge_key(key: Any, n: int, players: Sequence[str]) -> Edge:
    """Validate one pairwise key: two player indices `i < j` in range."""
    if (
        not isinstance(key, tuple)
        or len(key) != 2
        or any(isinstance(k, bool) or not isinstance(k, int | np.integer) for k in key)
    ):
        raise InputError(f"pairwise: key {key!r} is not a pair (i, j) of player indices")
    i, j = int(key[0]), int(key[1])
    for k in (i, j):
        if not 0 <= k < n:
            raise InputError(
                f"pairwise[({i}, {j})]: player index {k} out of range 0..{n - 1} "
                f"({', '.join(players)})"
            )
    if i >= j:
        raise InputError(
            f"pairwise[({i}, {j})]: expected i < j (write the pair of {players[j]} and "
            f"{players[i]} once, as ({min(i, j)}, {max(i, j)}))"
            if i != j
            else f"pairwise[({i}, {j})]: a pair needs two different players ({players[i]} twice)"
        )
    return i, j


@dataclass(frozen=True, eq=False)
class FactoredGame:
    """A common-interest game with team value = unary scores + pairwise scores over edges.

    `unary[i]` has shape `(A_i,)`; `pairwise[(i, j)]` (with `i < j`) has shape `(A_i, A_j)`
    and is the interaction of players i and j. Pairs not in `pairwise` do not interact.
    """

    players: tuple[str, ...]
    actions: tuple[tuple[str, ...], ...]
    unary: tuple[NDArray[np.float64], ...]
    pairwise: Mapping[Edge, NDArray[np.float64]]
    name: str = ""

    def __init__(
        self,
        players: Sequence[str],
        actions: Sequence[Sequence[str]],
        unary: Sequence[Any],
        pairwise: Mapping[Edge, Any],
        name: str = "",
    ) -> None:
        players_t, actions_t = players_and_actions(players, actions)
        n = len(players_t)
        sizes = tuple(len(a) for a in actions_t)
        if isinstance(unary, str | bytes) or not isinstance(unary, Sequence):
            raise InputError("unary: expected one score vector per player")
        if len(unary) != n:
            raise InputError(
                f"unary: expected {n} score vectors (one per player), got {len(unary)}"
            )
        unary_t = []
        for i, u in enumerate(unary):
            field = f"unary[{i}] ({players_t[i]})"
            arr = float_array(field, u)
            if arr.shape != (sizes[i],):
                raise InputError(
                    f"{field}: expected shape ({sizes[i]},) (one score per action), got {arr.shape}"
                )
            _finite(field, arr)
            unary_t.append(_frozen(arr))
        if not isinstance(pairwise, Mapping):
            raise InputError("pairwise: expected a mapping {(i, j): A_i x A_j scores}")
        pairs: dict[Edge, NDArray[np.float64]] = {}
        for key in pairwise:
            i, j = _edge_key(key, n, players_t)
            field = f"pairwise[({i}, {j})] ({players_t[i]}, {players_t[j]})"
            arr = float_array(field, pairwise[key])
            if arr.shape != (sizes[i], sizes[j]):
                raise InputError(
                    f"{field}: expected shape ({sizes[i]}, {sizes[j]}) (actions of "
                    f"{players_t[i]} x actions of {players_t[j]}), got {arr.shape}"
                )
            _finite(field, arr)
            if (i, j) in pairs:
                raise InputError(f"{field}: pair given twice")
            pairs[(i, j)] = _frozen(arr)
        object.__setattr__(self, "players", players_t)
        object.__setattr__(self, "actions", tuple(actions_t))
        object.__setattr__(self, "unary", tuple(unary_t))
        object.__setattr__(self, "pairwise", MappingProxyType(dict(sorted(pairs.items()))))
        object.__setattr__(self, "name", str(name))
        # Derived once (the game is immutable): the solvers read them in their loops.
        object.__setattr__(self, "_sizes", sizes)
        adjacency: list[set[int]] = [set() for _ in range(n)]
        for i, j in pairs:
            adjacency[i].add(j)
            adjacency[j].add(i)
        object.__setattr__(self, "_neighbours", tuple(tuple(sorted(a)) for a in adjacency))
        total = sum(float(np.abs(u).max()) for u in unary_t)
        total += sum(float(np.abs(p).max()) for p in pairs.values())
        object.__setattr__(self, "_scale", max(1.0, total))

    # ----------------------------------------------------------------- shape
    @property
    def n_players(self) -> int:
        """Number of players N."""
        return len(self.players)

    @property
    def sizes(self) -> tuple[int, ...]:
        """Number of actions of each player, `(A_1, ..., A_N)`."""
        sizes: tuple[int, ...] = self._sizes  # type: ignore[attr-defined]
        return sizes

    @property
    def edges(self) -> list[Edge]:
        """The interacting pairs `(i, j)`, `i < j`, sorted: the interaction graph's edges."""
        return list(self.pairwise)

    @property
    def n_scores(self) -> int:
        """How many scalars define the game, `sum A_i + sum over edges A_i * A_j`."""
        sizes = self.sizes
        return sum(sizes) + sum(sizes[i] * sizes[j] for i, j in self.pairwise)

    @property
    def cells(self) -> int:
        """Number of joint actions, `prod A_i` (what a full table would need to score)."""
        return math.prod(self.sizes)

    @property
    def scale(self) -> float:
        """`max(1, bound on |value|)`: the sum of each term's largest magnitude, for tolerances."""
        scale: float = self._scale  # type: ignore[attr-defined]
        return scale

    def neighbours(self, i: int) -> list[int]:
        """The players that interact with player `i` (sorted)."""
        return list(self._neighbours[i])  # type: ignore[attr-defined]

    def __repr__(self) -> str:
        dims = "x".join(map(str, self.sizes))
        label = f" {self.name!r}" if self.name else ""
        return f"FactoredGame{label}({dims}, players={list(self.players)}, edges={self.edges})"

    # ----------------------------------------------------------------- values
    def check_profile(self, profile: Sequence[int]) -> tuple[int, ...]:
        """Validate a pure profile (one action index per player) and return it as ints."""
        if isinstance(profile, str | bytes) or len(profile) != self.n_players:
            raise InputError(f"profile: expected {self.n_players} action indices")
        out = []
        for i, a in enumerate(profile):
            if isinstance(a, bool) or not isinstance(a, int | np.integer):
                raise InputError(f"profile[{self.players[i]}]: expected an action index, got {a!r}")
            if not 0 <= int(a) < self.sizes[i]:
                raise InputError(
                    f"profile[{self.players[i]}]: action index {int(a)} out of range "
                    f"0..{self.sizes[i] - 1}"
                )
            out.append(int(a))
        return tuple(out)

    def value(self, profile: Sequence[int]) -> float:
        """The team value (every player's payoff) at one joint action of action indices."""
        idx = self.check_profile(profile)
        total = sum(float(u[a]) for u, a in zip(self.unary, idx, strict=True))
        total += sum(float(p[idx[i], idx[j]]) for (i, j), p in self.pairwise.items())
        return float(total)

    def values(self, profiles: Any) -> NDArray[np.float64]:
        """The team values of `K` joint actions given as a `(K, N)` integer array."""
        arr = np.asarray(profiles)
        if arr.ndim != 2 or arr.shape[1] != self.n_players:
            raise InputError(f"profiles: expected shape (K, {self.n_players}), got {arr.shape}")
        if arr.size and not np.issubdtype(arr.dtype, np.integer):
            raise InputError(f"profiles: expected integer action indices, got {arr.dtype}")
        arr = arr.astype(np.int64, copy=False)
        for i, n in enumerate(self.sizes):
            bad = (arr[:, i] < 0) | (arr[:, i] >= n)
            if bad.any():
                k = int(np.argmax(bad))
                raise InputError(
                    f"profiles[{k}][{self.players[i]}]: action index {int(arr[k, i])} out of "
                    f"range 0..{n - 1}"
                )
        out = np.zeros(len(arr))
        for i, u in enumerate(self.unary):
            out += u[arr[:, i]]
        for (i, j), p in self.pairwise.items():
            out += p[arr[:, i], arr[:, j]]
        return out

    def table(self, max_cells: int = 10**6) -> NDArray[np.float64]:
        """The team value of every joint action, shape `sizes` (InputError above `max_cells`)."""
        if self.cells > max_cells:
            raise InputError(
                f"the joint table of {'x'.join(map(str, self.sizes))} = {self.cells} joint "
                f"actions exceeds max_cells={max_cells}"
            )
        n = self.n_players
        out = np.zeros(self.sizes)
        for i, u in enumerate(self.unary):
            out += u.reshape([-1 if k == i else 1 for k in range(n)])
        for (i, j), p in self.pairwise.items():
            out += p.reshape(
                [p.shape[0] if k == i else p.shape[1] if k == j else 1 for k in range(n)]
            )
        return out

    def joint_labels(self, profile: Sequence[int]) -> dict[str, str]:
        """A joint action of action indices as {player: action label}."""
        idx = self.check_profile(profile)
        return {
            p: self.actions[i][a] for i, (p, a) in enumerate(zip(self.players, idx, strict=True))
        }

    def iter_terms(self) -> Iterator[tuple[tuple[int, ...], NDArray[np.float64]]]:
        """Every term as (player indices, array over their actions): unary ones, then pairs."""
        for i, u in enumerate(self.unary):
            yield (i,), u
        yield from self.pairwise.items()

    # ----------------------------------------------------------------- JSON
    def to_file(self) -> FactoredGameFile:
        """The game in its written form (format "factored-game")."""
        return FactoredGameFile(
            name=self.name,
            players=list(self.players),
            actions=[list(a) for a in self.actions],
            unary=[u.tolist() for u in self.unary],
            pairs=[
                FactoredPairFile(players=[self.players[i], self.players[j]], scores=p.tolist())
                for (i, j), p in self.pairwise.items()
            ],
        )

    def to_json(self) -> dict[str, Any]:
        """A plain dict for `json.dump` (format "factored-game")."""
        return self.to_file().model_dump(mode="json")

    @classmethod
    def from_json(cls, data: Any) -> FactoredGame:
        """Read the "factored-game" form strictly: an unknown or missing key, an unknown
        player or a pair listed twice is an `InputError`. A pair may name its players in
        either order: `scores` rows follow the first one named."""
        file = (
            data
            if isinstance(data, FactoredGameFile)
            else parse(FactoredGameFile, data, "factored game", kind="a factored game")
        )
        players = list(file.players)
        pairwise: dict[Edge, Any] = {}
        for k, pair in enumerate(file.pairs):
            idx = []
            for name in pair.players:
                if name not in players:
                    raise InputError(
                        f"pairs[{k}].players: unknown player {name!r} (players: "
                        f"{', '.join(players)})"
                    )
                idx.append(players.index(name))
            i, j = idx
            if i == j:
                raise InputError(f"pairs[{k}].players: a pair needs two different players")
            scores = float_array(f"pairs[{k}].scores", pair.scores)
            if i > j:
                i, j, scores = j, i, scores.T
            if (i, j) in pairwise:
                raise InputError(f"pairs[{k}]: the pair {players[i]}, {players[j]} appears twice")
            pairwise[(i, j)] = scores
        return cls(players, file.actions, file.unary, pairwise, name=file.name)
