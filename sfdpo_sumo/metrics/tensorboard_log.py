"""TensorBoard event files beside a run's progress.csv, with the same scalars (`tensorboard --logdir runs`).

One scalar per progress.csv column, tagged with the column's name, at global step = env_steps (the
x axis of the learning curves). Empty cells (NaN: validation columns between validations) are left
out rather than drawn as gaps. A resumed run opens a new event file in the same folder and purges
what the old ones hold past the checkpoint it resumed from: the rows the trainer drops from
progress.csv (written after the last checkpoint) vanish from TensorBoard too.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping
from pathlib import Path
from types import TracebackType
from typing import Any


class TensorBoardLog:
    def __init__(self, folder: Path, resumed_at: int | None = None) -> None:
        """resumed_at: the env steps of the checkpoint a resumed run continues from (None: a new run)."""
        from torch.utils.tensorboard import SummaryWriter

        purge_step = None if resumed_at is None else resumed_at + 1
        self._writer = SummaryWriter(log_dir=str(folder), purge_step=purge_step)

    def write(self, row: Mapping[str, Any], step: int, columns: Iterable[str] | None = None) -> None:
        """The row's numeric cells (only `columns`, when given: progress.csv's header), then flush."""
        for name in row if columns is None else columns:
            value = row.get(name)
            if isinstance(value, numbers.Real) and not math.isnan(value):
                self._writer.add_scalar(name, float(value), global_step=step)
        self._writer.flush()

    def close(self) -> None:
        self._writer.close()

    def __enter__(self) -> TensorBoardLog:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, error: BaseException | None, traceback: TracebackType | None
    ) -> None:
        self.close()
