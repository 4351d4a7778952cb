"""The untimed abstraction the verifier explores.

:func:`abstract` turns a model :class:`~pnl.ir.Net` into an :class:`Abstraction`: a flat,
untimed P/T net (with inhibitor and read arcs and capacities) whose runs include every run of
the timed, prioritised, host-connected model.  A ``holds`` verdict on it is therefore sound
for the model; ``docs/verify.md`` gives the argument.

* an immediate transition ``T`` fires atomically (:func:`pnl.firing.fire`); step name ``T``;
* a timed transition ``T`` becomes ``T:start`` (consumes ``pre``, puts a token into the hidden
  place ``T:busy``, checks capacities as :func:`pnl.firing.is_enabled` does, without the
  pending tokens, which only loosens the check) and ``T:finish`` (consumes ``T:busy``,
  produces ``post``, no capacity check: the runtime delivers regardless);
* a host guard is "may be true or false": the transition may fire whenever it is enabled;
* priorities are ignored (every enabled transition may fire);
* a host INPUT place ``P`` gets a move ``host:fill:P`` (+1 token), bounded by the place's
  capacity if it has one, else saturating at the largest weight that reads it when no arc
  consumes from it, else unbounded;  a host OUTPUT place gets ``host:drain:P`` (-1 token).

The abstraction is *exact* (its runs are the model's runs) when the model has no timed
transition, no guard, no host place and a single priority level.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> a = abstract(b.build())
>>> a.exact, [t.name for t in a.net.transitions]
(True, ['T'])
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from pnl.build import NetBuilder
from pnl.ir import HostRole, Net


class StepKind(enum.Enum):
    FIRE = "fire"  # atomic firing of an immediate transition (or of any transition, untimed)
    START = "start"
    FINISH = "finish"
    FILL = "fill"  # the host adds a token to an INPUT place
    DRAIN = "drain"  # the host removes a token from an OUTPUT place


@dataclass(frozen=True)
class Abstraction:
    """The explored net and how its transitions map back to the model."""

    model: Net
    net: Net  # untimed; its first len(model.places) places are the model's places
    kinds: tuple[StepKind, ...]  # per abstract transition
    source: tuple[int, ...]  # model transition index (or host place index for FILL/DRAIN)
    uncapped: frozenset[int]  # abstract transitions that skip the capacity check
    guarded: frozenset[int]  # abstract transitions whose firing depends on a host guard
    exact: bool
    inexact_reasons: tuple[str, ...]
    host_places: frozenset[int]  # model places the host writes (bounds are host-controlled)

    @property
    def n_model_places(self) -> int:
        return len(self.model.places)

    def is_net_move(self, t: int) -> bool:
        """True for moves of the net itself (not the host's)."""
        return self.kinds[t] in (StepKind.FIRE, StepKind.START, StepKind.FINISH)


def abstract(model: Net, untimed: bool = False) -> Abstraction:
    """Build the abstraction of ``model``.

    ``untimed=True`` reads every transition as atomic (the plain untimed semantics of
    :func:`pnl.firing.fire`), which is exact for the untimed net but not sound for timed runs.
    """
    b = NetBuilder(model.name, model.origin)
    for p in model.places:
        b.place(p.name, p.initial, p.capacity, p.host, p.origin)
    kinds: list[StepKind] = []
    source: list[int] = []
    uncapped: set[int] = set()
    guarded: set[int] = set()
    reasons: list[str] = []
    names = model.place_names

    def arcs(a: tuple[tuple[int, int], ...]) -> dict[str, int]:
        return {names[p]: w for p, w in a}

    timed = [t for t in model.transitions if not t.timing.is_immediate]
    if timed and not untimed:
        reasons.append(f"{len(timed)} timed transition(s) split into start/finish")
    elif timed:
        reasons.append(f"{len(timed)} timed transition(s) read as atomic (--untimed)")
    if len({t.priority for t in model.transitions}) > 1:
        reasons.append("priorities are ignored (every enabled transition may fire)")
    if any(t.guard is not None for t in model.transitions):
        reasons.append("host guards are read as 'may be true or false'")

    for t in model.transitions:
        if t.timing.is_immediate or untimed:
            ix = b.transition(
                t.name, arcs(t.pre), arcs(t.post), arcs(t.inhibit), arcs(t.read), origin=t.origin
            )
            kinds.append(StepKind.FIRE)
            source.append(t.index)
            if t.guard is not None:
                guarded.add(ix)
            continue
        busy = f"{t.name}:busy"
        b.place(busy)
        ix = b.transition(
            f"{t.name}:start",
            arcs(t.pre),
            {busy: 1},
            arcs(t.inhibit),
            arcs(t.read),
            origin=t.origin,
        )
        kinds.append(StepKind.START)
        source.append(t.index)
        if t.guard is not None:
            guarded.add(ix)
        ix2 = b.transition(f"{t.name}:finish", {busy: 1}, arcs(t.post), origin=t.origin)
        kinds.append(StepKind.FINISH)
        source.append(t.index)
        uncapped.add(ix2)

    host_places: set[int] = set()
    for p in model.places:
        if p.host is HostRole.INPUT:
            host_places.add(p.index)
            consumed = any(any(q == p.index for q, _ in t.pre) for t in model.transitions)
            limit: int | None = p.capacity
            if limit is None and not consumed:
                ws = [
                    w for t in model.transitions for q, w in (*t.inhibit, *t.read) if q == p.index
                ]
                limit = max(ws, default=1)
            inhibit = {p.name: limit} if limit is not None else {}
            ix = b.transition(f"host:fill:{p.name}", post={p.name: 1}, inhibit=inhibit)
            kinds.append(StepKind.FILL)
            source.append(p.index)
            uncapped.add(ix)
            reasons.append(f"host input place {p.name} may receive tokens at any time")
        elif p.host is HostRole.OUTPUT:
            host_places.add(p.index)
            b.transition(f"host:drain:{p.name}", pre={p.name: 1})
            kinds.append(StepKind.DRAIN)
            source.append(p.index)
            reasons.append(f"host output place {p.name} may be drained at any time")

    net = b.build()
    if untimed:  # the untimed semantics itself ignores timing and priorities
        reasons = [r for r in reasons if "atomic" not in r and "priorities" not in r]
    return Abstraction(
        model=model,
        net=net,
        kinds=tuple(kinds),
        source=tuple(source),
        uncapped=frozenset(uncapped),
        guarded=frozenset(guarded),
        exact=not reasons,
        inexact_reasons=tuple(reasons),
        host_places=frozenset(host_places),
    )
