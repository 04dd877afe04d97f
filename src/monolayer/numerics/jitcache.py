"""Where numba caches the compiled kernels, decided once before the first one is compiled.

numba keeps a ``cache=True`` kernel next to its source (``__pycache__``), else in the user's
cache folder (``$HOME/.cache/numba``); where neither can be written (a read-only
installation with no writable HOME) it raises ``RuntimeError: cannot cache function`` at
import, and every command, ``monolayer --version`` included, would end in that traceback.
:data:`CACHE` is what the kernels pass as ``cache=``: where numba finds no writable place,
the cache goes to a private folder of the temporary directory (``numba.config.CACHE_DIR``);
where that cannot be written either, kernels are compiled without a cache (each process
compiles them again, a few seconds).
"""

from __future__ import annotations

import os
import tempfile

import numba
import numba.core.config

__all__ = ["CACHE", "cache_available"]


def _probe() -> None:
    """A function numba's cache locators are tried on (it is never called)."""


def cache_available() -> bool:
    """Whether numba has a writable cache location for the kernels of this package."""
    try:
        from numba.core.caching import _CacheImpl

        locators = _CacheImpl._locator_classes
    except (ImportError, AttributeError):  # another numba layout: try writing the folders
        return _writable(os.path.join(os.path.dirname(__file__), "__pycache__"))
    for cls in locators:
        try:
            if cls.from_function(_probe, __file__) is not None:
                return True
        except Exception:  # noqa: BLE001, S112 - a locator that fails is one that cannot cache
            continue
    return False


def _writable(path: str) -> bool:
    try:
        os.makedirs(path, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def _configure() -> bool:
    if cache_available():
        return True
    try:
        fallback = os.path.join(tempfile.gettempdir(), f"monolayer-numba-cache-{os.getuid()}")
    except OSError:  # no usable temporary directory either
        return False
    if not _writable(fallback):
        return False
    numba.core.config.CACHE_DIR = fallback
    return cache_available()


#: ``cache=`` of every compiled kernel: False when no folder can hold numba's cache.
CACHE: bool = _configure()
