"""CSV files that a spreadsheet or pandas opens: one row appended (and flushed) per record."""

from __future__ import annotations

import csv
import gzip
import math
import shutil
from collections.abc import Iterable
from pathlib import Path
from typing import Any


class CsvAppender:
    """Appends rows to a CSV; writes the header when the file is new or empty."""

    def __init__(self, path: Path, columns: list[str] | None = None) -> None:
        self.path = Path(path)
        self.columns = columns
        if self.path.exists() and self.path.stat().st_size > 0 and self.columns is None:
            with self.path.open(newline="") as handle:
                self.columns = next(csv.reader(handle))

    def write_header(self) -> None:
        """Start the file with its header now, so that one without rows still names its columns."""
        if self.columns is None:
            raise ValueError(f"{self.path}: the header needs the columns")
        if not self.path.exists() or self.path.stat().st_size == 0:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("a", newline="") as handle:
                csv.writer(handle).writerow(self.columns)

    def append(self, rows: Iterable[dict]) -> None:
        rows = list(rows)
        if not rows:
            return
        if self.columns is None:
            self.columns = list(rows[0])
        new = not self.path.exists() or self.path.stat().st_size == 0
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self.path.open("a", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=self.columns, extrasaction="ignore")
            if new:
                writer.writeheader()
            for row in rows:
                writer.writerow({k: _cell(v) for k, v in row.items()})
            handle.flush()


def _cell(value: Any) -> Any:
    if isinstance(value, float):
        return "" if math.isnan(value) else round(value, 6)
    return value


PACKED = ("vehicles.csv", "junctions.csv", "collisions.csv", "conflicts.csv")  # an evaluation's big tables


def gzip_tables(folder: Path, names: tuple[str, ...] = PACKED) -> list[Path]:
    """Replace each of these CSVs in `folder` by NAME.gz (pandas reads it as it is). mtime 0 in the
    header: the same table packs to the same bytes, so a re-evaluation that changes nothing changes no
    committed file."""
    packed = []
    for name in names:
        table = folder / name
        if not table.exists():
            continue
        with open(table, "rb") as raw, gzip.GzipFile(folder / f"{name}.gz", "wb", mtime=0) as out:
            shutil.copyfileobj(raw, out)
        table.unlink()
        packed.append(folder / f"{name}.gz")
    return packed
