"""Source text and spans.

A :class:`Source` is one file's text with a line index; a :class:`Span` is a
region of one source, 1-based line and column, end exclusive.  Every AST node
and every IR place and transition carries a span (its ``origin``), so that any
diagnostic or verdict can point back at the ``.pnl`` line.

>>> src = Source("m.pnl", "place A;\\nplace B;\\n")
>>> src.line_text(2)
'place B;'
>>> Span("m.pnl", 2, 7, 2, 8)
Span(file='m.pnl', line=2, col=7, end_line=2, end_col=8)
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class Span:
    """A region of a source file: 1-based line/col, end exclusive."""

    file: str
    line: int
    col: int
    end_line: int
    end_col: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


NO_SPAN = Span("<builtin>", 0, 0, 0, 0)


@dataclass(frozen=True)
class Source:
    """One source text and where it came from."""

    name: str
    text: str
    _starts: tuple[int, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        starts = [0]
        for i, ch in enumerate(self.text):
            if ch == "\n":
                starts.append(i + 1)
        object.__setattr__(self, "_starts", tuple(starts))

    def line_text(self, line: int) -> str:
        """The text of 1-based ``line`` without its newline ('' if out of range)."""
        if line < 1 or line > len(self._starts):
            return ""
        start = self._starts[line - 1]
        end = self.text.find("\n", start)
        return self.text[start:] if end < 0 else self.text[start:end]

    def span_at(self, offset: int, end: int | None = None) -> Span:
        """The span of the character offsets ``offset`` .. ``end``."""
        line, col = self.position(offset)
        eline, ecol = self.position(offset + 1 if end is None else end)
        return Span(self.name, line, col, eline, ecol)

    def position(self, offset: int) -> tuple[int, int]:
        """1-based (line, col) of a character offset."""
        import bisect

        offset = max(0, min(offset, len(self.text)))
        idx = bisect.bisect_right(self._starts, offset) - 1
        return idx + 1, offset - self._starts[idx] + 1
