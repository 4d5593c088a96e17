"""Choose the SUMO client: libsumo (in-process, fast, one simulation per process) or TraCI
(a socket to a sumo / sumo-gui process, same API, needed for the GUI)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from types import ModuleType

from sfdpo_sumo.errors import UserError

BACKENDS = ("libsumo", "traci")


def load_backend(name: str) -> ModuleType:
    if name == "libsumo":
        import libsumo

        return libsumo
    if name == "traci":
        import traci

        return traci
    raise UserError(f"unknown SUMO backend {name!r}; choose one of {', '.join(BACKENDS)}")


def sumo_binary(name: str = "sumo") -> str:
    """Path of a SUMO binary (sumo, sumo-gui, netconvert, ...) from the installed eclipse-sumo
    package, so that no SUMO_HOME is needed; falls back to PATH and SUMO_HOME."""
    try:
        import sumo

        candidate = Path(sumo.SUMO_HOME) / "bin" / name
        if candidate.exists():
            return str(candidate)
    except ImportError:
        pass
    found = shutil.which(name)
    if found:
        return found
    home = os.environ.get("SUMO_HOME")
    if home and (Path(home) / "bin" / name).exists():
        return str(Path(home) / "bin" / name)
    raise UserError(f"cannot find the SUMO binary {name!r}; run `make install` (it installs eclipse-sumo)")
