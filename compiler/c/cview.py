"""The C view of a net: every name, index table and integer width the templates print.

The Jinja2 templates of :mod:`pnl.compiler.c.cgen` only lay out text; all the
arithmetic lives here.  :func:`build_view` turns a :class:`~pnl.ir.Net` into a
:class:`CView`: C identifiers for places, transitions and hooks (derived from
qualified names, made unique), the constant tables (arcs in CSR form, the
conditions of the transitions by place quantity, the priority ranking) and the
smallest unsigned types that hold tokens, weights and indices.

Token width: the largest per-place bound, where a bound is the one ``pnlc
verify`` proved (passed in as ``bounds``), else the declared capacity; when
some place has neither, the default :data:`DEFAULT_TOKEN_BITS` is used and the
generated code reports ``E_OVERFLOW`` instead of wrapping.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("pc"); _ = b.place("buf", capacity=2); _ = b.place("a.b", 1)
>>> _ = b.transition("produce", post={"buf": 1})
>>> v = build_view(b.build())
>>> v.prefix, v.places[1].enum, v.token_type, v.token_max
('pc', 'PC_PLACE_A__B', 'uint16_t', 65535)
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from pnl.compiler.c.c_conds import CrossTables, conditions, cross_tables
from pnl.compiler.c.c_fire import FEW_INLINE_DEPENDENTS, CFiring, code_weight, fired_arcs, firings
from pnl.compiler.c.c_reserved import safe_hook, safe_prefix
from pnl.compiler.c.c_text import c_double, c_ident, c_string, comment_text, where
from pnl.diagnostics import Diagnostics
from pnl.ir import HostCall, HostRole, Net, Place, Timing, TimingKind, Transition
from pnl.span import Span

DEFAULT_TOKEN_BITS = 16
FIRING_CODES = ("auto", "inline", "shaped", "tables")
# ``auto``: up to this many transitions, each gets straight-line code of its own
# (bench/bench_c.py: beyond it the code no longer stays in the caches) ...
INLINE_MAX_TRANSITIONS = 64
# ... above, one function a shape while there are at most this many, else the table walk.
SHAPED_MAX_FUNCTIONS = 64
# ... and either only while the code stays this small (c_fire.code_weight: Robot 3, 63
# transitions, weighs 1840; a reader/writer mutex of 10 + 10, 40 transitions, 15570).
MAX_CODE_WEIGHT = 4000
# An enabled bitmap of up to this many 32-bit words is scanned by select; a longer one
# keeps levels of summary (the non-empty words below) until the top level has at most
# this many words, updated with every bit (_summary_levels).
SCAN_MAX_WORDS = 4
# ... and runtime/c/pnl_rt.h keeps up to this many levels (4 * 32**3 words, 4M transitions).
MAX_SUMMARY_LEVELS = 3
# Dense runs of the table walk move their counts eight at a time (c_conds, "chunks") while
# no transition has more conditions than this: a count must stay below 0x80 for the
# zero test of a byte.
LANE_MAX = 0x7F
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_C_KEYWORDS = frozenset(
    """auto break case char const continue default do double else enum extern float for goto
    if inline int long register restrict return short signed sizeof static struct switch
    typedef union unsigned void volatile while bool true false user _Bool""".split()
)


class CViewError(ValueError):
    """Raised for a net that cannot be expressed in C (with the diagnostics)."""


def uint_type(max_value: int) -> str:
    """The smallest ``uintN_t`` holding ``0..max_value``.

    >>> uint_type(255), uint_type(256), uint_type(70000)
    ('uint8_t', 'uint16_t', 'uint32_t')
    """
    if max_value <= 0xFF:
        return "uint8_t"
    if max_value <= 0xFFFF:
        return "uint16_t"
    if max_value <= 0xFFFFFFFF:
        return "uint32_t"
    return "uint64_t"


def uint_max(ctype: str) -> int:
    return {"uint8_t": 0xFF, "uint16_t": 0xFFFF, "uint32_t": 0xFFFFFFFF}.get(ctype, 2**64 - 1)


def default_prefix(net_name: str) -> str:
    """The default C prefix: the net name in snake case.

    >>> default_prefix("ProducerConsumer"), default_prefix("Robot1")
    ('producer_consumer', 'robot1')
    """
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", c_ident(net_name)).lower()


@dataclass(frozen=True, slots=True)
class CPlace:
    """A place as the templates name it (its numbers are in the tables of :class:`CView`)."""

    index: int
    enum: str  # PREFIX_PLACE_X
    comment: str
    c_name: str  # the qualified name as a C string literal


@dataclass(frozen=True, slots=True)
class CHostArg:
    ctype: str
    text: str  # C literal


@dataclass(frozen=True, slots=True)
class CTransition:
    """A transition as the templates name it and call its hooks (its timing is in the
    tables of :class:`CView`)."""

    index: int
    name: str
    enum: str
    rank: int
    guard: str | None  # hook field name
    guard_args: tuple[CHostArg, ...]
    action: str | None
    action_args: tuple[CHostArg, ...]
    comment: str
    c_name: str

    @property
    def guard_call_args(self) -> str:
        return ", ".join(["h->user"] + [a.text for a in self.guard_args])

    @property
    def action_call_args(self) -> str:
        return ", ".join(["h->user"] + [a.text for a in self.action_args])


@dataclass(frozen=True, slots=True)
class CHook:
    field: str
    kind: str  # "guard" | "action"
    params: tuple[str, ...]  # C parameter types after `void *user`
    users: tuple[str, ...]  # qualified names of the transitions calling it

    @property
    def signature(self) -> str:
        ret = "bool" if self.kind == "guard" else "void"
        params = ", ".join(
            ["void *user"]
            + [f"{t}a{i}" if t.endswith("*") else f"{t} a{i}" for i, t in enumerate(self.params)]
        )
        return f"{ret} (*{self.field})({params})"


@dataclass(frozen=True, slots=True)
class Csr:
    """A compressed sparse row table: row ``i`` is ``items[start[i]:start[i+1]]``."""

    start: tuple[int, ...]
    items: tuple[int, ...]
    weights: tuple[int, ...]


@dataclass(frozen=True, slots=True)
class CArcTable:
    """One arc kind as printed: ``items``/``weights`` padded to at least one entry."""

    name: str
    start: tuple[int, ...]
    items: tuple[int, ...]
    weights: tuple[int, ...]

    @property
    def len(self) -> int:
        return len(self.items)


def _padded(xs: Sequence[int]) -> tuple[int, ...]:
    return tuple(xs) if xs else (0,)


@dataclass(frozen=True)
class CView:
    """Everything the templates print, already computed (tables as lists of numbers)."""

    net_name: str
    prefix: str
    upper: str
    file_base: str
    source: str
    places: tuple[CPlace, ...]
    transitions: tuple[CTransition, ...]
    hooks: tuple[CHook, ...]
    arc_tables: tuple[CArcTable, ...]  # pre and post, for the table walk (else none)
    cross: CrossTables  # the conditions of the transitions by place quantity (c_conds)
    initial: tuple[int, ...]
    cap: tuple[int, ...]
    has_cap: tuple[int, ...]
    host: tuple[int, ...]  # 0 none, 1 in, 2 out
    rank: tuple[int, ...]
    by_rank: tuple[int, ...]
    prio_by_rank: tuple[int, ...]
    kind: tuple[int, ...]  # 0 immediate, 1 fixed, 2 exponential, 3 uniform
    delay: tuple[int, ...]
    mean: tuple[str, ...]
    low: tuple[int, ...]
    high: tuple[int, ...]
    token_type: str
    token_max: int
    token_bits_source: str  # how the width was chosen
    weight_type: str
    place_ix_type: str
    trans_ix_type: str
    arc_ix_type: str
    grp_ix_type: str  # indices of cross.grp_* (groups of conditions)
    run_ix_type: str  # indices of cross.run_* (a group's bitmap words)
    rank_ent_ix_type: str  # indices of cross.run_rank
    word_ix_type: str  # indices of enabled[] (bitmap words)
    ent_ix_type: str  # indices of cross.ent
    thr_type: str  # thresholds of conditions in the table
    quantity_type: str  # a place quantity, m or m + pending (uint32_t or uint64_t)
    unmet_type: str  # the count of a transition's unmet conditions
    lanes: bool  # dense runs move their counts eight at a time (cross.chunk_*)
    unmet_len: int  # unmet[]: a count a rank, padded to whole chunks under lanes
    chunk_ix_type: str  # indices of cross.chunk_*
    chunk_at_type: str  # offsets into unmet[] (cross.chunk_at)
    max_inflight: int
    bitmap_words: int
    summary_levels: tuple[CLevel, ...]  # empty: select scans the bitmap; else the top is scanned
    any_capacity: bool
    any_exponential: bool
    any_uniform: bool
    any_long: bool  # some delay may reach CAL_BUCKETS (32): the in-flight heap is needed
    any_guard: bool
    any_action: bool
    firing_mode: str  # "inline" | "shaped" | "tables" (see build_view)
    fire_functions: tuple[CFireFunction, ...]  # inline / shaped: the firing functions
    fire_of: tuple[str, ...]  # by rank: the transition's function's name suffix
    fire_may_fly: tuple[bool, ...]  # by rank: the transition has an end function
    param_start: tuple[int, ...]  # shaped, by rank: where the parameters start in params
    param_stride: int  # shaped: every block is this long (0: see param_start)
    params: tuple[int, ...]
    param_ix_type: str

    @property
    def straight(self) -> bool:
        """Straight-line firing code (inline or shaped), not the table walk."""
        return self.firing_mode != "tables"

    @property
    def shaped(self) -> bool:
        return self.firing_mode == "shaped"

    @property
    def guarded_by_rank(self) -> tuple[CTransition, ...]:
        """The transitions with a guard, in rank order (the cases of the guard switch)."""
        return tuple(sorted((t for t in self.transitions if t.guard), key=lambda t: t.rank))

    @property
    def draw_bits(self) -> bool:
        """Select draws straight from the one bitmap word: no guards, so the candidates are
        the enabled transitions of the first one's priority (all of them under one)."""
        return self.bitmap_words == 1 and not self.any_guard

    @property
    def draw_classes(self) -> bool:
        """:attr:`draw_bits` with several priorities: the candidates are masked by
        :attr:`class_mask` of the first enabled rank."""
        return self.draw_bits and len(set(self.prio_by_rank)) > 1

    @property
    def class_mask(self) -> tuple[int, ...]:
        """By rank: the bits of every rank of the same priority (a run of ranks, as ranks
        go by priority)."""
        prio = self.prio_by_rank[: len(self.transitions)]
        return tuple(sum(1 << q for q, o in enumerate(prio) if o == p) for p in prio) or (0,)

    @property
    def draw_ranks(self) -> bool:
        """Like :attr:`draw_bits` for a bitmap of several words (with at most one level of
        summary): the enabled transitions are counted, and policy random draws the k-th."""
        return (
            self.bitmap_words > 1
            and len(self.summary_levels) <= 1
            and not self.any_guard
            and len(set(self.prio_by_rank)) <= 1
        )

    @property
    def summarised(self) -> bool:
        """A summary of the non-empty words is kept (else select scans the words)."""
        return bool(self.summary_levels)

    @property
    def summary_words(self) -> int:
        """The words of all summary levels together (the length of summary[])."""
        return max(1, sum(lv.words for lv in self.summary_levels))

    @property
    def summary_top(self) -> CLevel:
        return self.summary_levels[-1]

    @property
    def param_len(self) -> int:
        return len(self.params)

    @property
    def n_places(self) -> int:
        return len(self.places)

    @property
    def n_transitions(self) -> int:
        return len(self.transitions)

    @property
    def np1(self) -> int:
        """Length of per-place arrays (C has no empty arrays)."""
        return max(1, len(self.places))

    @property
    def nt1(self) -> int:
        return max(1, len(self.transitions))

    @property
    def n_segments(self) -> int:
        """The place quantities: m[p] (segment 2p) and m[p] + pending[p] (2p + 1)."""
        return 2 * len(self.places)


def _csr(rows: Sequence[Sequence[tuple[int, int]]]) -> Csr:
    start = [0]
    items: list[int] = []
    weights: list[int] = []
    for row in rows:
        for p, w in row:
            items.append(p)
            weights.append(w)
        start.append(len(items))
    return Csr(tuple(start), tuple(items), tuple(weights))


def _unique(names: Sequence[str], taken: set[str]) -> list[str]:
    """Upper-cased C fragments, made unique by an index suffix (deterministic)."""
    out: list[str] = []
    seen: dict[str, int] = {}
    for n in names:
        seen[c_ident(n).upper()] = seen.get(c_ident(n).upper(), 0) + 1
    for i, n in enumerate(names):
        base = c_ident(n).upper()
        ident = base if seen[base] == 1 and base not in taken else f"{base}_{i}"
        while ident in taken:
            ident += "_"
        taken.add(ident)
        out.append(ident)
    return out


def _timing_fields(t: Timing) -> tuple[str, int, float, int, int]:
    if t.kind is TimingKind.IMMEDIATE:
        return "IMMEDIATE", 0, 0.0, 0, 0
    if t.kind is TimingKind.FIXED:
        return "FIXED", t.delay, 0.0, 0, 0
    if t.kind is TimingKind.EXPONENTIAL:
        return "EXPONENTIAL", t.delay, t.mean, 0, 0
    return "UNIFORM", 0, 0.0, t.low, t.high


def _host_args(
    args: tuple[int | str, ...], span: Span, diags: Diagnostics, what: str
) -> tuple[CHostArg, ...]:
    out = []
    for a in args:
        if isinstance(a, str):
            out.append(CHostArg("const char *", c_string(a)))
        elif -(2**31) <= a < 2**31:
            out.append(CHostArg("int32_t", f"{a}" if a != -(2**31) else "INT32_MIN"))
        else:
            diags.error(span, f"{what}: argument {a} does not fit the C hook type int32_t")
            out.append(CHostArg("int32_t", "0"))
    return tuple(out)


def _widths(net: Net, bounds: Sequence[int | None] | None) -> tuple[int, str]:
    per_place: list[int | None] = []
    source = "declared capacities"
    for p in net.places:
        b = bounds[p.index] if bounds is not None else None
        if b is not None:
            source = "bounds proved by pnlc verify"
        cap = p.capacity
        known = [x for x in (b, cap) if x is not None]
        per_place.append(min(known) if known else None)
    if not per_place:
        return 1, "empty net"
    if any(b is None for b in per_place):
        return 2**DEFAULT_TOKEN_BITS - 1, (
            f"default {DEFAULT_TOKEN_BITS}-bit (some place has no proved bound or capacity)"
        )
    top = max(max(b for b in per_place if b is not None), 1)
    return top, source


@dataclass(frozen=True, slots=True)
class CLevel:
    """Level k >= 1 of the summary of the enabled bitmap: bit i of its word j is set when
    word 32 j + i of level k - 1 (level 0: the bitmap) is not empty."""

    k: int
    offset: int  # where its words start in summary[]
    words: int


@dataclass(frozen=True, slots=True)
class CFireFunction:
    """A firing function of the generated C: ``<prefix>_start_<name>`` (and ``_end_``)."""

    name: str
    f: CFiring


@dataclass(frozen=True, slots=True)
class _Fire:
    """The firing functions; the rest by rank (the order select and the calendar use)."""

    functions: tuple[CFireFunction, ...] = ()
    of: tuple[str, ...] = ()
    may_fly: tuple[bool, ...] = ()
    param_start: tuple[int, ...] = ()
    params: tuple[int, ...] = ()
    param_stride: int = 0  # every block has this length (0: they differ, use param_start)


def _summary_levels(words: int) -> tuple[CLevel, ...]:
    """The levels above a bitmap of ``words`` words, until one has at most
    :data:`SCAN_MAX_WORDS` (none if the bitmap itself has no more): each step of select
    and each change of a bit then costs one word a level, whatever the size of the net.

    >>> [(lv.k, lv.offset, lv.words) for lv in _summary_levels(313)]  # 10000 transitions
    [(1, 0, 10), (2, 10, 1)]
    >>> _summary_levels(4)
    ()
    """
    levels: list[CLevel] = []
    offset = 0
    while words > SCAN_MAX_WORDS:
        words = (words + 31) // 32
        levels.append(CLevel(len(levels) + 1, offset, words))
        offset += words
    return tuple(levels)


def _shapes(fs: Sequence[tuple[CFiring, tuple[int, ...]]]) -> dict[CFiring, int]:
    """The distinct firings of ``fs`` (shaped), numbered in order of first use."""
    shapes: dict[CFiring, int] = {}
    for f, _ in fs:
        shapes.setdefault(f, len(shapes))
    return shapes


def _too_big(shapes: Mapping[CFiring, int]) -> bool:
    """More shapes, or heavier code, than ``auto`` gives shaped code."""
    return len(shapes) > SHAPED_MAX_FUNCTIONS or sum(map(code_weight, shapes)) > MAX_CODE_WEIGHT


def _firing_code(
    net: Net,
    code: str,
    token_type: str,
    token_max: int,
    rank: dict[int, int],
    transitions: Sequence[CTransition],
) -> tuple[str, _Fire]:
    """The firing form chosen for ``code`` and its functions (see :func:`build_view`)."""
    nt = len(net.transitions)
    if code == "tables":
        return "tables", _Fire()
    actions = {
        t.index: (t.action, "".join(", " + a.text for a in t.action_args))
        for t in transitions
        if t.action
    }
    fs: tuple[tuple[CFiring, tuple[int, ...]], ...] = ()
    if code == "inline" or (code == "auto" and nt <= INLINE_MAX_TRANSITIONS):
        fs = firings(net, token_type, token_max, rank, actions=actions)
    by_rank = sorted(range(nt), key=lambda i: rank[i])
    if code == "inline" or (fs and sum(code_weight(f) for f, _ in fs) <= MAX_CODE_WEIGHT):
        return "inline", _Fire(
            tuple(CFireFunction(str(i), f) for i, (f, _) in enumerate(fs)),
            tuple(str(i) for i in by_rank),
            tuple(fs[i][0].may_fly for i in by_rank),
        )
    fs = firings(net, token_type, token_max, rank, shaped=True, actions=actions)
    shapes = _shapes(fs)
    if code == "auto" and _too_big(shapes):
        # the table walk from fewer conditions on a place on: smaller code, often enough
        few = FEW_INLINE_DEPENDENTS
        fs = firings(net, token_type, token_max, rank, True, actions, max_inline=few)
        shapes = _shapes(fs)
        if _too_big(shapes):
            return "tables", _Fire()
    start = [0]
    params: list[int] = []
    for i in by_rank:
        params.extend(fs[i][1])
        start.append(len(params))
    lengths = {len(ps) for _, ps in fs}
    return "shaped", _Fire(
        tuple(CFireFunction(f"s{k}", f) for f, k in shapes.items()),
        tuple(f"s{shapes[fs[i][0]]}" for i in by_rank),
        tuple(fs[i][0].may_fly for i in by_rank),
        tuple(start),
        tuple(params),
        lengths.pop() if len(lengths) == 1 else 0,
    )


_HOST_CODES = {"none": 0, "in": 1, "out": 2}
_KIND_CODES = {"IMMEDIATE": 0, "FIXED": 1, "EXPONENTIAL": 2, "UNIFORM": 3}


def _checked_prefix(net: Net, prefix: str | None, diags: Diagnostics) -> str:
    """``prefix``, or the net's default one; raises when it is no usable C identifier."""
    pfx = prefix if prefix is not None else safe_prefix(default_prefix(net.name))
    if not _IDENT.match(pfx) or pfx in _C_KEYWORDS:
        diags.error(net.origin, f"the C prefix {pfx!r} is not a valid C identifier")
        diags.raise_if_errors()
    if pfx.startswith("_"):
        diags.error(net.origin, f"the C prefix {pfx!r} starts with '_' (reserved in C)")
        diags.raise_if_errors()
    return pfx


def _check_initial(net: Net, token_type: str, token_max: int, diags: Diagnostics) -> None:
    """Report every initial marking above ``token_max`` (the largest ``token_type``)."""
    for p in net.places:
        if p.initial > token_max:
            diags.error(p.origin, f"initial marking {p.initial} of {p.name} exceeds {token_type}")


def _weight_type(net: Net) -> str:
    """The smallest unsigned type holding every arc weight (at least ``uint8_t``)."""
    arcs = (a for t in net.transitions for a in (t.pre, t.post, t.inhibit, t.read))
    return uint_type(max([1, *(w for kind in arcs for _, w in kind)]))


def _c_places(net: Net, upper: str) -> tuple[CPlace, ...]:
    """The places with unique enum names ``<UPPER>_PLACE_<NAME>`` and their comments."""
    pids = _unique([p.name for p in net.places], set())
    return tuple(
        CPlace(p.index, f"{upper}_PLACE_{pids[p.index]}", _place_comment(p), c_string(p.name))
        for p in net.places
    )


def _place_comment(p: Place) -> str:
    """``name (where), capacity N, host R`` (the last two when they apply)."""
    return comment_text(
        f"{p.name} ({where(p.origin)})"
        + (f", capacity {p.capacity}" if p.capacity is not None else "")
        + ("" if p.host is HostRole.NONE else f", host {p.host.value}")
    )


@dataclass(slots=True)
class _HookUse:
    """The first use of a hook: its role and parameter types, and every transition calling it."""

    role: str
    params: tuple[str, ...]
    users: list[str]
    first: Span


class _Hooks:
    """The host hooks of a net's guards and actions by C field name, collected as the
    transitions are read; a hook used in two roles, or with two parameter lists, is an
    error (reported to ``diags``)."""

    def __init__(self, net: Net, diags: Diagnostics) -> None:
        self._names = {
            c_ident(call.name) for t in net.transitions for call in (t.guard, t.action) if call
        }
        self._uses: dict[str, _HookUse] = {}
        self._diags = diags

    def call(
        self, t: Transition, role: str, call: HostCall | None
    ) -> tuple[str | None, tuple[CHostArg, ...]]:
        """The hook field and C arguments of ``t``'s ``role`` (``guard``/``action``) call."""
        if call is None:
            return None, ()
        field = safe_hook(c_ident(call.name), self._names)
        if not _IDENT.match(field):
            self._diags.error(t.origin, f"host {role} name {call.name!r} is not a C identifier")
        args = _host_args(call.args, t.origin, self._diags, f"{role} {call.name}")
        self._use(field, role, tuple(a.ctype for a in args), t, call.name)
        return field, args

    def _use(
        self, field: str, role: str, params: tuple[str, ...], t: Transition, name: str
    ) -> None:
        prev = self._uses.get(field)
        if prev is None:
            self._uses[field] = _HookUse(role, params, [t.name], t.origin)
            return
        if prev.role != role:
            self._diags.error(
                t.origin,
                f"host call {name!r} is used as a {role} here and as a "
                f"{prev.role} at {prev.first}; C hooks need distinct names",
            )
        elif prev.params != params:
            self._diags.error(
                t.origin,
                f"host {role} {name!r} is called with ({', '.join(params)}) here "
                f"and with ({', '.join(prev.params)}) at {prev.first}",
            )
        prev.users.append(t.name)

    def table(self) -> tuple[CHook, ...]:
        """The hooks by field name."""
        return tuple(
            CHook(field, u.role, u.params, tuple(u.users))
            for field, u in sorted(self._uses.items())
        )


def _check_timing(t: Transition, diags: Diagnostics) -> None:
    """Report a timing of ``t`` that the C runtime's 32-bit ticks cannot hold."""
    kind, delay, mean, low, high = _timing_fields(t.timing)
    if max(delay, high) >= 2**31 or min(delay, low) < 0 or high < low:
        diags.error(t.origin, f"the timing of {t.name} ({t.timing}) is outside 0 .. 2^31-1")
    if kind == "EXPONENTIAL" and not (math.isfinite(mean) and mean >= 0):
        diags.error(t.origin, f"exponential mean {mean} of {t.name} is not finite")


def _c_transition(
    t: Transition, enum: str, rank: int, hooks: _Hooks, diags: Diagnostics
) -> CTransition:
    """``t`` as the templates print it; its hook calls are recorded in ``hooks``."""
    guard, guard_args = hooks.call(t, "guard", t.guard)
    action, action_args = hooks.call(t, "action", t.action)
    _check_timing(t, diags)
    return CTransition(
        t.index,
        t.name,
        enum,
        rank,
        guard,
        guard_args,
        action,
        action_args,
        comment_text(f"{t.name} ({where(t.origin)}): {t.timing}, priority {t.priority}"),
        c_string(t.name),
    )


def _inflight(net: Net, max_inflight: int | None, diags: Diagnostics) -> int:
    """The size of the in-flight table: ``max_inflight`` (raises outside 1 .. 65535), by
    default four a timed transition (at least 1)."""
    if max_inflight is not None and not 1 <= max_inflight <= 0xFFFF:
        diags.error(net.origin, f"max_inflight {max_inflight} must be in 1 .. 65535")
        diags.raise_if_errors()
    if max_inflight is not None:
        return max_inflight
    return max(1, 4 * sum(1 for t in net.transitions if not t.timing.is_immediate))


def _checked_levels(net: Net, words: int, diags: Diagnostics) -> tuple[CLevel, ...]:
    """The summary levels of ``words`` bitmap words; raises beyond the runtime's
    :data:`MAX_SUMMARY_LEVELS`."""
    levels = _summary_levels(words)
    if len(levels) > MAX_SUMMARY_LEVELS:
        n = len(net.transitions)
        diags.error(net.origin, f"{n} transitions: more than the C runtime's summary holds")
        diags.raise_if_errors()
    return levels


def _check_firing_code(net: Net, firing_code: str, diags: Diagnostics) -> None:
    """Raise unless ``firing_code`` is one of :data:`FIRING_CODES`."""
    if firing_code not in FIRING_CODES:
        diags.error(
            net.origin, f"firing code {firing_code!r} is not one of {', '.join(FIRING_CODES)}"
        )
        diags.raise_if_errors()


@dataclass(frozen=True, slots=True)
class _Arcs:
    """The arc tables printed (only for the table walk) and the longest arc kind's length."""

    tables: tuple[CArcTable, ...]
    longest: int


def _arc_tables(net: Net, straight: bool) -> _Arcs:
    """The arcs in CSR form: what the firing code consumes and produces (the net change
    for zero-time transitions), inhibitor and read arcs; printed only when not ``straight``
    (enabling is counted, c_conds), but all of them size the index type."""
    csrs = {
        "pre": _csr([fired_arcs(t)[0] for t in net.transitions]),
        "post": _csr([fired_arcs(t)[1] for t in net.transitions]),
        "inhibit": _csr([t.inhibit for t in net.transitions]),
        "read": _csr([t.read for t in net.transitions]),
    }
    tables = tuple(
        CArcTable(name, c.start, _padded(c.items), _padded(c.weights))
        for name, c in csrs.items()
        if name in ("pre", "post") and not straight
    )
    return _Arcs(tables, max(len(c.items) for c in csrs.values()))


def _lanes(cross: CrossTables, words: int) -> bool:
    """Whether dense runs move their counts eight at a time: there are chunks, and each
    byte stays below 0x80 (the zero test of eight counts in a 64-bit word)."""
    lanes = cross.run_chunk[-1] > 0 and cross.max_conditions <= LANE_MAX
    # a chunk's eight counts lie inside unmet[] (32 a bitmap word): the C reads them at once
    assert not lanes or max(cross.chunk_at) + 8 <= 32 * words
    return lanes


def _unmet_len(lanes: bool, words: int, n_transitions: int) -> int:
    """The length of unmet[]: a count a rank, padded to whole bitmap words under lanes."""
    return 32 * words if lanes else max(1, n_transitions)


def _quantity_type(token_max: int) -> str:
    """The C type of a place quantity ``m`` or ``m + pending``."""
    return "uint64_t" if token_max >= 2**31 else "uint32_t"


@dataclass(frozen=True, slots=True)
class _TimingTables:
    """The timing of each transition by index, as the tables print it."""

    kind: tuple[int, ...]  # _KIND_CODES
    delay: tuple[int, ...]
    mean: tuple[str, ...]  # C double literals
    low: tuple[int, ...]
    high: tuple[int, ...]


def _timing_tables(net: Net) -> _TimingTables:
    """The timing tables of ``net`` (each padded to at least one entry)."""
    fields = [_timing_fields(t.timing) for t in net.transitions]
    return _TimingTables(
        _padded([_KIND_CODES[f[0]] for f in fields]),
        _padded([f[1] for f in fields]),
        tuple(c_double(f[2]) for f in fields) or ("0.0",),
        _padded([f[3] for f in fields]),
        _padded([f[4] for f in fields]),
    )


def _any_timing(net: Net, kind: TimingKind) -> bool:
    return any(t.timing.kind is kind for t in net.transitions)


def _may_take_long(t: Transition) -> bool:
    """Whether a firing of ``t`` may last the calendar's 32 buckets (the heap is needed)."""
    tm = t.timing
    return (
        tm.kind is TimingKind.EXPONENTIAL
        or (tm.kind is TimingKind.FIXED and tm.delay >= 32)
        or (tm.kind is TimingKind.UNIFORM and tm.high >= 32)
    )


def build_view(
    net: Net,
    prefix: str | None = None,
    bounds: Sequence[int | None] | None = None,
    max_inflight: int | None = None,
    file_base: str | None = None,
    firing_code: str = "auto",
) -> CView:
    """The C view of ``net``; ``prefix`` defaults to the net name in lower case.

    ``bounds[p]`` (optional) is a proved upper bound on place ``p``'s tokens.
    ``max_inflight`` is the size of the table of timed firings in progress
    (default: the number of timed transitions times 4, at least 1).
    ``file_base`` names the files (``<file_base>.h``), default the prefix.
    ``firing_code`` is ``inline`` (straight-line code for each transition, arcs as
    constants: fastest while the code stays in the caches), ``shaped`` (the same
    code with the transition's numbers read from a parameter block, one function
    for all transitions of one shape), ``tables`` (one copy of the firing code
    walking the arc tables: code size independent of the net) or ``auto``: inline
    up to :data:`INLINE_MAX_TRANSITIONS` transitions, else shaped up to
    :data:`SHAPED_MAX_FUNCTIONS` shapes, either only while the code weighs at most
    :data:`MAX_CODE_WEIGHT`; shaped code too big is tried again with the table walk
    for the places of more than :data:`~pnl.compiler.c.c_fire.FEW_INLINE_DEPENDENTS`
    conditions, and only if that is still too big, tables.
    Raises :class:`~pnl.diagnostics.PnlError` when the net cannot be expressed.
    """
    diags = Diagnostics()
    pfx = _checked_prefix(net, prefix, diags)
    upper = pfx.upper()
    top, width_source = _widths(net, bounds)
    token_type = uint_type(top)
    token_max = uint_max(token_type)
    _check_initial(net, token_type, token_max, diags)
    places = _c_places(net, upper)
    order = sorted(net.transitions, key=lambda t: (-t.priority, t.index))
    rank = {t.index: r for r, t in enumerate(order)}
    hooks = _Hooks(net, diags)
    tids = _unique([t.name for t in net.transitions], set())
    transitions = tuple(
        _c_transition(t, f"{upper}_TRANS_{tids[t.index]}", rank[t.index], hooks, diags)
        for t in net.transitions
    )
    diags.raise_if_errors()
    inflight = _inflight(net, max_inflight, diags)
    words = max(1, (len(net.transitions) + 31) // 32)
    levels = _checked_levels(net, words, diags)
    _check_firing_code(net, firing_code, diags)
    mode, fire = _firing_code(net, firing_code, token_type, token_max, rank, transitions)
    arcs = _arc_tables(net, straight=mode != "tables")
    cross = cross_tables(conditions(net, token_max), rank, len(net.places))
    lanes = _lanes(cross, words)
    timing = _timing_tables(net)
    return CView(
        net_name=net.name,
        prefix=pfx,
        upper=upper,
        file_base=pfx if file_base is None else file_base,
        source=where(net.origin),
        places=places,
        transitions=transitions,
        hooks=hooks.table(),
        arc_tables=arcs.tables,
        cross=cross,
        initial=_padded([p.initial for p in net.places]),
        cap=_padded([p.capacity or 0 for p in net.places]),
        has_cap=_padded([int(p.capacity is not None) for p in net.places]),
        host=_padded([_HOST_CODES[p.host.value] for p in net.places]),
        rank=_padded([rank[i] for i in range(len(net.transitions))]),
        by_rank=_padded([t.index for t in order]),
        prio_by_rank=_padded([t.priority for t in order]),
        kind=timing.kind,
        delay=timing.delay,
        mean=timing.mean,
        low=timing.low,
        high=timing.high,
        token_type=token_type,
        token_max=token_max,
        token_bits_source=width_source,
        weight_type=_weight_type(net),
        place_ix_type=uint_type(max(len(net.places) - 1, 0)),
        trans_ix_type=uint_type(max(len(net.transitions), 1)),
        arc_ix_type=uint_type(max(arcs.longest, 1)),
        grp_ix_type=uint_type(max(cross.n_groups, 1)),
        run_ix_type=uint_type(max(cross.n_runs, 1)),
        rank_ent_ix_type=uint_type(max(len(cross.run_rank), 1)),
        word_ix_type=uint_type(max(words - 1, 1)),
        ent_ix_type=uint_type(max(len(cross.ent), 1)),
        thr_type=uint_type(max(cross.grp_k)),
        quantity_type=_quantity_type(token_max),
        unmet_type=uint_type(cross.max_conditions),
        lanes=lanes,
        unmet_len=_unmet_len(lanes, words, len(net.transitions)),
        chunk_ix_type=uint_type(max(len(cross.chunk_at), 1)),
        chunk_at_type=uint_type(max(cross.chunk_at)),
        max_inflight=inflight,
        bitmap_words=words,
        summary_levels=levels,
        any_capacity=any(p.capacity is not None for p in net.places),
        any_exponential=_any_timing(net, TimingKind.EXPONENTIAL),
        any_uniform=_any_timing(net, TimingKind.UNIFORM),
        any_long=any(map(_may_take_long, net.transitions)),
        any_guard=any(t.guard is not None for t in net.transitions),
        any_action=any(t.action is not None for t in net.transitions),
        firing_mode=mode,
        fire_functions=fire.functions,
        fire_of=fire.of,
        fire_may_fly=fire.may_fly,
        param_start=_padded(fire.param_start),
        param_stride=fire.param_stride,
        params=_padded(fire.params),
        param_ix_type=uint_type(max(len(fire.params), 1)),
    )
