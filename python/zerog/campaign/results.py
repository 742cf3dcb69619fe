"""The campaign's results table: ``results.csv``, one row per finished run, appended and
synced to disk as each run completes, so an interruption loses at most the runs in flight.

Numbers are written in full precision (``repr``), so a row read back is the row written."""

from __future__ import annotations

import csv
import io
import math
import os
from pathlib import Path
from typing import Any, Callable, Dict, List, Sequence, Tuple

#: Columns that hold text; the counts and seeds (and ``saturated_j*``) are integers; every
#: other column is a float.
TEXT = {"scenario", "controller", "mode", "status", "error"}
INTEGER = ("plant", "plant_seed", "delay_steps", "encoder_counts", "saturated", "faulted", "simulation_warnings")


def _is_integer(column: str) -> bool:
    return column in INTEGER or column.startswith("saturated_j")


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _value(column: str, text: str) -> Any:
    if column in TEXT:
        return text
    if text == "":
        return math.nan
    return int(text) if _is_integer(column) else float(text)


Key = Tuple[str, int, str, str]


def row_key(row: Dict[str, Any]) -> Key:
    return (row["scenario"], int(row["plant"]), row["controller"], row["mode"])


class ResultsTable:
    """``results.csv`` of a campaign folder."""

    def __init__(self, path: Path, columns: Sequence[str]) -> None:
        self.path = path
        self.columns = list(columns)

    def read(self, warn: Callable[[str], None]) -> List[Dict[str, Any]]:
        """The rows written so far (none when the table is new). A last line cut short by an
        interruption is removed from the file, with a warning: its run is run again."""
        if not self.path.exists():
            return []
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            cut = data.rfind(b"\n") + 1
            with open(self.path, "r+b") as f:
                f.truncate(cut)
                os.fsync(f.fileno())
            warn(f"{self.path.name}: its last row was cut short by an interruption; that run is run again")
            data = data[:cut]
        reader = csv.reader(io.StringIO(data.decode("utf-8")))
        header = next(reader, None)
        if header is None:
            return []
        if header != self.columns:
            raise ValueError(f"{self.path}: its columns are not this campaign's (a different arm or zerog version)")
        rows: List[Dict[str, Any]] = []
        for line in reader:
            if len(line) != len(header):
                raise ValueError(f"{self.path}: row {len(rows) + 2} has {len(line)} fields, expected {len(header)}")
            rows.append({c: _value(c, t) for c, t in zip(header, line)})
        return rows

    def append(self, row: Dict[str, Any]) -> None:
        """Writes ``row`` (and the header first, on a new table) and syncs it to disk."""
        new = not self.path.exists() or self.path.stat().st_size == 0
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        if new:
            writer.writerow(self.columns)
        writer.writerow([_text(row.get(c)) for c in self.columns])
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(buffer.getvalue())
            f.flush()
            os.fsync(f.fileno())

