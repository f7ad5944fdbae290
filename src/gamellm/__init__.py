"""gamellm: a language model designs game-theoretic objectives; solvers play the games.

The public API is re-exported here as each layer lands; see the README for a tour.
"""

from __future__ import annotations

from gamellm.errors import GameLLMError, InputError, RunError
from gamellm.games import NormalFormGame, solve

__version__ = "0.1.0"

__all__ = ["GameLLMError", "InputError", "NormalFormGame", "RunError", "__version__", "solve"]
