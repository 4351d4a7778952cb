"""The straight-line firing code of each transition, for the C back end.

The generated C gives every transition its own start function (and, when it can
be in flight, its own end function) with the arcs written in as constants, so a
firing walks no arc table.  After each change of one place -- its marking, or the
tokens promised to a capacity place by firings in flight -- the transitions whose
enabling depends on that place are re-checked, and only in the direction the
change can move them.  Take ``u`` with a pre or read arc on ``p``: when ``m[p]``
falls, ``u`` can only lose its enabling, and since nothing else that ``u``
depends on changed, it is disabled exactly when ``m[p]`` is now below the arc's
weight -- one comparison, not a full check.  When ``m[p]`` rises, ``u`` can only
gain it: the full check runs only if ``u`` is disabled now.  Inhibitor arcs
turn the directions round; a capacity arc (``u`` puts tokens into a place with
a capacity) depends on ``m[p] + pending[p]``.  A change that can move ``u``
both ways (``u`` has a pre and an inhibitor arc on ``p``) gets the full check.
The rule needs the enabled bitmap to be right before each change, so changes
are applied one place at a time, each followed by its re-checks.

A place with more than :data:`MAX_INLINE_DEPENDENTS` dependents is re-checked
through the generic table walk (``touch``) instead, which keeps the generated
code linear in the size of the net.

:func:`firings` returns one :class:`CFiring` a transition: the C expressions
and constants the template ``net.c.j2`` prints; the template does no arithmetic.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("r"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1}); _ = b.transition("U", pre={"B": 2})
>>> f = firings(b.build(), "uint8_t", 255, {0: 0, 1: 1})
>>> f[0].enabled_expr, f[1].enabled_expr
('(uint32_t)s->m[0] >= 1U', '(uint32_t)s->m[1] >= 2U')
>>> [(r.how, r.bit.transition, r.cond) for r in f[0].consume[0].rechecks]
[('disable', 0, '(uint32_t)s->m[0] < 1U')]
>>> [(r.how, r.bit.transition) for r in f[0].produce_now[0].rechecks]
[('enable', 1)]
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from pnl.compiler.c_text import comment_text
from pnl.ir import Arcs, Net, TimingKind, Transition

MAX_INLINE_DEPENDENTS = 16
CAL_BUCKETS = 32  # must match the calendar of net.c.j2


@dataclass(frozen=True, slots=True)
class CBit:
    """Where transition ``transition``'s enabled bit sits (by rank)."""

    transition: int
    name: str  # for the comment
    word: int
    mask: str  # C literal


@dataclass(frozen=True, slots=True)
class CRecheck:
    """A re-check after one place changed.

    ``how`` is ``off`` (the bit is cleared), ``disable`` (cleared when ``cond``
    holds), ``enable``
    (if the bit is clear, ``cond`` -- the full enabling -- is evaluated and the
    bit set when it holds) or ``full`` (the bit becomes ``cond``).
    """

    how: str
    bit: CBit
    cond: str


@dataclass(frozen=True, slots=True)
class CChange:
    """One place changed by ``weight`` tokens, then its re-checks."""

    place: int
    comment: str
    weight: int
    capacity: bool  # the place has a capacity (pending[] is kept for it)
    overflow_above: int | None  # produce: m[p] above this overflows; None: always overflows
    touch: bool  # too many dependents: the generic table-driven re-check
    rechecks: tuple[CRecheck, ...]


@dataclass(frozen=True, slots=True)
class CFiring:
    """The straight-line code of one transition."""

    index: int
    enabled_expr: str
    consume: tuple[CChange, ...]
    promise: tuple[CChange, ...]  # pending[] += w at a timed start (capacity places)
    produce_now: tuple[CChange, ...]  # produced at once (immediate, or a zero draw)
    produce_end: tuple[CChange, ...]  # produced at the end of a timed firing
    delay: str  # "immediate" | "fixed" | "exponential" | "uniform"
    fixed_delay: int
    may_now: bool  # the start can produce at once
    may_fly: bool  # the start can put the firing in flight
    short: bool  # every delay drawn is below CAL_BUCKETS (the calendar, never the heap)


# How one change moves a place's quantities: (marking, marking + pending).
_CONSUME = (-1, -1)
_PROMISE = (0, +1)
_PRODUCE_NOW = (+1, +1)
_PRODUCE_END = (+1, 0)  # pending[p] -= w and m[p] += w


class _Conditions:
    """The C conditions of one net: each arc as an enabling conjunct and its negation."""

    def __init__(self, net: Net, token_type: str, token_max: int) -> None:
        self.net = net
        self.token_max = token_max
        self.wide = token_type in ("uint32_t", "uint64_t")

    def m(self, p: int) -> str:
        return f"(uint32_t)s->m[{p}]"

    def total(self, p: int) -> str:
        cast = "(uint64_t)" if self.wide else "(uint32_t)"
        return f"{cast}s->m[{p}] + s->pending[{p}]"

    def needs(self, t: Transition) -> dict[int, int]:
        """Place -> tokens ``t`` needs there (pre and read arcs together)."""
        need: dict[int, int] = {}
        for p, w in (*t.pre, *t.read):
            need[p] = max(need.get(p, 0), w)
        return need

    def inhibits(self, t: Transition) -> dict[int, int]:
        """Place -> inhibitor weight, for those that can matter (weight <= TOKEN_MAX)."""
        return {p: w for p, w in t.inhibit if w <= self.token_max}

    def cap_room(self, t: Transition) -> dict[int, int]:
        """Capacity place -> the largest m + pending that still lets ``t`` start.

        Only places where the limit can bind (below 2 * TOKEN_MAX) are listed; a
        negative limit means ``t`` can never start.
        """
        pre = dict(t.pre)
        out: dict[int, int] = {}
        for p, w in t.post:
            cap = self.net.places[p].capacity
            if cap is None:
                continue
            room = cap + pre.get(p, 0) - w
            if room < 2 * self.token_max:
                out[p] = room
        return out

    def never(self, t: Transition) -> bool:
        """``t`` can never be enabled (an arc asks for more than the type can hold)."""
        return any(w > self.token_max for w in self.needs(t).values()) or any(
            k < 0 for k in self.cap_room(t).values()
        )

    def enabled_expr(self, t: Transition, has: tuple[int, int] = (-1, 0)) -> str:
        """The C enabling of ``t``; ``has = (p, k)``: ``m[p] >= k`` is known (not tested)."""
        if self.never(t) or self.inhibits(t).get(has[0], has[1] + 1) <= has[1]:
            return "false"
        terms = [
            f"{self.m(p)} >= {w}U"
            for p, w in sorted(self.needs(t).items())
            if not (p == has[0] and w <= has[1])
        ]
        terms += [f"{self.m(p)} < {w}U" for p, w in sorted(self.inhibits(t).items())]
        terms += [
            f"{self.total(p)} == 0U" if k == 0 else f"{self.total(p)} <= {k}U"
            for p, k in sorted(self.cap_room(t).items())
        ]
        return " && ".join(terms) if terms else "true"


def _effects(
    c: _Conditions, u: Transition, p: int, w: int, move: tuple[int, int]
) -> list[tuple[str, str]]:
    """How a change ``move`` of place ``p`` by ``w`` can move ``u``: (direction, disabling
    condition; ``true`` when it is sure)."""
    dm, dtotal = move
    out: list[tuple[str, str]] = []
    need = c.needs(u).get(p)
    if need is not None and dm != 0:
        out.append(("disable", f"{c.m(p)} < {need}U") if dm < 0 else ("enable", ""))
    inh = c.inhibits(u).get(p)
    if inh is not None and dm != 0:
        sure = "true" if w >= inh else f"{c.m(p)} >= {inh}U"  # m[p] >= w is known after +w
        out.append(("disable", sure) if dm > 0 else ("enable", ""))
    room = c.cap_room(u).get(p)
    if room is not None and dtotal != 0:
        over = f"{c.total(p)} != 0U" if room == 0 else f"{c.total(p)} > {room}U"
        out.append(("disable", over) if dtotal > 0 else ("enable", ""))
    return out


def _rechecks(
    c: _Conditions,
    deps: list[list[int]],
    bits: list[CBit],
    p: int,
    w: int,
    move: tuple[int, int],
) -> tuple[bool, tuple[CRecheck, ...]]:
    """The re-checks after place ``p`` changed by ``w`` as ``move`` says; or (True, ()): touch."""
    if len(deps[p]) > MAX_INLINE_DEPENDENTS:
        return True, ()
    # after m[p] += w, m[p] >= w is known
    has = (p, w) if move[0] > 0 else (-1, 0)
    out = []
    for ui in deps[p]:
        u = c.net.transitions[ui]
        eff = _effects(c, u, p, w, move)
        if not eff:
            continue
        ways = {d for d, _ in eff}
        conds = [cond for _, cond in eff]
        full = c.enabled_expr(u, has)
        if ways == {"disable"}:
            if "true" in conds:
                out.append(CRecheck("off", bits[ui], ""))
            else:
                out.append(CRecheck("disable", bits[ui], " || ".join(conds)))
        elif full == "false":
            out.append(CRecheck("off", bits[ui], ""))
        elif ways == {"enable"}:
            out.append(CRecheck("enable", bits[ui], full))
        else:
            out.append(CRecheck("full", bits[ui], full))
    return False, tuple(out)


def _changes(
    c: _Conditions, deps: list[list[int]], bits: list[CBit], arcs: Arcs, move: tuple[int, int]
) -> tuple[CChange, ...]:
    """The changes of ``arcs`` (place, weight), each with its re-checks."""
    res = []
    for p, w in arcs:
        place = c.net.places[p]
        touch, checks = _rechecks(c, deps, bits, p, w, move)
        limit = c.token_max - w if w <= c.token_max else None
        cap = place.capacity is not None
        res.append(CChange(p, comment_text(place.name), w, cap, limit, touch, checks))
    return tuple(res)


def firings(
    net: Net, token_type: str, token_max: int, rank: Mapping[int, int]
) -> tuple[CFiring, ...]:
    """The straight-line code of every transition of ``net``.

    ``token_type``/``token_max`` are the marking's C type and its largest value,
    ``rank[t]`` the position of transition ``t`` in the enabled bitmap.
    """
    c = _Conditions(net, token_type, token_max)
    # dependents: only transitions that can ever be enabled, each place's in index order
    deps: list[list[int]] = [[] for _ in net.places]
    for t in net.transitions:
        if c.never(t):
            continue
        touched = set(c.needs(t)) | set(c.inhibits(t)) | set(c.cap_room(t))
        for q in sorted(touched):
            deps[q].append(t.index)
    bits = [
        CBit(t.index, comment_text(t.name), r >> 5, f"0x{1 << (r & 31):08X}U")
        for t in net.transitions
        for r in (rank[t.index],)
    ]
    out = []
    for t in net.transitions:
        tm = t.timing
        kind = tm.kind
        if kind is TimingKind.IMMEDIATE or (kind is TimingKind.FIXED and tm.delay == 0):
            delay, may_now, may_fly, short = "immediate", True, False, True
        elif kind is TimingKind.FIXED:
            delay, may_now, may_fly, short = "fixed", False, True, tm.delay < CAL_BUCKETS
        elif kind is TimingKind.EXPONENTIAL:
            delay, may_now, may_fly, short = "exponential", tm.delay == 0, True, False
        else:
            delay, may_now, may_fly = "uniform", tm.low == 0, tm.high > 0
            short = tm.high < CAL_BUCKETS
        capacity_post = tuple((p, w) for p, w in t.post if net.places[p].capacity is not None)
        out.append(
            CFiring(
                index=t.index,
                enabled_expr=c.enabled_expr(t),
                consume=_changes(c, deps, bits, t.pre, _CONSUME),
                promise=_changes(c, deps, bits, capacity_post, _PROMISE) if may_fly else (),
                produce_now=_changes(c, deps, bits, t.post, _PRODUCE_NOW) if may_now else (),
                produce_end=_changes(c, deps, bits, t.post, _PRODUCE_END) if may_fly else (),
                delay=delay,
                fixed_delay=tm.delay if kind is TimingKind.FIXED else 0,
                may_now=may_now,
                may_fly=may_fly,
                short=short,
            )
        )
    return tuple(out)
