"""The bench's run records, written on background threads while the next run simulates.

Encoding a run's MCAP record (one JSON message per channel and sample, then zstd) costs more
CPU than the run's own closed loop; ``write_record`` releases the GIL while it encodes and
writes, so the closed loop of the next run and the writing of the last ones share the cores
instead of taking turns. A failed write is raised once, at the next :meth:`RecordWrites.submit` or
at :meth:`RecordWrites.wait`, never lost.
"""

from __future__ import annotations

import os
from concurrent import futures
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import Any, List, Optional

from ..records import write_record


class RecordWrites:
    """Writes records in the background; use as a context manager, which waits for every
    write on a normal exit and, on an exception, finishes the writes already started and
    drops the queued ones (the exception is what the caller sees)."""

    def __init__(self, threads: Optional[int] = None) -> None:
        self._pool = ThreadPoolExecutor(
            max_workers=threads or min(2, os.cpu_count() or 1), thread_name_prefix="zerog-record"
        )
        self._pending: "List[Future[None]]" = []

    def submit(self, path: Path, record: Any) -> None:
        """Queues ``record`` for ``path``, after raising the error of any write that failed."""
        self._raise_failed()
        self._pending.append(self._pool.submit(write_record, path, record))

    def wait(self) -> None:
        """Waits for every queued write; raises the first failed one's error."""
        pending, self._pending = self._pending, []
        futures.wait(pending)
        for future in pending:
            future.result()

    def _raise_failed(self) -> None:
        for future in self._pending:
            if future.done() and future.exception() is not None:
                self._pending.remove(future)
                future.result()

    def __enter__(self) -> "RecordWrites":
        return self

    def __exit__(self, kind: Any, value: Any, traceback: Any) -> None:
        if kind is None:
            try:
                self.wait()
            finally:
                self._pool.shutdown(wait=True)
        else:
            self._pool.shutdown(wait=True, cancel_futures=True)
