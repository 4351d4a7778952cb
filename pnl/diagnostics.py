"""Diagnostics: ``file:line:col: error: message``, the source line and a caret.

A stage collects every error it finds into a :class:`Diagnostics` list and
raises one :class:`PnlError` at its end (``raise_if_errors``), so a user sees
all the problems of a stage at once.  The CLI prints ``PnlError.render()``
and exits with code 2.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from pnl.span import Source, Span


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One message with the span it is about."""

    span: Span
    message: str
    severity: str = "error"

    def render(self, sources: dict[str, Source] | None = None) -> str:
        head = f"{self.span.file}:{self.span.line}:{self.span.col}: {self.severity}: {self.message}"
        src = (sources or {}).get(self.span.file)
        if src is None or self.span.line < 1:
            return head
        text = src.line_text(self.span.line).expandtabs(1)
        if self.span.end_line == self.span.line:
            width = max(1, self.span.end_col - self.span.col)
        else:
            width = max(1, len(text) - self.span.col + 1)
        caret = " " * (self.span.col - 1) + "^" + "~" * (width - 1)
        return f"{head}\n    {text}\n    {caret}"


class PnlError(Exception):
    """One or more diagnostics from a stage; never shown as a traceback."""

    def __init__(self, diagnostics: Iterable[Diagnostic], sources: dict[str, Source] | None = None):
        self.diagnostics = list(diagnostics)
        self.sources = dict(sources or {})
        super().__init__("\n".join(d.message for d in self.diagnostics))

    def render(self) -> str:
        """All diagnostics, each with its source line and caret."""
        return "\n".join(d.render(self.sources) for d in self.diagnostics)


class Diagnostics:
    """A collector of errors within one stage."""

    def __init__(self, sources: dict[str, Source] | None = None) -> None:
        self.items: list[Diagnostic] = []
        self.sources: dict[str, Source] = dict(sources or {})

    def error(self, span: Span, message: str) -> None:
        self.items.append(Diagnostic(span, message))

    def add_source(self, source: Source) -> None:
        self.sources[source.name] = source

    def __bool__(self) -> bool:
        return bool(self.items)

    def raise_if_errors(self) -> None:
        """End of stage: raise all collected errors, sorted by position."""
        if self.items:
            ordered = sorted(
                dict.fromkeys(self.items),
                key=lambda d: (d.span.file, d.span.line, d.span.col),
            )
            raise PnlError(ordered, self.sources)
