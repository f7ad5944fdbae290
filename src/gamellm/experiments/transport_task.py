"""The transport task as an experiment: which episodes, how one episode runs, how a run sums up.

`TransportTask` is picklable (plain data), so worker processes can rebuild what they need: the
layouts (the shipped test episodes, or generated houses from a seed), the frames model, the
pruning width and the model spec. `run_episode(planner, index, seed, client)` plays episode
`index` and returns its record; `summarise` turns one planner's records into the Table-2 row,
with EI against the `single` planner's records on the same episodes.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from gamellm.envs.transport_episodes import Layout, load_layouts
from gamellm.envs.transport_frames import DEFAULT_FRAMES, FramesModel
from gamellm.envs.transport_house import generate_layouts
from gamellm.errors import InputError
from gamellm.experiments.metrics import sum_llm
from gamellm.experiments.transport_episode import agents_for, run_transport_episode
from gamellm.experiments.transport_metrics import transport_summary
from gamellm.planners.llm_usage import usage_dict
from gamellm.planners.transport_adapter import make_transport_planner

TEST_EPISODES = 24


@functools.cache
def _test_layouts() -> tuple[Layout, ...]:
    return tuple(load_layouts())


@dataclass(frozen=True)
class TransportTask:
    """What a transport experiment runs on; identical tasks give identical episodes."""

    episodes: int = TEST_EPISODES
    generated: int | None = None
    seed: int = 0
    prune: int | None = 5
    max_decisions: int | None = None
    frames: FramesModel = field(default_factory=lambda: DEFAULT_FRAMES)

    def __post_init__(self) -> None:
        if self.generated is None and not 1 <= self.episodes <= TEST_EPISODES:
            raise InputError(f"--episodes: expected 1..{TEST_EPISODES}, got {self.episodes}")
        if self.generated is not None and self.generated < 1:
            raise InputError(f"--generated: expected at least 1 house, got {self.generated}")
        if self.prune is not None and self.prune < 1:
            raise InputError(f"--prune: expected K >= 1 (0 turns pruning off), got {self.prune}")
        if self.max_decisions is not None and self.max_decisions < 1:
            raise InputError(f"--max-decisions: expected at least 1, got {self.max_decisions}")

    @property
    def n_episodes(self) -> int:
        return self.generated if self.generated is not None else self.episodes

    def layouts(self) -> list[Layout]:
        """Episode i's layout: test episode i, or the house generated from seed + i."""
        if self.generated is not None:
            return generate_layouts(self.generated, self.seed)
        return list(_test_layouts()[: self.episodes])

    def fingerprint(self) -> dict[str, Any]:
        """The arguments that decide the results (a resume must match them)."""
        data = asdict(self)
        data["frames"] = asdict(self.frames)
        return data

    def run_episode(self, planner: str, index: int, seed: int, client: Any = None) -> dict:
        """Play episode `index` with `planner`; returns the record (see transport_episode)."""
        layout = self.layouts()[index] if self.generated is None else (
            generate_layouts(1, self.seed + index)[0]
        )
        agent = make_transport_planner(planner, client, prune=self.prune)
        record = run_transport_episode(
            layout,
            agent,
            episode=index,
            seed=seed,
            n_agents=agents_for(planner),
            frames=self.frames,
            max_decisions=self.max_decisions,
        )
        calls = getattr(agent, "usage", None)  # LLM planners count their own calls
        record["llm"] = (
            usage_dict(calls, failures=int(record["outcome"] == "error"))
            if calls is not None
            else {}
        )
        return record


def summarise(
    planner: str,
    records: Sequence[Mapping[str, Any]],
    single_records: Sequence[Mapping[str, Any]] | None,
    llm: Mapping[str, Any],
) -> dict[str, Any]:
    """The Table-2 row of one planner, in the CLI's JSON shape (plus `ei_ci95` for people)."""
    summary = transport_summary(records, None if planner == "single" else single_records)
    return {
        "planner": planner,
        "episodes": summary["episodes"],
        "transport_rate": summary["transport_rate"],
        "ci95": summary["ci95"],
        "ei": summary["ei"],
        "ei_excluded": summary["ei_excluded"],
        "frames_mean": summary["frames_mean"],
        "errors": summary["errors"],
        "llm": {**sum_llm(()), **llm},  # the LLM layer's keys, zero for planners without a model
        "ei_ci95": summary["ei_ci95"],
    }
