"""The cost tuner (paper §3.1.1, §4.1): a language model designs every car's cost parameters.

`tune(scenario, tuner, out_dir, goal=...)` runs the rounds: `LLMTuner` (motion description,
then parameters) or `BaselineTuner` (a coordinate search with no model) proposes θ, the game is
solved, the behaviour is summarised and checked against the scenario's `expect:` block
(`expectations`), the round is written to the run folder (`rundir`), and feedback — a person's
sentence or the automatic check — decides the next round. `tune()` is a loop over the steps of
`TuningSession` (`session`), which the studio drives one step at a time.

The benchmark: `suite` (the generated suite of behaviours, `behaviours` its templates),
`suite_run` (every scenario of a suite tuned, resumable) and `graded` (the reference tuner
and the per-answer stage scores).
"""

from __future__ import annotations

from gamellm.design.tuning.baseline import BaselineTuner
from gamellm.design.tuning.llm_tuner import LLMTuner, Proposal
from gamellm.design.tuning.loop import auto_feedback, scenario_goal, tune
from gamellm.design.tuning.result import ACCEPT, RETRY, STOP, Feedback, TuneResult
from gamellm.design.tuning.rundir import RoundRecord, RunDir
from gamellm.design.tuning.session import TuningSession, scenario_expectation

__all__ = [
    "ACCEPT",
    "RETRY",
    "STOP",
    "BaselineTuner",
    "Feedback",
    "LLMTuner",
    "Proposal",
    "RoundRecord",
    "RunDir",
    "TuneResult",
    "TuningSession",
    "auto_feedback",
    "scenario_expectation",
    "scenario_goal",
    "tune",
]
