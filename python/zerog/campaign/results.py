"""The campaign's results table: ``results.csv``, one row per finished run, appended and
synced to disk as each run completes, so an interruption loses at most the runs in flight.

Numbers are written in full precision (``repr``), so a row read back is the row written."""

from __future__ import annotations

import csv
import io
import math
import os
import reprlib
import stat
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

#: Columns that hold text; the counts and seeds (and ``saturated_j*``) are integers; every
#: other column is a float.
TEXT = {"scenario", "controller", "mode", "status", "error"}
INTEGER = ("plant", "plant_seed", "delay_steps", "encoder_counts", "saturated", "faulted", "simulation_warnings")


#: The key of each row read back: its line in the file (for warnings naming it).
LINE = "_line"
_NO_FOLLOW = getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)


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
        interruption is removed from the file, with a warning: its run is run again. The
        table is outside data: a row whose cells are not numbers where numbers belong is a
        ``ValueError`` naming its line and column."""
        try:
            # Non-blocking: a FIFO put in its place is refused below instead of waited on.
            fd = os.open(self.path, os.O_RDWR | os.O_NONBLOCK | _NO_FOLLOW)
        except FileNotFoundError:
            return []
        except OSError as e:
            if os.path.islink(self.path):
                raise ValueError(f"{self.path}: is a symbolic link; the campaign reads and appends only its own table") from None
            raise ValueError(f"{self.path}: cannot be opened ({e.strerror or e})") from None
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            os.close(fd)
            raise ValueError(f"{self.path}: is not a regular file; the campaign reads and appends only its own table")
        with open(fd, "r+b") as f:
            if info.st_size > 0:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    cut = _last_line_start(f, info.st_size)
                    f.truncate(cut)
                    os.fsync(f.fileno())
                    warn(f"{self.path.name}: its last row was cut short by an interruption; that run is run again")
            f.seek(0)
            text = io.TextIOWrapper(f, encoding="utf-8", newline="")
            try:
                return self._rows(csv.reader(text))
            except UnicodeDecodeError as e:
                raise ValueError(f"{self.path}: is not UTF-8 text ({e.reason})") from None
            except csv.Error as e:
                raise ValueError(f"{self.path}: is not a CSV table ({e})") from None
            finally:
                text.detach()

    def _rows(self, reader: Any) -> List[Dict[str, Any]]:
        header = next(reader, None)
        if header is None:
            return []
        if header != self.columns:
            raise ValueError(f"{self.path}: its columns are not this campaign's (a different arm or zerog version)")
        rows: List[Dict[str, Any]] = []
        for line in reader:
            where = f"{self.path}: line {reader.line_num}"
            if len(line) != len(header):
                raise ValueError(f"{where} has {len(line)} fields, expected {len(header)}")
            row = {}
            for c, t in zip(header, line):
                try:
                    row[c] = _value(c, t)
                except ValueError:
                    kind = "an integer" if _is_integer(c) else "a number"
                    raise ValueError(f"{where}, column {c!r}: expected {kind}, got {reprlib.repr(t)}") from None
            row[LINE] = reader.line_num
            rows.append(row)
        return rows

    def append(self, row: Dict[str, Any]) -> None:
        """Writes ``row`` (and the header first, on a new table) and syncs it to disk."""
        self.append_rows([row])

    def append_rows(self, rows: Sequence[Dict[str, Any]]) -> None:
        """Writes ``rows`` (and the header first, on a new table) in one write and syncs them
        to disk once."""
        if not rows:
            return
        new = not self.path.exists() or self.path.stat().st_size == 0
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        if new:
            writer.writerow(self.columns)
        writer.writerows([_text(row.get(c)) for c in self.columns] for row in rows)
        # Appended without following a link: the table is written only inside the folder.
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | _NO_FOLLOW, 0o666)
        with open(fd, "a", encoding="utf-8") as f:
            if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                raise OSError(f"{self.path} is not a regular file")
            f.write(buffer.getvalue())
            f.flush()
            os.fsync(f.fileno())


def _last_line_start(f: Any, size: int) -> int:
    """Where the last (unfinished) line of the open file ``f`` of ``size`` bytes starts,
    found by reading back from its end in blocks (the table may be large)."""
    block = 1 << 16
    end = size
    while end > 0:
        start = max(0, end - block)
        f.seek(start)
        found: int = f.read(end - start).rfind(b"\n")
        if found >= 0:
            return start + found + 1
        end = start
    return 0


#: How many ignored rows a warning names before "and N more".
_SHOWN = 5


def usable_rows(
    rows: List[Dict[str, Any]], expected: Callable[[Dict[str, Any]], Optional[Dict[str, Any]]], lost: str,
    warn: Callable[[str], None], name: str = "results.csv",
) -> Dict[Key, Dict[str, Any]]:
    """The last row of each run among ``rows`` (as :meth:`ResultsTable.read` gives them),
    without the rows that cannot be this campaign's, each named in one warning: a run the
    campaign does not have (``expected`` gives a row's plant-draw columns, or ``None`` for
    such a run), a status other than ok/failed, draw columns other than its plant's draw
    (a hand-edited row), an ok row with a missing or non-finite number. A run whose rows
    are all ignored is run again. A run lost with its worker (error starting with ``lost``)
    and run again has two rows, the later counts; any other repeated run is named too."""
    latest: Dict[Key, Dict[str, Any]] = {}
    ignored: List[str] = []
    repeated: List[str] = []
    for row in rows:
        line = row.pop(LINE, "?")
        why = _nonsense(row, expected)
        if why:
            ignored.append(f"line {line}: {why}")
            continue
        key = row_key(row)
        earlier = latest.get(key)
        if earlier is not None and not str(earlier["error"]).startswith(lost):
            repeated.append(f"line {line}")
        latest[key] = row
    if ignored:
        more = f" and {len(ignored) - _SHOWN} more" if len(ignored) > _SHOWN else ""
        warn(f"{name}: {len(ignored)} rows ignored, they cannot be this campaign's ({'; '.join(ignored[:_SHOWN])}{more}); their runs are run again")
    if repeated:
        more = f" and {len(repeated) - _SHOWN} more" if len(repeated) > _SHOWN else ""
        warn(f"{name}: {len(repeated)} rows repeat a finished run ({', '.join(repeated[:_SHOWN])}{more}); the last row of each run counts")
    return latest


def _nonsense(row: Dict[str, Any], expected: Callable[[Dict[str, Any]], Optional[Dict[str, Any]]]) -> str:
    """Why ``row`` cannot be one of the campaign's rows, or ``""``."""
    if not isinstance(row["plant"], int) or row["plant"] < 0:
        return f"plant {row['plant']!r} is not a plant index"
    draw = expected(row)
    if draw is None:
        return f"no run {row['scenario']!r} plant {row['plant']} {row['controller']!r} {row['mode']!r} in this campaign"
    if row["status"] not in ("ok", "failed"):
        return f"status {row['status']!r} is neither ok nor failed"
    for column, value in draw.items():
        if row[column] != value:
            return f"{column} {row[column]!r} is not plant {row['plant']}'s draw ({value!r})"
    if row["status"] == "ok":
        for column, value in row.items():
            if column not in TEXT and not (isinstance(value, (int, float)) and math.isfinite(value)):
                return f"an ok run with {column} = {value!r}"
    return ""
