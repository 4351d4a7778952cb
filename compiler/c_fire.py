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
through the generic table walk instead (``touch_less`` after a decrease, which
tests only what a decrease can change; ``touch_more``, the full check, after an
increase), which keeps the generated code linear in the size of the net.

:func:`firings` returns one :class:`CFiring` a transition: the C expressions
and constants the template ``fire_inline.c.j2`` prints (it does no arithmetic),
with the numbers written in.  ``shaped=True`` writes the transition's own numbers
(place and transition indices, bitmap words and masks, fixed delays, capacity
room) as ``P[i]``, read from a constant parameter block, and returns the block
(the transition's own bit and rank come from its rank, the function's argument
``r``, instead):
transitions whose code is then the same text share one function (a *shape*;
the ring of ``bench/bench_c.py`` has one), so a large regular net gets fast code
that still fits in the instruction cache.  Weights stay constants (structure).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("r"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1}); _ = b.transition("U", pre={"B": 2})
>>> f = [x for x, _ in firings(b.build(), "uint8_t", 255, {0: 0, 1: 1})]
>>> [(r.how, r.bit.transition, r.cond) for r in f[0].consume[0].rechecks]
[('disable', 0, '(uint32_t)s->m[0U] < 1U')]
>>> [(r.how, r.bit.transition) for r in f[0].produce_now[0].rechecks]
[('enable', 1)]
>>> g, params = firings(b.build(), "uint8_t", 255, {0: 0, 1: 1}, shaped=True)[0]
>>> g.consume[0].rechecks[0].cond, params  # index, A, U's mask, B (one word: 0)
('(uint32_t)s->m[P[1]] < 1U', (0, 0, 2, 1))
>>> g.consume[0].rechecks[0].bit.mask  # T's own bit: from its rank, the argument r
'((uint32_t)1U << (r & 31U))'
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from pnl.compiler.c_text import c_double, comment_text, where
from pnl.ir import Arcs, Net, TimingKind, Transition

MAX_INLINE_DEPENDENTS = 16
CAL_BUCKETS = 32  # must match the calendar of net.c.j2


@dataclass(frozen=True, slots=True)
class CBit:
    """Where transition ``transition``'s enabled bit sits (by rank), as C text."""

    transition: int  # -1 in the shaped form (not part of the shape)
    name: str  # for the comment ("" in the shaped form)
    word: str
    mask: str
    shaped: bool  # word and mask are parameters


@dataclass(frozen=True, slots=True)
class CGroup:
    """Re-checks of one kind and condition (``on``, ``off``, ``disable``) done together:
    one test, then the bits (in the inline form, one mask a bitmap word)."""

    how: str
    cond: str
    bits: tuple[CBit, ...]


@dataclass(frozen=True, slots=True)
class CRecheck:
    """A re-check after one place changed.

    ``how`` is ``off`` / ``on`` (the bit is cleared / set), ``disable`` (cleared
    when ``cond`` holds), ``enable`` (if the bit is clear, ``cond`` -- the full enabling -- is
    evaluated and the bit set when it holds) or ``full`` (the bit becomes ``cond``).
    """

    how: str
    bit: CBit
    cond: str


@dataclass(frozen=True, slots=True)
class CChange:
    """One place changed by ``weight`` tokens, then its re-checks."""

    place: str  # C text of the place index
    comment: str
    weight: int
    capacity: bool  # the place has a capacity (pending[] is kept for it)
    overflow_above: int | None  # produce: m[p] above this overflows; None: always overflows
    touch: str  # too many dependents: the table walk, "less" or "more" (else "")
    rechecks: tuple[CRecheck, ...]  # one a dependent

    @property
    def groups(self) -> tuple[CGroup | CRecheck, ...]:
        """The re-checks as printed: ``on``/``off``/``disable`` ones of one condition
        grouped (they touch only their own bits, so their order does not matter), then
        the ``enable`` and ``full`` ones."""
        keyed: dict[tuple[str, str], list[CBit]] = {}
        rest: list[CGroup | CRecheck] = []
        for r in self.rechecks:
            if r.how in ("on", "off", "disable"):
                keyed.setdefault((r.how, r.cond), []).append(r.bit)
            else:
                rest.append(r)
        return tuple(CGroup(h, c, _merged(bits)) for (h, c), bits in keyed.items()) + tuple(rest)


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
        out.append(CBit(group[0].transition, names, word, f"0x{mask:08X}U", False))
    return tuple(out)


def code_weight(f: CFiring) -> int:
    """A measure of the size of ``f``'s code: changes, re-checks and their tests."""
    n = 0
    for ch in (*f.consume, *f.promise, *f.produce_now, *f.produce_end):
        n += 2
        for r in ch.rechecks:
            n += 1 + (r.cond.count("&&") + r.cond.count("||") + 1 if r.cond else 0)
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
    """The C conditions of one net: each arc as an enabling conjunct and its negation."""

    def __init__(self, net: Net, token_type: str, token_max: int, rank: Mapping[int, int]) -> None:
        self.net = net
        self.token_max = token_max
        self.rank = rank
        self.wide = token_type in ("uint32_t", "uint64_t")

    def place(self, vals: _Values, p: int) -> str:
        return vals("place", p, p, f"{p}U")

    def m(self, vals: _Values, p: int) -> str:
        return f"(uint32_t)s->m[{self.place(vals, p)}]"

    def total(self, vals: _Values, p: int) -> str:
        cast = "(uint64_t)" if self.wide else "(uint32_t)"
        q = self.place(vals, p)
        return f"{cast}s->m[{q}] + s->pending[{q}]"

    def room(self, vals: _Values, u: int, p: int, k: int, op: str) -> str:
        """``total(p) op k`` for u's capacity arc into p (``== 0``/``!= 0`` for a constant 0)."""
        if k == 0 and not vals.shaped:
            return f"{self.total(vals, p)} {'==' if op == '<=' else '!='} 0U"
        return f"{self.total(vals, p)} {op} {vals('room', (u, p), k, f'{k}U')}"

    def bit(self, vals: _Values, u: Transition) -> CBit:
        r = self.rank[u.index]
        # with one bitmap word the word is 0 for every transition: a constant, even shaped
        one_word = len(self.net.transitions) <= 32
        if vals.shaped and u.index == vals.own:  # its own bit: from the rank argument r
            word = "0U" if one_word else "(r >> 5)"
            return CBit(-1, "", word, "((uint32_t)1U << (r & 31U))", True)
        word = "0U" if one_word else vals("word", u.index, r >> 5, f"{r >> 5}U")
        mask = vals("mask", u.index, 1 << (r & 31), f"0x{1 << (r & 31):08X}U")
        return CBit(-1 if vals.shaped else u.index, vals.comment(u.name), word, mask, vals.shaped)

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

    def enabled_expr(self, vals: _Values, t: Transition, has: tuple[int, int] = (-1, 0)) -> str:
        """The C enabling of ``t``; ``has = (p, k)``: ``m[p] >= k`` is known (not tested)."""
        if self.never(t) or self.inhibits(t).get(has[0], has[1] + 1) <= has[1]:
            return "false"
        terms = [
            f"{self.m(vals, p)} >= {w}U"
            for p, w in sorted(self.needs(t).items())
            if not (p == has[0] and w <= has[1])
        ]
        terms += [f"{self.m(vals, p)} < {w}U" for p, w in sorted(self.inhibits(t).items())]
        terms += [self.room(vals, t.index, p, k, "<=") for p, k in sorted(self.cap_room(t).items())]
        return " && ".join(terms) if terms else "true"


def _effects(
    c: _Conditions, vals: _Values, u: Transition, p: int, w: int, move: tuple[int, int]
) -> list[tuple[str, str]]:
    """How a change ``move`` of place ``p`` by ``w`` can move ``u``: (direction, the
    condition that disables it; ``true`` when that is sure)."""
    dm, dtotal = move
    out: list[tuple[str, str]] = []
    need = c.needs(u).get(p)
    if need is not None and dm != 0:
        out.append(("disable", f"{c.m(vals, p)} < {need}U") if dm < 0 else ("enable", ""))
    inh = c.inhibits(u).get(p)
    if inh is not None and dm != 0:
        # m[p] >= w is known after +w
        sure = "true" if w >= inh else f"{c.m(vals, p)} >= {inh}U"
        out.append(("disable", sure) if dm > 0 else ("enable", ""))
    room = c.cap_room(u).get(p)
    if room is not None and dtotal != 0:
        over = c.room(vals, u.index, p, room, ">")
        out.append(("disable", over) if dtotal > 0 else ("enable", ""))
    return out


def _rechecks(
    c: _Conditions,
    vals: _Values,
    deps: list[list[int]],
    p: int,
    w: int,
    move: tuple[int, int],
) -> tuple[str, tuple[CRecheck, ...]]:
    """The re-checks after place ``p`` changed by ``w`` as ``move`` says; or, with too many
    dependents, the table walk for the direction of the change (``less``/``more``) and none."""
    if len(deps[p]) > MAX_INLINE_DEPENDENTS:
        # every move is one-way: m and m + pending do not change in opposite directions
        assert min(move) >= 0 or max(move) <= 0, move
        return ("less" if max(move) <= 0 else "more"), ()
    # after m[p] += w, m[p] >= w is known
    has = (p, w) if move[0] > 0 else (-1, 0)
    out = []
    # shaped: the transition's own re-check first (its bit is written from r, not a
    # parameter, so where it stood would split shapes); each re-check only sets its own
    # bit, so their order does not change the result
    order = sorted(deps[p], key=lambda ui: ui != vals.own) if vals.shaped else deps[p]
    for ui in order:
        u = c.net.transitions[ui]
        eff = _effects(c, vals, u, p, w, move)
        if not eff:
            continue
        ways = {d for d, _ in eff}
        conds = [cond for _, cond in eff]
        bit = c.bit(vals, u)
        if ways == {"disable"}:
            if "true" in conds:
                out.append(CRecheck("off", bit, ""))
            else:
                out.append(CRecheck("disable", bit, " || ".join(conds)))
            continue
        # only now: the full test (and, shaped, the parameters it reads)
        full = c.enabled_expr(vals, u, has)
        if full == "false":
            out.append(CRecheck("off", bit, ""))
        elif full == "true":  # enabled now for sure (setting a set bit is harmless)
            out.append(CRecheck("on", bit, ""))
        elif ways == {"enable"}:
            out.append(CRecheck("enable", bit, full))
        else:
            out.append(CRecheck("full", bit, full))
    return "", tuple(out)


def _changes(
    c: _Conditions, vals: _Values, deps: list[list[int]], arcs: Arcs, move: tuple[int, int]
) -> tuple[CChange, ...]:
    """The changes of ``arcs`` (place, weight), each with its re-checks."""
    res = []
    for p, w in arcs:
        place = c.net.places[p]
        touch, checks = _rechecks(c, vals, deps, p, w, move)
        limit = c.token_max - w if w <= c.token_max else None
        cap = place.capacity is not None
        text = c.place(vals, p)
        res.append(CChange(text, vals.comment(place.name), w, cap, limit, touch, checks))
    return tuple(res)


def firing(
    c: _Conditions,
    deps: list[list[int]],
    t: Transition,
    action: tuple[str | None, str],
    shaped: bool,
) -> tuple[CFiring, tuple[int, ...]]:
    """The code of transition ``t`` and its parameter block (empty unless ``shaped``)."""
    vals = _Values(shaped, t.index)
    net = c.net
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
    index = vals("index", t.index, t.index, f"{t.index}U")
    r = c.rank[t.index]
    key = "r" if shaped else index if r == t.index else f"{r}U"
    capacity_post = tuple((p, w) for p, w in t.post if net.places[p].capacity is not None)
    fixed = tm.delay if kind is TimingKind.FIXED else 0
    f = CFiring(
        index=index,
        key=key,
        comment=vals.comment(f"{t.name} ({where(t.origin)}): {t.timing}, priority {t.priority}"),
        consume=_changes(c, vals, deps, t.pre, _CONSUME),
        promise=_changes(c, vals, deps, capacity_post, _PROMISE) if may_fly else (),
        produce_now=_changes(c, vals, deps, t.post, _PRODUCE_NOW) if may_now else (),
        produce_end=_changes(c, vals, deps, t.post, _PRODUCE_END) if may_fly else (),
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
) -> tuple[tuple[CFiring, tuple[int, ...]], ...]:
    """The code of every transition of ``net`` with its parameter block.

    ``token_type``/``token_max`` are the marking's C type and its largest value,
    ``rank[t]`` the position of transition ``t`` in the enabled bitmap,
    ``actions[t]`` its host action (hook field, ``", args"``) if any.
    """
    c = _Conditions(net, token_type, token_max, rank)
    # dependents: only transitions that can ever be enabled, each place's in index order
    deps: list[list[int]] = [[] for _ in net.places]
    for t in net.transitions:
        if c.never(t):
            continue
        touched = set(c.needs(t)) | set(c.inhibits(t)) | set(c.cap_room(t))
        for q in sorted(touched):
            deps[q].append(t.index)
    acts = actions or {}
    return tuple(firing(c, deps, t, acts.get(t.index, (None, "")), shaped) for t in net.transitions)
