"""The factored game's one written form (format "factored-game"): what decision records keep.

`FactoredGame.to_json` writes it and `FactoredGame.from_json` reads it through this model, so
`gamellm schema factored-game` describes exactly what is read; the checks that need the whole
game (pairs naming known, distinct players; shapes matching the actions) are the game's own.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from gamellm.typed import Name, Number, Strict, Text, register_format


class FactoredPairFile(Strict):
    """One interacting pair and its table."""

    players: Annotated[list[Name], Field(min_length=2, max_length=2)]
    """The two players; the table's rows are the first one's actions (in the game's order)."""
    scores: list[list[Number]]
    """The pair's scores: one row per action of the first player, one number per action of
    the second."""


class FactoredGameFile(Strict):
    """A factored team game: each joint action's value is the sum of every player's unary
    score and every listed pair's score."""

    name: Text = ""
    """What designed it (e.g. llm-designed, game-noisy)."""
    players: Annotated[list[Name], Field(min_length=2)]
    """The players, in order."""
    actions: list[Annotated[list[Name], Field(min_length=1)]]
    """Each player's actions, in the order the scores follow."""
    unary: list[list[Number]]
    """Each player's score of each of its actions, on its own."""
    pairs: list[FactoredPairFile] = Field(default_factory=list)
    """The interacting pairs (a pair not listed does not interact)."""


register_format(
    "factored-game",
    FactoredGameFile,
    "a factored game",
    "a factored team game: unary and pairwise scores (a decision's factored design)",
)
