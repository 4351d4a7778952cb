"""Run statistics: firings per transition, time-averaged tokens, throughput.

* ``firings[t]``: starts of ``t``; ``completions[t]``: its firings that have
  delivered their output tokens (equal to ``firings`` minus those in flight).
* ``mean_tokens[p]``: the time average of ``m[p]`` over ``[0, elapsed]``,
  the marking at the end of each instant being held until the next one
  (the current marking when ``elapsed == 0``).
* ``throughput(t)``: ``firings[t] / elapsed`` starts per tick (``None`` at 0).

>>> s = Stats("n", 10, ("T",), ("A",), (5,), (4,), (0.5,), (1,))
>>> s.throughput(0), s.total_firings
(0.5, 5)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, slots=True)
class Stats:
    net: str
    elapsed: int
    transitions: tuple[str, ...]
    places: tuple[str, ...]
    firings: tuple[int, ...]
    completions: tuple[int, ...]
    mean_tokens: tuple[float, ...]
    final_marking: tuple[int, ...]

    @property
    def total_firings(self) -> int:
        return sum(self.firings)

    def throughput(self, t: int | None = None) -> float | None:
        """Starts per tick of transition ``t`` (of all transitions when ``None``)."""
        if self.elapsed <= 0:
            return None
        count = self.total_firings if t is None else self.firings[t]
        return count / self.elapsed

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (keys stable)."""
        return {
            "net": self.net,
            "elapsed": self.elapsed,
            "total_firings": self.total_firings,
            "throughput": self.throughput(),
            "transitions": {
                name: {
                    "firings": self.firings[i],
                    "completions": self.completions[i],
                    "throughput": self.throughput(i),
                }
                for i, name in enumerate(self.transitions)
            },
            "places": {
                name: {"mean_tokens": self.mean_tokens[i], "final": self.final_marking[i]}
                for i, name in enumerate(self.places)
            },
        }

    def render(self) -> str:
        """A plain-text table for the terminal."""
        lines = [
            f"net {self.net}: {self.total_firings} firings in {self.elapsed} ticks"
            + (f" ({self.throughput():.4g} per tick)" if self.elapsed > 0 else "")
        ]
        width = max([len(n) for n in (*self.transitions, *self.places)] + [10])
        lines.append(f"  {'transition':<{width}}  {'firings':>9}  {'done':>9}  {'per tick':>9}")
        for i, name in enumerate(self.transitions):
            tp = self.throughput(i)
            tp_text = f"{tp:.4g}" if tp is not None else "-"
            lines.append(
                f"  {name:<{width}}  {self.firings[i]:>9}  {self.completions[i]:>9}  {tp_text:>9}"
            )
        lines.append(f"  {'place':<{width}}  {'mean':>9}  {'final':>9}")
        for i, name in enumerate(self.places):
            lines.append(
                f"  {name:<{width}}  {self.mean_tokens[i]:>9.4g}  {self.final_marking[i]:>9}"
            )
        return "\n".join(lines)
