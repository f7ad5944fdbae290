"""Compiled kernels of the solver's hot path (numba), switched on with ``GAMELLM_JIT=1``.

The Newton iteration of a small game spends most of its time outside the factorisation, in
many small numpy operations on (players, knots) arrays. The kernels (`numba_kernels`) compute
what the numpy code computes, in the same order (the tests hold the two to round-off): the
whole residual in one call (the unknowns unpacked, the unicycle's step and Jacobians, the
stationarity residual, the car-car, obstacle, road-edge and bound constraints and their penalty
force), every nonzero of the Jacobian in one call, the cold start, the tunnelling check and the
re-integration between knots.

They are off unless ``GAMELLM_JIT=1`` and numba is installed (``pip install 'gamellm[jit]'``):
importing numba and loading the cached kernels costs about 0.35 s per process on an idle 2-core
machine (the first compilation on a machine about 40 s, then cached on disk), which one solve
never wins back; a long receding-horizon loop or a benchmark does. Without them the numpy code runs.
"""

from __future__ import annotations

import os
from functools import cache
from typing import Any

ENV = "GAMELLM_JIT"


def requested() -> bool:
    """Whether ``GAMELLM_JIT=1`` asks for the compiled kernels."""
    return os.environ.get(ENV, "") == "1"


_active: bool | None = None


def refresh() -> bool:
    """Read ``GAMELLM_JIT`` again (`solve_game` does at its start) and say whether the kernels
    now run; between refreshes `enabled` answers from memory, since the hot path asks it
    thousands of times per solve."""
    global _active
    _active = requested() and kernels() is not None
    return _active


def enabled() -> bool:
    """Whether the compiled kernels run: asked for (`requested`) and numba is installed, as of
    the last `refresh`."""
    return refresh() if _active is None else _active


def status() -> str:
    """ "on", "off" (not asked for) or "unavailable" (asked for, numba is not installed)."""
    if not requested():
        return "off"
    return "on" if kernels() is not None else "unavailable"


@cache
def dgbsv() -> Any:
    """LAPACK's dgbsv (SciPy's, the one `scipy.linalg.lapack.dgbsv` wraps) as a ctypes
    function that the compiled Newton loop takes as an argument: passed in, not baked into
    the compiled code, so that numba's disk cache stays valid from process to process."""
    import ctypes

    from gamellm.games.trajectory import lapack

    capsule = lapack.cython_capsules()["dgbsv"]
    api = ctypes.pythonapi
    api.PyCapsule_GetName.restype = ctypes.c_char_p
    api.PyCapsule_GetName.argtypes = [ctypes.py_object]
    api.PyCapsule_GetPointer.restype = ctypes.c_void_p
    api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
    address = api.PyCapsule_GetPointer(capsule, api.PyCapsule_GetName(capsule))
    pointer = ctypes.c_void_p
    return ctypes.CFUNCTYPE(None, *([pointer] * 10))(address)


@cache
def kernels() -> Any:
    """The compiled kernels (compiled on first call, cached on disk), or None without numba."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return None
    from gamellm.games.trajectory import numba_kernels

    return numba_kernels
