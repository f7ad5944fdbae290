"""LAPACK's banded LU (dgbsv) from SciPy, without importing SciPy's linear-algebra package.

Importing `scipy.linalg` imports SciPy's array-API layer, which imports `numpy.f2py` and
`numpy.testing`: more than half of a fresh process's first trajectory solve. The solver needs one
LAPACK routine, so this module loads the extension module that holds it (`_flapack`, or
`cython_lapack` for the compiled loop) from SciPy's folder by itself, under the name SciPy gives
it, so that a later `import scipy.linalg` finds and reuses the same module. Where a SciPy keeps
its extensions elsewhere, or cannot load one alone, the public import is used instead.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import sys
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any


def _linalg_folder() -> Path | None:
    """The folder of SciPy's `scipy.linalg` package, found without importing SciPy."""
    spec = importlib.util.find_spec("scipy")
    if spec is None or spec.origin is None:
        return None
    return Path(spec.origin).parent / "linalg"


def _linalg_extension(name: str) -> ModuleType:
    """SciPy's extension module ``scipy.linalg.<name>``, loaded without its package."""
    full = f"scipy.linalg.{name}"
    if full in sys.modules:
        return sys.modules[full]
    folder = _linalg_folder()
    if folder is None:
        return importlib.import_module(full)
    files = [folder / f"{name}{suffix}" for suffix in importlib.machinery.EXTENSION_SUFFIXES]
    for path in (file for file in files if file.is_file()):
        spec = importlib.util.spec_from_file_location(full, path)
        if spec is None or spec.loader is None:
            break
        try:
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
        except (ImportError, OSError):
            break  # e.g. a SciPy whose package sets up its libraries' search path first
        sys.modules[full] = module
        return module
    return importlib.import_module(full)


@cache
def dgbsv() -> Any:
    """The f2py wrapper of LAPACK's dgbsv (the function `scipy.linalg.lapack.dgbsv` names)."""
    return _linalg_extension("_flapack").dgbsv


@cache
def cython_capsules() -> dict[str, Any]:
    """`scipy.linalg.cython_lapack`'s C functions by name, as PyCapsules."""
    capsules: dict[str, Any] = _linalg_extension("cython_lapack").__pyx_capi__
    return capsules
