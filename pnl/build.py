"""Build a :class:`~pnl.ir.Net` from Python, without the language.

Used by importers (PNML), generators of random nets in tests, and benchmarks.
Places and transitions get indices in the order they are added; repeated arcs
between the same place and transition are merged by adding their weights.

>>> b = NetBuilder("pc")
>>> b.place("buf", capacity=2)
0
>>> b.transition("produce", post={"buf": 1})
0
>>> b.transition("consume", pre={"buf": 1}, inhibit={"stop": 1})
Traceback (most recent call last):
...
KeyError: "unknown place 'stop'"
>>> net = b.build()
>>> [t.name for t in net.transitions]
['produce']
"""

from __future__ import annotations

from collections.abc import Mapping

from pnl.ir import (
    IMMEDIATE,
    Arcs,
    Final,
    HostCall,
    HostRole,
    Instance,
    Net,
    Place,
    Property,
    Timing,
    Transition,
)
from pnl.span import NO_SPAN, Span


def _split(name: str) -> tuple[tuple[str, ...], str]:
    parts = name.split(".")
    return tuple(parts[:-1]), parts[-1]


class NetBuilder:
    """Accumulates places and transitions; :meth:`build` returns the immutable ``Net``."""

    def __init__(self, name: str, origin: Span = NO_SPAN) -> None:
        self.name = name
        self.origin = origin
        self.places: list[Place] = []
        self.transitions: list[Transition] = []
        self.properties: list[Property] = []
        self.finals: list[Final] = []
        self.instances: list[Instance] = []
        self._pix: dict[str, int] = {}
        self._tnames: set[str] = set()

    def place(
        self,
        name: str,
        initial: int = 0,
        capacity: int | None = None,
        host: HostRole = HostRole.NONE,
        origin: Span = NO_SPAN,
    ) -> int:
        """Add a place; returns its index."""
        if name in self._pix:
            raise ValueError(f"duplicate place {name!r}")
        idx = len(self.places)
        path, local = _split(name)
        self.places.append(Place(idx, name, path, local, initial, capacity, host, origin))
        self._pix[name] = idx
        return idx

    def has_place(self, name: str) -> bool:
        return name in self._pix

    def _arcs(self, arcs: Mapping[str, int] | None) -> Arcs:
        merged: dict[int, int] = {}
        for pname, w in (arcs or {}).items():
            if pname not in self._pix:
                raise KeyError(f"unknown place {pname!r}")
            if w < 1:
                raise ValueError(f"arc weight {w} on {pname!r} must be >= 1")
            ix = self._pix[pname]
            merged[ix] = merged.get(ix, 0) + w
        return tuple(sorted(merged.items()))

    def transition(
        self,
        name: str,
        pre: Mapping[str, int] | None = None,
        post: Mapping[str, int] | None = None,
        inhibit: Mapping[str, int] | None = None,
        read: Mapping[str, int] | None = None,
        timing: Timing = IMMEDIATE,
        priority: int = 0,
        guard: HostCall | None = None,
        action: HostCall | None = None,
        origin: Span = NO_SPAN,
    ) -> int:
        """Add a transition with arcs given as ``{place_name: weight}``; returns its index."""
        if name in self._tnames:
            raise ValueError(f"duplicate transition {name!r}")
        idx = len(self.transitions)
        path, local = _split(name)
        self.transitions.append(
            Transition(
                idx,
                name,
                path,
                local,
                self._arcs(pre),
                self._arcs(post),
                self._arcs(inhibit),
                self._arcs(read),
                timing,
                priority,
                guard,
                action,
                origin,
            )
        )
        self._tnames.add(name)
        return idx

    def build(self) -> Net:
        return Net(
            self.name,
            tuple(self.places),
            tuple(self.transitions),
            tuple(self.properties),
            tuple(self.finals),
            tuple(self.instances),
            self.origin,
        )
