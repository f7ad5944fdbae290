"""gamellm: a language model designs game-theoretic objectives; solvers play the games.

The public API is re-exported here as each layer lands; see the README for a tour.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from gamellm.errors import GameLLMError, InputError, RunError

if TYPE_CHECKING:
    from gamellm.games import NormalFormGame, solve

__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    # the game solvers load on first use: `import gamellm.games.trajectory` needs none of them
    if name in ("NormalFormGame", "solve"):
        import gamellm.games

        value = getattr(gamellm.games, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["GameLLMError", "InputError", "NormalFormGame", "RunError", "__version__", "solve"]
