"""The one place that imports ngsxfem (package ``xfem``).

``import xfem`` prints a banner ("importing ngsxfem-...") from its compiled module, on the
process's standard output, which would end up in the middle of a command's output. It is
imported here once, on first use, with file descriptor 1 pointed at ``/dev/null`` for the
duration of the import.
"""

from __future__ import annotations

import os
import sys
from types import ModuleType

__all__ = ["xfem", "lsetcurv"]


def _quiet_import() -> tuple[ModuleType, ModuleType]:
    if "xfem" in sys.modules and "xfem.lsetcurv" in sys.modules:
        return sys.modules["xfem"], sys.modules["xfem.lsetcurv"]
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            import xfem as _xfem
            import xfem.lsetcurv as _lsetcurv
    finally:
        os.dup2(saved, 1)
        os.close(saved)
    return _xfem, _lsetcurv


def xfem() -> ModuleType:
    """The ``xfem`` module (imported quietly on the first call)."""
    return _quiet_import()[0]


def lsetcurv() -> ModuleType:
    """The ``xfem.lsetcurv`` module (isoparametric level-set geometry)."""
    return _quiet_import()[1]
