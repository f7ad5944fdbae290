"""Where a decision state's reference values come from: its key and its rollout seed.

The values themselves are a `gamellm.planners.reference.ReferenceTable` (the graded designer
reads them, below the harness); here a decision state (observation and legal options, as
`gamellm.harness.codec` stores them) gets the key a bank and a cache know it by, and the seed its
rollouts are drawn with, so that reference values are a function of the state alone.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from typing import Any

from gamellm.harness.codec import to_data


def observation_key(observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> str:
    """sha256 of an observation and its legal options as stored (`codec.to_data`): the same
    decision state gives the same key in every episode, run and process."""
    text = json.dumps(
        [to_data(observation), {a: list(o) for a, o in legal_actions.items()}],
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(text.encode()).hexdigest()


def observation_seed(key: str) -> tuple[int, int]:
    """The rollout seed of a decision state, from its `observation_key`: reference values are
    a function of the state alone (so they can be shared and cached)."""
    return int(key[:8], 16), int(key[8:16], 16)
