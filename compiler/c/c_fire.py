"""The straight-line firing code of each transition, for the C back end.

The generated C gives every transition its own start function (and, when it can
be in flight, its own end function) with the arcs written in as constants, so a
firing walks no arc table.  Enabling is kept by counting (:mod:`pnl.compiler.c.c_conds`):
after each change of one place quantity -- its marking, or its marking plus the
tokens promised to it by firings in flight (a capacity place) -- the code tests,
for each threshold of a condition on that quantity, whether the change crossed it
(one comparison with constants: after ``m[p] -= 1``, a need of 1 is crossed when
``m[p] == 0``), and only then updates the counts of unmet conditions of the
transitions behind it, setting or clearing an enabled bit when a count reaches or
leaves 0.  A transition with one condition has no count: its bit is set or cleared
at once.  The full enabling test of a transition never runs while firing.

A place with more than :data:`MAX_INLINE_DEPENDENTS` conditions on it is handled by
the generic table walk instead (``rose`` / ``fell``, the same rule over the tables of
:func:`pnl.compiler.c.c_conds.cross_tables`), which keeps the generated code linear in
the size of the net.  When the shaped code of a net is too big for ``auto``, it is
tried again with the walk from :data:`FEW_INLINE_DEPENDENTS` conditions on, before the
net gets the table walk for everything: the walk's dense groups update their counts
without branching on them, so the code shrinks without losing much (Anderson-PT-04:
49 KB of code instead of 284 KB, 1.4 times as fast as the table walk; at 8 for every
net, SharedMemory-PT-000010 would be 15% slower).

:func:`firings` returns one :class:`CFiring` a transition: the C expressions
and constants the template ``fire_inline.c.j2`` prints (it does no arithmetic),
with the numbers written in.  ``shaped=True`` writes the transition's own numbers
(place indices, the ranks of the transitions it affects, fixed delays, capacity
thresholds) as ``P[i]``, read from a constant parameter block, and returns the block
(the transition's own rank comes from the function's argument ``r`` instead):
transitions whose code is then the same text share one function (a *shape*;
the ring of ``bench/bench_c.py`` has one), so a large regular net gets fast code
that still fits in the instruction cache.  Weights stay constants (structure).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("r"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1}); _ = b.transition("U", pre={"B": 2})
>>> f = [x for x, _ in firings(b.build(), "uint8_t", 255, {0: 0, 1: 1})]
>>> [(x.cond, [b.transition for b in x.off]) for x in f[0].consume[0].crossings]
[('(uint32_t)s->m[0U] < 1U', [0])]
>>> [(x.cond, [b.transition for b in x.on]) for x in f[0].produce_now[0].crossings]
[('(uint32_t)s->m[1U] == 2U', [1])]
>>> g, params = firings(b.build(), "uint8_t", 255, {0: 0, 1: 1}, shaped=True)[0]
>>> g.consume[0].crossings[0].cond, params  # index, A, B, U's rank
('(uint32_t)s->m[P[1]] < 1U', (0, 0, 1, 1))
>>> g.consume[0].crossings[0].off[0].mask  # T's own bit: from its rank, the argument r
'((uint32_t)1U << (r & 31U))'
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from pnl.compiler.c.c_conds import Cond, conditions
from pnl.compiler.c.c_text import c_double, comment_text, where
from pnl.firing import rule, zero_time
from pnl.ir import Arcs, Net, TimingKind, Transition

MAX_INLINE_DEPENDENTS = 16
# ``auto`` retries the shaped code with this limit before it gives a net the table walk
# (compiler/c/cview.py): the code shrinks, and the walk's dense groups keep it fast
FEW_INLINE_DEPENDENTS = 8
CAL_BUCKETS = 32  # must match the calendar of net.c.j2


@dataclass(frozen=True, slots=True)
class CBit:
    """Where transition ``transition``'s enabled bit sits (by rank), as C text."""

    transition: int  # -1 in the shaped form (not part of the shape)
    name: str  # for the comment ("" in the shaped form)
    word: str
    mask: str
    shaped: bool  # word and mask are parameters
    n: int = 1  # the bits of mask (inline: several merged into one mask)


@dataclass(frozen=True, slots=True)
class CCount:
    """A counted transition behind a crossed threshold: its count ``unmet[rank]`` falls
    (``sat``: the condition now holds; at 0 the bit is set) or rises (from 0 the bit is
    cleared)."""

    rank: str  # C text of the index into unmet[]
    sat: bool
    bit: CBit


@dataclass(frozen=True, slots=True)
class CCross:
    """One threshold test after a change and what follows when it was crossed: counts,
    and the bits of one-condition transitions set (``on``) or cleared (``off``; in the
    inline form, one mask a bitmap word)."""

    cond: str
    counts: tuple[CCount, ...]
    on: tuple[CBit, ...]
    off: tuple[CBit, ...]


@dataclass(frozen=True, slots=True)
class CWalk:
    """The table walk over the conditions of segment ``seg`` (C text) after it moved."""

    seg: str
    fn: str  # "rose" (the quantity grew) or "fell"


@dataclass(frozen=True, slots=True)
class CChange:
    """One place changed by ``weight`` tokens, then the thresholds it may have crossed."""

    place: str  # C text of the place index
    comment: str
    weight: int
    capacity: bool  # the place has a capacity (pending[] is kept for it)
    overflow_above: int | None  # produce: m[p] above this overflows; None: always overflows
    walks: tuple[CWalk, ...]  # too many conditions on the place: the table walk
    crossings: tuple[CCross, ...]


@dataclass(frozen=True, slots=True)
class CFiring:
    """The code of one transition (hashable: equal firings are one shape)."""

    index: str  # C text of the transition index
    key: str  # C text of its rank: what select returns and the firings in flight hold
    comment: str
    consume: tuple[CChange, ...]
    promise: tuple[CChange, ...]  # pending[] += w at a timed start (capacity places)
    produce_now: tuple[CChange, ...]  # produced at once (immediate, or a zero draw)
    produce_end: tuple[CChange, ...]  # produced at the end of a timed firing
    delay: str  # "immediate" | "fixed" | "exponential" | "uniform"
    fixed_delay: str  # C text
    exp_delay: int  # exponential: delay + floor(Exp(mean))
    mean: str  # C double literal
    low: int  # uniform low .. high
    high: int
    action: str | None  # hook field
    action_args: str  # ", a, b" after h->user
    may_now: bool  # the start can produce at once
    may_fly: bool  # the start can put the firing in flight
    short: bool  # every delay drawn is below CAL_BUCKETS (the calendar, never the heap)


def _merged(bits: list[CBit]) -> tuple[CBit, ...]:
    """Inline bits of one bitmap word as one mask (parameters stay apart)."""
    if any(b.shaped for b in bits):
        return tuple(bits)
    words: dict[str, list[CBit]] = {}
    for b in bits:
        words.setdefault(b.word, []).append(b)
    out = []
    for word, group in words.items():
        mask = 0
        for b in group:
            mask |= int(b.mask.rstrip("U"), 16)
        names = ", ".join(b.name for b in group)
        out.append(CBit(group[0].transition, names, word, f"0x{mask:08X}U", False, len(group)))
    return tuple(out)


def code_weight(f: CFiring) -> int:
    """A measure of the size of ``f``'s code: changes, threshold tests and updates."""
    n = 0
    for ch in (*f.consume, *f.promise, *f.produce_now, *f.produce_end):
        n += 2 + 2 * len(ch.walks)
        for x in ch.crossings:
            n += 1 + 2 * len(x.counts) + len(x.on) + len(x.off)
    return n


class _Values:
    """The numbers of one transition's code: constants, or parameters ``P[i]`` (shaped).

    A parameter is keyed by what it stands for (the place p, the bit of u, ...), so
    the same thing is one parameter and equal numbers of different things are not.
    """

    def __init__(self, shaped: bool, own: int = -1) -> None:
        self.shaped = shaped
        self.own = own  # shaped: the transition whose code it is (its rank is the argument r)
        self.params: list[int] = []
        self.keys: dict[tuple[str, object], int] = {}

    def __call__(self, role: str, entity: object, value: int, text: str) -> str:
        if not self.shaped:
            return text
        key = (role, entity)
        if key not in self.keys:
            self.keys[key] = len(self.params)
            self.params.append(value)
        return f"P[{self.keys[key]}]"

    def comment(self, text: str) -> str:
        return "" if self.shaped else comment_text(text)


# How one change moves a place's quantities: (marking, marking + pending).
_CONSUME = (-1, -1)
_PROMISE = (0, +1)
_PRODUCE_NOW = (+1, +1)
_PRODUCE_END = (+1, 0)  # pending[p] -= w and m[p] += w


class _Conditions:
    """The C text of one net's quantities, thresholds and bits."""

    def __init__(
        self,
        net: Net,
        token_type: str,
        token_max: int,
        rank: Mapping[int, int],
        max_inline: int = MAX_INLINE_DEPENDENTS,
    ) -> None:
        self.net = net
        self.max_inline = max_inline  # more conditions on a place: the table walk
        self.token_max = token_max
        self.rank = rank
        self.wide = token_type in ("uint32_t", "uint64_t")
        self.conds = conditions(net, token_max)
        # on[p]: (transition, condition) for the conditions on place p, in index order
        self.on: list[list[tuple[int, Cond]]] = [[] for _ in net.places]
        for ti, cs in enumerate(self.conds):
            for cond in cs or ():
                self.on[cond.place].append((ti, cond))

    def place(self, vals: _Values, p: int) -> str:
        return vals("place", p, p, f"{p}U")

    def quantity(self, vals: _Values, p: int, total: bool) -> str:
        q = self.place(vals, p)
        if not total:
            return f"(uint32_t)s->m[{q}]"
        cast = "(uint64_t)" if self.wide else "(uint32_t)"
        return f"({cast}s->m[{q}] + s->pending[{q}])"

    def seg(self, vals: _Values, p: int, total: bool) -> str:
        if not vals.shaped:
            return f"{2 * p + int(total)}U"
        return f"2U * {self.place(vals, p)}" + (" + 1U" if total else "")

    def crossed(self, vals: _Values, u: int, cond: Cond, w: int, up: bool) -> str:
        """C: the change by ``w`` (``up``: growth) of ``cond``'s quantity crossed its threshold.

        Up: the new value is in ``k .. k+w-1``; down: in ``k-w .. k-1``.  A capacity's
        threshold is a parameter in the shaped form, so its test stays general there.
        """
        q = self.quantity(vals, cond.place, cond.total)
        k = cond.k
        if cond.total and vals.shaped:
            kt = vals("cross", (u, cond.place), k, f"{k}U")
            return f"({q} - {kt}) < {w}U" if up else f"({kt} - 1U - {q}) < {w}U"
        if up:
            return f"{q} == {k}U" if w == 1 else f"({q} - {k}U) < {w}U"
        if w >= k:  # the old value was at least w >= k
            return f"{q} < {k}U"
        return f"{q} == {k - 1}U" if w == 1 else f"({k - 1}U - {q}) < {w}U"

    def bit(self, vals: _Values, ui: int) -> tuple[str, CBit]:
        """The index of ``ui``'s count (its rank) and its enabled bit, as C text."""
        r = self.rank[ui]
        # with one bitmap word the word is 0 for every transition: a constant, even shaped
        one_word = len(self.net.transitions) <= 32
        if vals.shaped:
            rt = "r" if ui == vals.own else vals("rank", ui, r, f"{r}U")
            word = "0U" if one_word else f"({rt} >> 5)"
            return rt, CBit(-1, "", word, f"((uint32_t)1U << ({rt} & 31U))", True)
        name = vals.comment(self.net.transitions[ui].name)
        return f"{r}U", CBit(ui, name, f"{r >> 5}U", f"0x{1 << (r & 31):08X}U", False)


def _crossings(
    c: _Conditions, vals: _Values, p: int, w: int, move: tuple[int, int]
) -> tuple[tuple[CWalk, ...], tuple[CCross, ...]]:
    """The threshold tests after place ``p`` changed by ``w`` as ``move`` says; or, with too
    many conditions on ``p``, the table walks of the quantities that moved."""
    dm, dtotal = move
    if len(c.on[p]) > c.max_inline:
        moved = [(False, dm)]
        if c.net.places[p].capacity is not None:
            moved.append((True, dtotal))
        return tuple(
            CWalk(c.seg(vals, p, total), "rose" if d > 0 else "fell")
            for total, d in moved
            if d != 0
        ), ()
    # shaped: the transition's own conditions first (its bit is written from r, not a
    # parameter, so where it stood would split shapes); each update only touches its
    # own count and bit, so their order does not change the result
    entries = c.on[p]
    if vals.shaped:
        entries = sorted(entries, key=lambda e: e[0] != vals.own)
    tests: dict[str, tuple[list[CCount], list[CBit], list[CBit]]] = {}
    for ui, cond in entries:
        d = dtotal if cond.total else dm
        if d == 0:
            continue
        up = d > 0
        sat = up != cond.below
        counts, on, off = tests.setdefault(c.crossed(vals, ui, cond, w, up), ([], [], []))
        rt, bit = c.bit(vals, ui)
        cs = c.conds[ui]
        if cs is not None and len(cs) == 1:
            (on if sat else off).append(bit)
        else:
            counts.append(CCount(rt, sat, bit))
    return (), tuple(
        CCross(cond, tuple(counts), _merged(on), _merged(off))
        for cond, (counts, on, off) in tests.items()
    )


def _changes(
    c: _Conditions, vals: _Values, arcs: Arcs, move: tuple[int, int]
) -> tuple[CChange, ...]:
    """The changes of ``arcs`` (place, weight), each with its threshold tests."""
    res = []
    for p, w in arcs:
        place = c.net.places[p]
        walks, crossings = _crossings(c, vals, p, w, move)
        limit = c.token_max - w if w <= c.token_max else None
        cap = place.capacity is not None
        text = c.place(vals, p)
        res.append(CChange(text, vals.comment(place.name), w, cap, limit, walks, crossings))
    return tuple(res)


def fired_arcs(t: Transition) -> tuple[Arcs, Arcs]:
    """The arcs the C code of ``t`` consumes and produces: ``t.pre`` and ``t.post``, except
    for a transition always of zero time and without an action.  That one consumes and
    produces in one go with nothing (no hook) to see what lies between, so only the net
    change of each place is made: a place it gives back what it took from (a self-loop)
    is not touched at all.

    >>> from pnl.build import NetBuilder
    >>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
    >>> _ = b.transition("T", pre={"A": 2, "B": 1}, post={"A": 1, "B": 1})
    >>> fired_arcs(b.build().transitions[0])
    (((0, 1),), ())
    """
    if not zero_time(t.timing) or t.action is not None:
        return t.pre, t.post
    change = rule(t).change
    fall = tuple((p, -d) for p, d in change if d < 0)
    rise = tuple((p, d) for p, d in change if d > 0)
    return fall, rise


def firing(
    c: _Conditions,
    t: Transition,
    action: tuple[str | None, str],
    shaped: bool,
) -> tuple[CFiring, tuple[int, ...]]:
    """The code of transition ``t`` and its parameter block (empty unless ``shaped``)."""
    vals = _Values(shaped, t.index)
    net = c.net
    tm = t.timing
    kind = tm.kind
    if zero_time(tm):
        delay, may_now, may_fly, short = "immediate", True, False, True
    elif kind is TimingKind.FIXED:
        delay, may_now, may_fly, short = "fixed", False, True, tm.delay < CAL_BUCKETS
    elif kind is TimingKind.EXPONENTIAL:
        delay, may_now, may_fly, short = "exponential", tm.delay == 0, True, False
    else:
        delay, may_now, may_fly = "uniform", tm.low == 0, tm.high > 0
        short = tm.high < CAL_BUCKETS
    index = vals("index", t.index, t.index, f"{t.index}U")
    r = c.rank[t.index]
    key = "r" if shaped else index if r == t.index else f"{r}U"
    capacity_post = tuple((p, w) for p, w in t.post if net.places[p].capacity is not None)
    fixed = tm.delay if kind is TimingKind.FIXED else 0
    pre, post = fired_arcs(t)
    f = CFiring(
        index=index,
        key=key,
        comment=vals.comment(f"{t.name} ({where(t.origin)}): {t.timing}, priority {t.priority}"),
        consume=_changes(c, vals, pre, _CONSUME),
        promise=_changes(c, vals, capacity_post, _PROMISE) if may_fly else (),
        produce_now=_changes(c, vals, post, _PRODUCE_NOW) if may_now else (),
        produce_end=_changes(c, vals, t.post, _PRODUCE_END) if may_fly else (),
        delay=delay,
        fixed_delay=vals("delay", t.index, fixed, f"{fixed}U") if delay == "fixed" else "0U",
        exp_delay=tm.delay if kind is TimingKind.EXPONENTIAL else 0,
        mean=c_double(tm.mean),
        low=tm.low,
        high=tm.high,
        action=action[0],
        action_args=action[1],
        may_now=may_now,
        may_fly=may_fly,
        short=short,
    )
    return f, tuple(vals.params)


def firings(
    net: Net,
    token_type: str,
    token_max: int,
    rank: Mapping[int, int],
    shaped: bool = False,
    actions: Mapping[int, tuple[str | None, str]] | None = None,
    max_inline: int = MAX_INLINE_DEPENDENTS,
) -> tuple[tuple[CFiring, tuple[int, ...]], ...]:
    """The code of every transition of ``net`` with its parameter block.

    ``token_type``/``token_max`` are the marking's C type and its largest value,
    ``rank[t]`` the position of transition ``t`` in the enabled bitmap,
    ``actions[t]`` its host action (hook field, ``", args"``) if any; a place with
    more than ``max_inline`` conditions on it goes through the table walk.
    """
    c = _Conditions(net, token_type, token_max, rank, max_inline)
    acts = actions or {}
    return tuple(firing(c, t, acts.get(t.index, (None, "")), shaped) for t in net.transitions)
