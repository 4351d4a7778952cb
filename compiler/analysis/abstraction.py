"""The untimed abstraction the verifier explores.

:func:`abstract` turns a model :class:`~pnl.ir.Net` into an :class:`Abstraction`: a flat,
untimed P/T net (with inhibitor and read arcs and capacities) whose runs include every run of
the timed, prioritised, host-connected model.  A ``holds`` verdict on it is therefore sound
for the model; ``docs/verify.md`` gives the argument.

* an immediate transition ``T`` fires atomically (:func:`pnl.firing.fire`); step name ``T``;
* a timed transition ``T`` becomes ``T:start`` (consumes ``pre``, puts a token into the hidden
  place ``T:busy``) and ``T:finish`` (consumes ``T:busy``, produces ``post``, no capacity
  check: the runtime delivers regardless);
* a place ``P`` with a capacity ``c`` that a timed transition feeds gets a hidden complement
  place ``P:room`` holding ``c - m[P] - pending[P]`` (``pending``: the tokens that the
  transitions in progress will deliver to ``P``).  Every step takes from ``P:room`` what it
  adds to ``m[P] + pending[P]`` and gives back what it removes, so the capacity check of
  :func:`pnl.firing.is_enabled` *with* the pending tokens is an ordinary input arc on
  ``P:room``: ``T:start`` is enabled in the abstraction exactly when ``T`` may start in the
  model (timing, priorities and guards aside);
* a host guard is "may be true or false": the transition may fire whenever it is enabled;
* priorities are ignored (every enabled transition may fire);
* a host INPUT place ``P`` gets a move ``host:fill:P`` (+1 token), bounded by the place's
  capacity if it has one, else saturating at the largest weight that reads it when no arc
  consumes from it, else unbounded;
* a host OUTPUT place gets ``host:drain:P`` (-1 token), unless the net only ever fills it
  (no arc of the model takes, reads or inhibits on it, it has no capacity, and the caller
  does not name it in ``observed``): such a place cannot influence the net, so the
  abstraction drops every arc into it and it keeps its initial marking (``untracked``); its
  bound is host-controlled.  This keeps an output counter from making the abstraction
  unbounded.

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
from pnl.ir import Arcs, HostRole, Net, Place, Transition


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
    untracked: frozenset[int] = frozenset()  # model places kept at their initial marking
    rooms: tuple[tuple[int, int], ...] = ()  # (model place, its P:room place) pairs

    @property
    def n_model_places(self) -> int:
        return len(self.model.places)

    def is_net_move(self, t: int) -> bool:
        """True for moves of the net itself (not the host's)."""
        return self.kinds[t] in (StepKind.FIRE, StepKind.START, StepKind.FINISH)


def untracked_places(model: Net, observed: frozenset[int] = frozenset()) -> frozenset[int]:
    """Host OUTPUT places the net only fills: no arc takes, reads or inhibits on them, no
    capacity, not in ``observed``.  Nothing the net does depends on their marking."""
    read = {p for t in model.transitions for p, _ in (*t.pre, *t.read, *t.inhibit)}
    return frozenset(
        p.index
        for p in model.places
        if p.host is HostRole.OUTPUT
        and p.capacity is None
        and p.index not in read
        and p.index not in observed
    )


def abstract(
    model: Net, untimed: bool = False, observed: frozenset[int] | None = None
) -> Abstraction:
    """Build the abstraction of ``model``.

    ``untimed=True`` reads every transition as atomic (the plain untimed semantics of
    :func:`pnl.firing.fire`), which is exact for the untimed net but not sound for timed runs.
    ``observed`` names the model places that properties or queries read; ``None`` (the
    default) observes every place, so no place is left untracked.
    """
    all_places = frozenset(range(len(model.places)))
    untracked = untracked_places(model, all_places if observed is None else observed)
    steps = _Steps(model, untimed, untracked)
    for t in model.transitions:
        if t.timing.is_immediate or untimed:
            steps.fire(t)
        else:
            steps.start_finish(t)
    fills: list[str] = []
    drains: list[str] = []
    for p in model.places:
        if p.host is HostRole.INPUT:
            fills.append(steps.fill(p))
        elif p.host is HostRole.OUTPUT and p.index not in untracked:
            drains.append(steps.drain(p))
    reasons = _reasons(model, untimed, fills, drains)
    net = steps.b.build()
    return Abstraction(
        model=model,
        net=net,
        kinds=tuple(steps.kinds),
        source=tuple(steps.source),
        uncapped=frozenset(steps.uncapped),
        guarded=frozenset(steps.guarded),
        exact=not reasons,
        inexact_reasons=tuple(reasons),
        host_places=frozenset(p.index for p in model.places if p.host is not HostRole.NONE),
        untracked=untracked,
        rooms=tuple((p, net.place_names.index(r)) for p, r in steps.room_of.items()),
    )


def _reasons(model: Net, untimed: bool, fills: list[str], drains: list[str]) -> list[str]:
    """Why the abstraction is not exact, given the host places filled and drained by name
    (the untimed semantics itself ignores timing and priorities)."""
    reasons = _model_reasons(model, untimed) + _host_reasons(fills, drains)
    if untimed:
        reasons = [r for r in reasons if "atomic" not in r and "priorities" not in r]
    return reasons


def _model_reasons(model: Net, untimed: bool) -> list[str]:
    """Why the abstraction of the net's own transitions is not exact."""
    reasons: list[str] = []
    n_timed = sum(1 for t in model.transitions if not t.timing.is_immediate)
    if n_timed and not untimed:
        reasons.append(
            f"{_count(n_timed, 'timed transition')} split into start and finish, "
            "their durations forgotten"
        )
    elif n_timed:
        reasons.append(f"{_count(n_timed, 'timed transition')} read as atomic (--untimed)")
    if len({t.priority for t in model.transitions}) > 1:
        reasons.append("priorities are ignored (every enabled transition may fire)")
    if any(t.guard is not None for t in model.transitions):
        reasons.append("host guards are read as 'may be true or false'")
    return reasons


def _host_reasons(fills: list[str], drains: list[str]) -> list[str]:
    """The host moves the abstraction adds (by place name)."""
    reasons: list[str] = []
    if fills:
        reasons.append(
            f"the host may put tokens into {_names('host input place', fills)} at any time"
        )
    if drains:
        reasons.append(
            f"the host may take tokens from {_names('host output place', drains)} at any time"
        )
    return reasons


def _fill_limit(model: Net, p: Place) -> int | None:
    """How far ``host:fill:P`` may fill host input place ``p``: its capacity; else, when no
    arc consumes from it, the largest weight that reads or inhibits on it (default 1);
    else no limit."""
    if p.capacity is not None:
        return p.capacity
    if any(any(q == p.index for q, _ in t.pre) for t in model.transitions):
        return None
    ws = [w for t in model.transitions for q, w in (*t.inhibit, *t.read) if q == p.index]
    return max(ws, default=1)


class _Steps:
    """The abstract net as it is built: the model's places (and the ``P:room`` places of
    the capped places timed transitions feed) first, then the steps one after the other,
    each with its kind, its source and whether it skips the capacity check or is guarded."""

    def __init__(self, model: Net, untimed: bool, untracked: frozenset[int]) -> None:
        self.model = model
        self.b = NetBuilder(model.name, model.origin)
        for p in model.places:
            self.b.place(p.name, p.initial, p.capacity, p.host, p.origin)
        self.names = model.place_names
        self.untracked = untracked
        self.kinds: list[StepKind] = []
        self.source: list[int] = []
        self.uncapped: set[int] = set()
        self.guarded: set[int] = set()
        timed = [t for t in model.transitions if not t.timing.is_immediate]
        fed_by_timed = set() if untimed else {p for t in timed for p, _ in t.post}
        self.room_of: dict[int, str] = {}
        for p in model.places:
            if p.capacity is not None and p.index in fed_by_timed:
                self.room_of[p.index] = f"{p.name}:room"
                self.b.place(self.room_of[p.index], max(0, p.capacity - p.initial))

    def _arcs(self, a: Arcs) -> dict[str, int]:
        return {self.names[p]: w for p, w in a if p not in self.untracked}

    def _with_room(
        self, pre: dict[str, int], post: dict[str, int], t_pre: Arcs, t_post: Arcs
    ) -> tuple[dict[str, int], dict[str, int]]:
        """Add the ``P:room`` arcs of a step that changes ``m[P] + pending[P]`` by
        ``t_post(P) - t_pre(P)``.  The firing rule checks a capacity only when the
        transition outputs to the place, which is the only case with a positive change."""
        pre, post = dict(pre), dict(post)
        for p, room in self.room_of.items():
            delta = sum(w for q, w in t_post if q == p) - sum(w for q, w in t_pre if q == p)
            if delta > 0:
                pre[room] = delta
            elif delta < 0:
                post[room] = -delta
        return pre, post

    def _add(self, ix: int, kind: StepKind, source: int) -> int:
        self.kinds.append(kind)
        self.source.append(source)
        return ix

    def fire(self, t: Transition) -> None:
        """``t`` as one atomic step ``T``."""
        pre, post = self._with_room(self._arcs(t.pre), self._arcs(t.post), t.pre, t.post)
        inhibit, read = self._arcs(t.inhibit), self._arcs(t.read)
        ix = self.b.transition(t.name, pre, post, inhibit, read, origin=t.origin)
        self._add(ix, StepKind.FIRE, t.index)
        if t.guard is not None:
            self.guarded.add(ix)

    def start_finish(self, t: Transition) -> None:
        """Timed ``t`` as ``T:start`` (into ``T:busy``) and ``T:finish`` (uncapped)."""
        busy = f"{t.name}:busy"
        self.b.place(busy)
        pre, post = self._with_room(self._arcs(t.pre), {busy: 1}, t.pre, t.post)
        inhibit, read = self._arcs(t.inhibit), self._arcs(t.read)
        ix = self.b.transition(f"{t.name}:start", pre, post, inhibit, read, origin=t.origin)
        self._add(ix, StepKind.START, t.index)
        if t.guard is not None:
            self.guarded.add(ix)
        ix2 = self.b.transition(f"{t.name}:finish", {busy: 1}, self._arcs(t.post), origin=t.origin)
        self.uncapped.add(self._add(ix2, StepKind.FINISH, t.index))

    def fill(self, p: Place) -> str:
        """``host:fill:P`` for host input place ``p`` (uncapped: the inhibitor arc of
        :func:`_fill_limit` bounds it); returns the place's name."""
        limit = _fill_limit(self.model, p)
        inhibit = {p.name: limit} if limit is not None else {}
        fill_pre = {self.room_of[p.index]: 1} if p.index in self.room_of else {}
        ix = self.b.transition(
            f"host:fill:{p.name}", pre=fill_pre, post={p.name: 1}, inhibit=inhibit
        )
        self.uncapped.add(self._add(ix, StepKind.FILL, p.index))
        return p.name

    def drain(self, p: Place) -> str:
        """``host:drain:P`` for host output place ``p``; returns the place's name."""
        drain_post = {self.room_of[p.index]: 1} if p.index in self.room_of else {}
        ix = self.b.transition(f"host:drain:{p.name}", pre={p.name: 1}, post=drain_post)
        self._add(ix, StepKind.DRAIN, p.index)
        return p.name


def _count(n: int, noun: str) -> str:
    """``1 timed transition``, ``3 timed transitions``."""
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _names(noun: str, names: list[str], shown: int = 4) -> str:
    """``host input place A``, ``host input places A, B and C``, ``... and 5 more``: whole
    names, never cut."""
    if len(names) == 1:
        return f"{noun} {names[0]}"
    head = names[:shown] if len(names) > shown else names[:-1]
    rest = len(names) - len(head)
    tail = names[-1] if rest == 1 else f"{rest} more"
    return f"{noun}s {', '.join(head)} and {tail}"
