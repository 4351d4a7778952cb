"""Output files: nothing half-written, nothing replaced that is not a file.

Every file pnlc writes goes through :class:`Output` (or its one-shot helpers
:func:`write_bytes_atomic` and :func:`write_text_atomic`):

* a new path or an existing regular file is written to a temporary file in the
  same folder and renamed over the target at the end (a reader never sees half
  a file; an error leaves the old file untouched and no temporary file behind).
  The new file has the mode :func:`open` would give it: the existing file's
  mode, or ``0o666`` less the umask for a new one;
* ``-`` is standard output, and a device, FIFO or socket (``/dev/null``, a
  pipe made with ``mkfifo``) is written straight into, never replaced;
* a directory is refused, and every failure to write (no space left, a closed
  pipe, no permission) is an :class:`OutputError` naming the target, which the
  command line reports as an input/usage error (exit 2).

>>> import tempfile, os
>>> d = tempfile.mkdtemp()
>>> write_text_atomic(os.path.join(d, "x.txt"), "hello\\n")
>>> open(os.path.join(d, "x.txt")).read()
'hello\\n'
>>> os.listdir(d)
['x.txt']
>>> try:
...     write_text_atomic(d, "no")
... except OutputError as err:
...     print(err.strerror)
is a directory
"""

from __future__ import annotations

import errno
import os
import stat
import sys
import tempfile
from pathlib import Path
from types import TracebackType
from typing import BinaryIO, Self

STDOUT = "-"


class OutputError(OSError):
    """A target that cannot be written: ``filename``, ``errno`` and ``strerror`` say why.

    Not a :class:`BrokenPipeError` even for ``EPIPE``, so that a closed pipe on a
    named output is reported, not mistaken for a reader of stdout that went away.
    """

    def __str__(self) -> str:
        return f"cannot write {self.filename}: {self.strerror}"


def _fail(target: str | os.PathLike[str], err: OSError | None, reason: str = "") -> OutputError:
    code = err.errno if err is not None and err.errno is not None else errno.EIO
    text = reason or (err.strerror if err is not None and err.strerror else str(err))
    return OutputError(code, text, str(target))


def current_umask() -> int:
    """The process umask (read without changing it where ``/proc`` tells it)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


class CommitOnExit:
    """A ``with`` block around a writer: leaving it normally calls :meth:`commit`, leaving it
    by an exception :meth:`abort` (then the exception goes on).  Subclasses define both."""

    def commit(self) -> None:
        raise NotImplementedError

    def abort(self) -> None:
        raise NotImplementedError

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.abort()


class Output(CommitOnExit):
    """A binary output stream to ``path`` (see the module docstring); use it as a context.

    Leaving the ``with`` block normally commits (renames the temporary file onto the
    target); by an exception, aborts (deletes the temporary file).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = path
        self._tmp: str | None = None
        self._final: Path | None = None
        self._own = True
        try:
            self._fh = self._open()
        except OutputError:
            raise
        except OSError as err:
            raise _fail(path, err) from None

    def _open(self) -> BinaryIO:
        if str(self.path) == STDOUT:
            self._own = False
            return sys.stdout.buffer
        target = Path(os.path.realpath(self.path))
        try:
            st: os.stat_result | None = target.stat()
        except FileNotFoundError:
            st = None
        if st is not None and stat.S_ISDIR(st.st_mode):
            raise _fail(self.path, None, "is a directory")
        if st is not None and not stat.S_ISREG(st.st_mode):
            return open(target, "wb")  # a device, FIFO or socket: write straight into it
        target.parent.mkdir(parents=True, exist_ok=True)
        mode = stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~current_umask()
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
        self._tmp, self._final = tmp, target
        try:
            os.fchmod(fd, mode)
        except OSError:
            pass
        return os.fdopen(fd, "wb")

    def write(self, data: bytes) -> None:
        """Append ``data``; an :class:`OutputError` if it cannot be written."""
        try:
            self._fh.write(data)
        except OSError as err:
            self.abort()
            raise _fail(self.path, err) from None

    def commit(self) -> None:
        """Finish the output: flush, close and (for a file) rename onto the target."""
        try:
            self._fh.flush()
            if self._own:
                self._fh.close()
            if self._tmp is not None and self._final is not None:
                os.replace(self._tmp, self._final)
                self._tmp = None
        except OSError as err:
            self.abort()
            raise _fail(self.path, err) from None

    def abort(self) -> None:
        """Drop what was written to a temporary file (idempotent); the target is untouched."""
        if self._own and not self._fh.closed:
            try:
                self._fh.close()
            except OSError:
                pass
        if self._tmp is not None:
            try:
                os.unlink(self._tmp)
            except OSError:
                pass
            self._tmp = None


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` (atomically for a file; see the module docstring)."""
    with Output(path) as out:
        out.write(data)


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` like :func:`write_bytes_atomic`."""
    write_bytes_atomic(path, text.encode("utf-8"))
