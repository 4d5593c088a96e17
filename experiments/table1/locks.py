"""Locks that keep two processes of a split study out of one run folder or one evaluation."""

from __future__ import annotations

import os
from pathlib import Path

from study import REPO


def claim(run: Path) -> bool:
    """Take `run` for this process (a lock file beside it holding its pid), unless a live process
    holds it: two processes of a split study must never train into one folder. A lock whose process
    is gone (a killed study) is taken over, so the run resumes."""
    lock = run.with_name(run.name + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    try:
        descriptor = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        if lock_holder(run) is not None:
            return False
        lock.unlink(missing_ok=True)  # released meanwhile, or left by a process that is gone
        return claim(run)
    os.write(descriptor, str(os.getpid()).encode())
    os.close(descriptor)
    return True


def lock_holder(run: Path) -> int | None:
    """The live process that holds `run`'s lock (this one's pid included), or None: no lock, or its
    process is gone. A lock just created and not yet written counts as held (pid 0)."""
    try:
        holder = int(run.with_name(run.name + ".lock").read_text().strip() or 0)
    except (FileNotFoundError, ValueError):
        return None
    if holder == 0:
        return 0
    try:
        os.kill(holder, 0)  # signal 0: only asks whether the process exists
    except ProcessLookupError:
        return None
    except PermissionError:
        pass  # alive, another user's
    return holder


def release(run: Path) -> None:
    run.with_name(run.name + ".lock").unlink(missing_ok=True)


def held_elsewhere(run: Path) -> bool:
    """Whether another live process holds `run`'s lock (claim), without taking it."""
    return lock_holder(run) not in (None, os.getpid())


def evaluation_lock(out: Path) -> Path:
    """What an evaluation into `out` is claimed as: a path under the ignored runs/ tree, so that no lock
    file lands in the committed results folder."""
    return REPO / "runs" / "locks" / out.relative_to(REPO) if out.is_relative_to(REPO) else out
