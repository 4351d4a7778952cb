"""Trace recorders: where the simulator writes one record per event.

A record is a plain ``dict`` whose keys are in the order fixed by
``docs/runtime.md`` (section 4).  :func:`dumps` is the exact JSON Lines
serialisation the C back end reproduces.

>>> t = MemoryTrace()
>>> t.write({"time": 0, "event": "fire", "seq": 0, "transition": "T",
...          "consumed": {"A": 1}, "produced": {}})
>>> dumps(t.records[0])
'{"time":0,"event":"fire","seq":0,"transition":"T","consumed":{"A":1},"produced":{}}'
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Protocol

from pnl.fileio import CommitOnExit, Output

Record = dict[str, Any]


def dumps(record: Record) -> str:
    """One trace line (without the newline): compact JSON, keys in insertion order."""
    return json.dumps(record, separators=(",", ":"))


class TraceSink(Protocol):
    """Anything with ``write(record)`` and ``close()``."""

    def write(self, record: Record) -> None: ...

    def close(self) -> None: ...


class MemoryTrace:
    """Keeps every record in :attr:`records` (records share their arc dicts: read only)."""

    def __init__(self) -> None:
        self.records: list[Record] = []

    def write(self, record: Record) -> None:
        self.records.append(record)

    def close(self) -> None:
        pass


class JsonlTrace(CommitOnExit):
    """Streams records to ``path`` through :class:`pnl.fileio.Output`; :meth:`close` commits.

    A file is written to a temporary file beside it and renamed at :meth:`close`;
    ``-``, a device or a FIFO is written straight into.  :meth:`abort` (or leaving a
    ``with`` block by an exception) deletes the temporary file and leaves ``path``
    untouched: no half-written trace.  A path that cannot be written (a directory, no
    space left) raises :class:`pnl.fileio.OutputError`.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self._out = Output(path)
        self._done = False
        self.count = 0

    def write(self, record: Record) -> None:
        self._out.write((json.dumps(record, separators=(",", ":")) + "\n").encode("ascii"))
        self.count += 1

    def close(self) -> None:
        """Finish the file: flush and rename onto ``path`` (idempotent)."""
        if not self._done:
            self._done = True
            self._out.commit()

    commit = close  # what leaving a ``with`` block normally does

    def abort(self) -> None:
        """Drop the temporary file (idempotent)."""
        if not self._done:
            self._done = True
            self._out.abort()
