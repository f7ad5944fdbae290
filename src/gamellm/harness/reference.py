"""Where a decision state's reference values come from: its key and its rollout seed.

The values themselves are a `gamellm.planners.reference.ReferenceTable` (the graded designer
reads them, below the harness); here a decision state (observation and legal options, as
`gamellm.harness.codec` stores them) gets the key a bank and a cache know it by, and the seed its
rollouts are drawn with, so that reference values are a function of the state alone; and
`cached_table` keeps the tables already computed (a state that recurs, such as the first
decision of every Stop-the-Poacher episode, or the same state under several noise levels of the
graded designer, is costly): in this process, and in the folder `$GAMELLM_REFERENCE_CACHE`
names, if any.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gamellm.harness.codec import to_data
from gamellm.planners.reference import ReferenceTable

#: a folder that keeps reference tables across processes and runs (unset: this process only);
#: a table is filed under its task, the task's bank version, R and the state's key
CACHE_VARIABLE = "GAMELLM_REFERENCE_CACHE"
_MEMORY: OrderedDict[str, ReferenceTable] = OrderedDict()
_MEMORY_SIZE = 4096


def observation_key(observation: Any, legal_actions: Mapping[str, Sequence[str]]) -> str:
    """sha256 of an observation and its legal options as stored (`codec.to_data`): the same
    decision state gives the same key in every episode, run and process."""
    return stored_key(to_data(observation), legal_actions)


def stored_key(stored: Any, legal_actions: Mapping[str, Sequence[str]]) -> str:
    """`observation_key` of an observation already stored by `codec.to_data`."""
    text = json.dumps(
        [stored, {a: list(o) for a, o in legal_actions.items()}],
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(text.encode()).hexdigest()


def observation_seed(key: str) -> tuple[int, int]:
    """The rollout seed of a decision state, from its `observation_key`: reference values are
    a function of the state alone (so they can be shared and cached)."""
    return int(key[:8], 16), int(key[8:16], 16)


def _from_file(path: Path) -> ReferenceTable | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return ReferenceTable(
            tuple(data["agents"]),
            {a: list(o) for a, o in data["options"].items()},
            np.asarray(data["value"], dtype=float),
            np.asarray(data["stderr"], dtype=float),
            int(data["samples"]),
        )
    except (OSError, ValueError, KeyError, TypeError):
        return None  # absent, torn or stale: computed again


def _to_file(path: Path, table: ReferenceTable) -> None:
    data = {
        "agents": list(table.agents),
        "options": {a: list(o) for a, o in table.options.items()},
        "value": table.value.tolist(),
        "stderr": table.stderr.tolist(),
        "samples": table.samples,
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data), encoding="utf-8")
    os.replace(tmp, path)


def cached_table(filed_as: str, key: str, compute: Callable[[], ReferenceTable]) -> ReferenceTable:
    """The table of state `key` filed under `filed_as` (task, version, R), computed once."""
    name = f"{filed_as}/{key}"
    table = _MEMORY.get(name)
    if table is not None:
        return table
    folder = os.environ.get(CACHE_VARIABLE)
    path = Path(folder) / filed_as / f"{key}.json" if folder else None
    table = _from_file(path) if path is not None and path.exists() else None
    if table is None:
        table = compute()
        if path is not None:
            _to_file(path, table)
    _MEMORY[name] = table
    if len(_MEMORY) > _MEMORY_SIZE:
        _MEMORY.popitem(last=False)
    return table
