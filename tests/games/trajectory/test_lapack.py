"""The banded LU comes from SciPy's LAPACK without SciPy's linear-algebra package."""

from __future__ import annotations

import importlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gamellm.games.trajectory import lapack


def test_it_is_the_routine_scipy_names_and_solves_a_banded_system() -> None:
    from scipy.linalg.lapack import dgbsv

    assert lapack.dgbsv() is dgbsv
    from scipy.linalg import cython_lapack

    assert lapack.cython_capsules()["dgbsv"] is cython_lapack.__pyx_capi__["dgbsv"]
    rng = np.random.default_rng(0)
    n, kl, ku = 12, 2, 1
    dense = np.zeros((n, n))
    for offset in range(-kl, ku + 1):
        dense += np.diag(rng.normal(size=n - abs(offset)), offset)
    dense += 5 * np.eye(n)
    band = np.zeros((2 * kl + ku + 1, n))
    for j in range(n):
        for i in range(max(0, j - ku), min(n, j + kl + 1)):
            band[kl + ku + i - j, j] = dense[i, j]
    rhs = rng.normal(size=n)
    _, _, x, info = lapack.dgbsv()(kl, ku, band, rhs)
    assert info == 0
    np.testing.assert_allclose(dense @ x, rhs, atol=1e-12)


def test_a_fresh_process_solves_without_importing_scipy_linalg() -> None:
    code = (
        "import sys\n"
        "from gamellm.games.trajectory import TrajectoryGame, load_scenario, solve_game\n"
        "assert solve_game(TrajectoryGame(load_scenario('b1'))).success\n"
        "heavy = ('scipy.linalg', 'scipy.sparse', 'numpy.f2py')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
    )
    env = {**os.environ, "GAMELLM_JIT": ""}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.strip() == "[]"


def test_without_the_extension_file_it_imports_scipy_linalg(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    imported: list[str] = []
    real_import = importlib.import_module

    def import_module(name: str) -> object:
        imported.append(name)
        return real_import(name)

    monkeypatch.delitem(sys.modules, "scipy.linalg._flapack", raising=False)
    monkeypatch.setattr(lapack, "_linalg_folder", lambda: tmp_path)  # no extension there
    monkeypatch.setattr(lapack.importlib, "import_module", import_module)
    module = lapack._linalg_extension("_flapack")
    assert imported == ["scipy.linalg._flapack"]
    assert callable(module.dgbsv)
