"""The studio reads run folders as data: it never imports a task, directly or through others."""

from __future__ import annotations

import grimp


def test_the_studio_imports_no_task():
    graph = grimp.build_graph("gamellm")
    assert "gamellm.studio.app" in graph.modules
    assert not graph.chain_exists("gamellm.studio", "gamellm.tasks", as_packages=True)
    assert graph.chain_exists("gamellm.cli", "gamellm.tasks", as_packages=True)  # the check works
