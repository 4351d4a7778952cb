"""A generated command-line driver for the generated C: run a net, print its trace.

:func:`generate_driver` returns ``<prefix>_driver.c``, a ``main`` that runs the
controller the way :meth:`pnl.runtime.simulator.Simulator.run` does
(``until`` / ``max_firings``, seed and policy from the command line) and
prints the JSON Lines trace of ``docs/runtime.md`` section 4, byte for byte.
This is how the differential tests compare the C with the interpreter, and a
quick way to run a model in C.

Its host protocol is fixed and small: a guard whose first argument is an
integer ``k`` (else ``k = 0``) holds when ``firings + k`` is even; an action
whose first argument is an integer ``p``, the index of a ``host in`` place,
injects one token there (other actions do nothing); a *schedule* of
``(time, "inject" | "take", place, count)`` entries is applied at the first
instant at or after each time (the driver wakes the net at those times).  An
inject that would exceed the place's capacity is skipped (``E_CAPACITY``).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("blink"); _ = b.place("ON", 1); _ = b.transition("T", pre={"ON": 1})
>>> "int main(" in generate_driver(b.build())
True
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass

from pnl.compiler.c.c_text import c_string
from pnl.compiler.c.cgen import _environment
from pnl.compiler.c.cview import CView, build_view
from pnl.ir import HostRole, Net


@dataclass(frozen=True, slots=True)
class SchedEntry:
    time: int
    is_take: int
    place: int
    count: int


@dataclass(frozen=True)
class DriverView:
    file_base: str
    schedule: tuple[SchedEntry, ...]
    net_json: str
    fire_tail: tuple[str, ...]
    trans_json: tuple[str, ...]
    consumed_tail: tuple[str, ...]
    produced_tail: tuple[str, ...]
    place_json: tuple[str, ...]
    place_is_input: tuple[int, ...]

    @property
    def n_sched1(self) -> int:
        return max(1, len(self.schedule))


def _j(value: object) -> str:
    return json.dumps(value, separators=(",", ":"))


def _arcs(net: Net, arcs: Sequence[tuple[int, int]]) -> str:
    return _j({net.places[p].name: w for p, w in arcs})


def driver_view(
    net: Net, view: CView, schedule: Sequence[tuple[int, str, int, int]] = ()
) -> DriverView:
    """The driver's tables; ``schedule`` entries are ``(time, "inject"|"take", place, n)``."""
    entries = []
    for time, what, place, count in schedule:
        role = net.places[place].host
        want = HostRole.OUTPUT if what == "take" else HostRole.INPUT
        if what not in ("inject", "take") or role is not want or count < 1 or time < 0:
            raise ValueError(f"bad schedule entry {(time, what, place, count)!r}")
        entries.append(SchedEntry(time, int(what == "take"), place, count))
    ts = net.transitions
    names = [_j(t.name) for t in ts]
    return DriverView(
        file_base=view.file_base,
        schedule=tuple(entries),
        net_json=c_string(_j(net.name)),
        fire_tail=tuple(
            c_string(
                f'"transition":{n},"consumed":{_arcs(net, t.pre)},"produced":{_arcs(net, t.post)}'
            )
            for n, t in zip(names, ts, strict=True)
        )
        or ('""',),
        trans_json=tuple(c_string(f'"transition":{n}') for n in names) or ('""',),
        consumed_tail=tuple(c_string(f'"consumed":{_arcs(net, t.pre)}') for t in ts) or ('""',),
        produced_tail=tuple(
            c_string(f'"transition":{n},"produced":{_arcs(net, t.post)}')
            for n, t in zip(names, ts, strict=True)
        )
        or ('""',),
        place_json=tuple(c_string(_j(p.name)) for p in net.places) or ('""',),
        place_is_input=tuple(int(p.host is HostRole.INPUT) for p in net.places) or (0,),
    )


def generate_driver(
    net: Net,
    prefix: str | None = None,
    schedule: Sequence[tuple[int, str, int, int]] = (),
    max_inflight: int | None = None,
) -> str:
    """The text of ``<prefix>_driver.c`` for ``net`` (use with :func:`generate_c`'s files)."""
    view = build_view(net, prefix, None, max_inflight)
    d = driver_view(net, view, schedule)
    text: str = _environment().get_template("driver.c.j2").render(v=view, d=d)
    return text
