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
import tempfile
from pathlib import Path
from types import TracebackType
from typing import Any, Protocol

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


class JsonlTrace:
    """Streams records to a temporary file beside ``path``; :meth:`close` renames it.

    :meth:`abort` (or leaving a ``with`` block by an exception) deletes the
    temporary file and leaves ``path`` untouched: no half-written trace.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", dir=self.path.parent)
        self._tmp = tmp
        self._fh = os.fdopen(fd, "w", encoding="ascii", newline="\n")
        self.count = 0

    def write(self, record: Record) -> None:
        self._fh.write(json.dumps(record, separators=(",", ":")))
        self._fh.write("\n")
        self.count += 1

    def close(self) -> None:
        """Finish the file: flush and rename onto ``path`` (idempotent)."""
        if self._fh.closed:
            return
        self._fh.close()
        os.replace(self._tmp, self.path)

    def abort(self) -> None:
        """Drop the temporary file (idempotent)."""
        if not self._fh.closed:
            self._fh.close()
            try:
                os.unlink(self._tmp)
            except OSError:
                pass

    def __enter__(self) -> JsonlTrace:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
