"""The run knobs of the episodes commands: how many episodes, from which seed, on how many
workers, with which decision cap.

`RunOptions` is the one definition of `--episodes`, `--seed`, `--workers` and
`--max-decisions`: the episodes command's flags are generated from it, and `run_experiment`
checks its arguments through it, so the library's errors name fields and the CLI words them
with flags.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from gamellm.knobs import Knob, Knobs


class RunOptions(Knobs):
    """The size and the seeds of a run of episodes (`gamellm <task>`, `run_experiment`)."""

    episodes: Annotated[
        int | None,
        Field(ge=1),
        Knob(
            "--episodes",
            "number of episodes (default: the task's, see its page)",
            metavar="N",
            axis=False,
        ),
    ] = None
    seed: Annotated[
        int,
        Field(ge=0),
        Knob(
            "--seed",
            "seed of episode 0 (default 0; episode i uses seed S + i); comparisons are "
            "reported on seeds >= 200000",
            metavar="S",
            axis=False,
        ),
    ] = 0
    workers: Annotated[
        int,
        Field(ge=1),
        Knob(
            "--workers",
            "parallel episodes (processes; threads sharing the model for LLM planners)",
            metavar="K",
            axis=False,
        ),
    ] = 1
    max_decisions: Annotated[
        int | None,
        Field(ge=1),
        Knob(
            "--max-decisions",
            "end an episode as 'capped' after N decisions (a guard for slow models)",
            metavar="N",
            axis=False,
        ),
    ] = None
