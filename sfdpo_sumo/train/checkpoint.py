"""Checkpoints written atomically: a killed run leaves the previous file intact, never half of one."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import torch

from sfdpo_sumo.errors import UserError


def save_checkpoint(path: Path, state: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_suffix(path.suffix + ".tmp")
    torch.save(state, temporary)
    os.replace(temporary, path)  # atomic on POSIX: readers see the old or the new file


def load_checkpoint(path: Path) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise UserError(f"no checkpoint at {path}; train first (make train) or give the path of a .pt file")
    try:
        return torch.load(path, map_location="cpu", weights_only=False)
    except Exception as error:  # torch raises many kinds for a bad file
        raise UserError(f"cannot read checkpoint {path}: {' '.join(str(error).split())[:200]}") from None
