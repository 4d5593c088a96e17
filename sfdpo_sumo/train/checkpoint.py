"""Checkpoints written atomically: a killed run leaves the previous file intact, never half of one.

A checkpoint is data, not code: it holds tensors and plain values only (dicts, lists, numbers,
strings; configs as dataclasses.asdict), and is read with `torch.load(..., weights_only=True)`,
whose unpickler builds nothing else. A file that asks for anything more (a crafted checkpoint whose
unpickling would call a function) is refused before any of it runs. Every checkpoint this package
writes, and the policies committed under experiments/results/, loads without an allow-list.
"""

from __future__ import annotations

import os
import pickle
import re
from pathlib import Path
from typing import Any

import torch

from sfdpo_sumo.errors import UserError, one_line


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
        state = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as error:
        # weights_only refuses anything but data: a function to call or a class to build ("GLOBAL
        # module.name"), or pickle operations it does not allow. Nothing of the file has run.
        text = one_line(error)
        found = re.search(r"GLOBAL (\S+)", text)
        if found:
            raise UserError(
                f"refused checkpoint {path}: it holds code, not only tensors and plain values (it asks for "
                f"{found.group(1).rstrip('.,')}); nothing in it was run. Use checkpoints written by `train` "
                "from a source you trust"
            ) from None
        detail = re.search(r"WeightsUnpickler error: (.*?)(?: Check the documentation|$)", text)
        reason = detail.group(1) if detail else text[:200]
        raise UserError(
            f"cannot read checkpoint {path}: not a checkpoint of tensors and plain values ({reason})"
        ) from None
    except Exception as error:  # torch raises many kinds for a bad file
        raise UserError(f"cannot read checkpoint {path}: {one_line(error)[:200]}") from None
    if not isinstance(state, dict):
        raise UserError(f"cannot read checkpoint {path}: it holds a {type(state).__name__}, not a checkpoint's dict")
    return state
