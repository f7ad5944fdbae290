"""A suite run stopped part-way resumes: the scenarios already tuned are read back, not tuned
again, and run.json says interrupted, then done (the real solver, the graded tuner)."""

from __future__ import annotations

import json

import pytest

from gamellm.design.tuning.suite import load_suite
from gamellm.design.tuning.suite_run import SuiteSettings, run_suite
from gamellm.errors import InputError


@pytest.mark.slow
def test_an_interrupted_suite_run_resumes_where_it_stopped(tmp_path):
    suite = load_suite("drive-suite:tuning")
    settings = SuiteSettings(tuner="graded", rounds=1, corrupt=0)
    out = tmp_path / "run"

    def stop_after_two(fn, items):
        for i, item in enumerate(items):
            if i == 2:
                raise KeyboardInterrupt
            yield item, fn(item)

    with pytest.raises(KeyboardInterrupt):
        run_suite(suite, out, settings, map_unordered=stop_after_two)
    stored = json.loads((out / "run.json").read_text())
    assert stored["status"] == "interrupted" and "2 of 16" in stored["message"]
    first = out / "scenarios" / suite.cases[0].id / "history.json"
    before = first.stat().st_mtime_ns
    with pytest.raises(InputError, match="--resume"):
        run_suite(suite, out, settings)
    records = run_suite(suite, out, settings, resume=True)
    assert [r["id"] for r in records] == [c.id for c in suite.cases]
    assert all(r["success"] for r in records)
    assert first.stat().st_mtime_ns == before  # read back, not tuned again
    assert json.loads((out / "run.json").read_text())["status"] == "done"
