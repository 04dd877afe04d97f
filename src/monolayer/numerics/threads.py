"""Run small dense linear algebra on one BLAS thread.

The collocation solvers factorise many small dense matrices (a few hundred to a few
thousand unknowns). Multi-threaded OpenBLAS is *slower* there: on a 2-core machine a
330 x 330 ``numpy.linalg.solve`` measured 24 ms with the default threads and 2.7 ms with
one thread (10-15x worse when other processes load the cores). :func:`single_blas_thread`
limits NumPy's BLAS to one thread for the duration of a ``with`` block and restores the
previous setting afterwards. It uses ``threadpoolctl`` when installed, otherwise the
``set_num_threads`` entry point of the OpenBLAS bundled with NumPy (found with
:mod:`ctypes`), and does nothing if neither is available.
"""

from __future__ import annotations

import ctypes
import glob
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import cache
from typing import Any

import numpy as np

__all__ = ["single_blas_thread"]

_SETTERS = (
    "scipy_openblas_set_num_threads64_",
    "scipy_openblas_set_num_threads",
    "openblas_set_num_threads64_",
    "openblas_set_num_threads",
)
_GETTERS = (
    "scipy_openblas_get_num_threads64_",
    "scipy_openblas_get_num_threads",
    "openblas_get_num_threads64_",
    "openblas_get_num_threads",
)


@cache
def _openblas() -> tuple[Callable[[], int], Callable[[int], None]] | None:
    """(get, set) of the OpenBLAS bundled with NumPy, or ``None``."""
    root = os.path.dirname(os.path.dirname(np.__file__))
    for path in glob.glob(os.path.join(root, "numpy.libs", "*openblas*")) + glob.glob(
        os.path.join(os.path.dirname(np.__file__), ".dylibs", "*openblas*")
    ):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        getter = next((getattr(lib, n) for n in _GETTERS if hasattr(lib, n)), None)
        setter = next((getattr(lib, n) for n in _SETTERS if hasattr(lib, n)), None)
        if getter is not None and setter is not None:
            return _wrap(getter, setter)
    return None


def _wrap(getter: Any, setter: Any) -> tuple[Callable[[], int], Callable[[int], None]]:
    getter.restype = ctypes.c_int
    setter.argtypes = [ctypes.c_int]
    setter.restype = None

    def get() -> int:
        return int(getter())

    def set_(n: int) -> None:
        setter(int(n))

    return get, set_


@contextmanager
def single_blas_thread() -> Iterator[None]:
    """Context manager: NumPy's BLAS uses one thread inside the block."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        threadpool_limits = None
    if threadpool_limits is not None:
        with threadpool_limits(limits=1, user_api="blas"):
            yield
        return
    handles = _openblas()
    if handles is None:
        yield
        return
    get, set_ = handles
    previous = get()
    set_(1)
    try:
        yield
    finally:
        set_(previous)
