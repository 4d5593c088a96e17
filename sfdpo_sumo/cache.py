"""Where the project keeps what it can rebuild: generated demand, compiled per-step code.

`$SFDPO_SUMO_CACHE`, else `$XDG_CACHE_HOME/sfdpo-sumo`, else `~/.cache/sfdpo-sumo`.

numba's own cache (`cache=True`) is invalidated only when the compiled function's own file changes,
but the compiled code freezes constants imported from other modules (feature indices, signal
codes). So the compiled code lives in a folder named after the state of every source file of the
package: any edit anywhere means one fresh compile (a few seconds), never stale machine code.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent


def cache_folder() -> Path:
    root = os.environ.get("SFDPO_SUMO_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "sfdpo-sumo"
    )
    return Path(root)


def configure_numba_cache() -> None:
    """Point numba's cache at a folder keyed by the package's sources (before numba is imported;
    a NUMBA_CACHE_DIR set by the user wins)."""
    if "NUMBA_CACHE_DIR" in os.environ:
        return
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        stat = path.stat()
        digest.update(f"{path.relative_to(PACKAGE)}:{stat.st_size}:{stat.st_mtime_ns}".encode())
    os.environ["NUMBA_CACHE_DIR"] = str(cache_folder() / "numba" / digest.hexdigest()[:16])
