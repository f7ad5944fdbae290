"""Normal-form games: the `NormalFormGame` type, its file formats and its conversions.

`game` holds the validated type, `io` the game-file formats (parsed into plain parts, so that the
type depends on the formats and never the other way round), `interop` the one-call conversions to
and from nashpy and pygambit (both optional imports).
"""

from __future__ import annotations

from gamellm.games.normal_form.game import NormalFormGame, Profile
from gamellm.games.normal_form.interop import pygambit_available

__all__ = ["NormalFormGame", "Profile", "pygambit_available"]
