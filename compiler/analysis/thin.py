"""The explorer's step for thin BFS layers, in plain Python.

A numpy call costs microseconds whatever the size of its arrays, so the vector step of
:class:`pnl.compiler.analysis.statespace.VectorExplorer` costs a few hundred microseconds per chunk
even for a chunk of one marking.  Some nets have only thin BFS layers: an unbounded net that
grows along one place has layers of one or two markings, thousands of layers deep, and the
vector step then explores about a thousand markings per second.  :class:`ThinStep` explores
such a chunk with Python code generated from the :class:`CompiledNet` (one ``if`` per
transition, the successor as a tuple expression) and the :class:`Layout` (the packed words as
a shift-and-or expression), and records new markings in a dict level of the visited index
(:attr:`_Index.fresh`), so a chunk costs a few microseconds per marking.

Its results are those of the vector step, in the same order: the candidates of a chunk are
taken transition-major when the vector step tests one transition at a time (``loop_path``),
else marking-major; new markings are numbered by first appearance; their parent and
transition are those of that first appearance; edges, dead and stuck markings are recorded in
chunk order; a field that a successor overflows is widened with the same rule, before the
chunk is numbered.  Swapping one step for the other changes no state number.

>>> from pnl.build import NetBuilder
>>> from pnl.compiler.analysis.statespace import Layout, compile_net
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"A": 1, "B": 2})
>>> lay = Layout([1, 3])  # A in bit 0, B in bits 1-2
>>> fire = fire_function(compile_net(b.build()), lay, {1: 3}, True, [1])
>>> fire([(1, 0), (0, 3)])
([(0, 0, (1, 2), 5, 5)], [1], [1], 1, False)
>>> fire([(1, 2)])[4]  # B = 4 does not fit its field
True
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from operator import itemgetter
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from pnl.compiler.analysis.statespace import CompiledNet, Layout

Marking = Sequence[int]
# (transition, row in the chunk, successor, packed words, index key)
Candidate = tuple[int, int, tuple[int, ...], Any, int]
FireResult = tuple[list[Candidate], list[int], list[int], int, bool]
Fire = Callable[[Sequence[Marking]], FireResult]

MAX_ROWS = 48  # chunks of at most this many markings take the thin step
MAX_TERMS = 200_000  # generated code size (places x transitions) beyond which it is not used
_M64 = (1 << 64) - 1
_by_transition = itemgetter(0)
# splitmix64's finaliser, shared with the vector step (pnl.compiler.analysis.statespace.mix64)
MIX1, MIX2 = 0xBF58476D1CE4E5B9, 0x94D049BB133111EB


def mix64(z: int) -> int:
    """:func:`pnl.compiler.analysis.statespace.mix64` on one word, in Python integers (the thin
    step's keys must be the vector step's).

    >>> hex(mix64(1)), hex(mix64(2**63))
    ('0x5692161d100b05e5', '0x25c26ea579cea98a')
    """
    z ^= z >> 30
    z = (z * MIX1) & _M64
    z ^= z >> 27
    z = (z * MIX2) & _M64
    return z ^ (z >> 31)


def fire_function(
    net: CompiledNet, layout: Layout, limits: dict[int, int], exact: bool, wcoef: Sequence[int]
) -> Fire:
    """``fire(ms) -> (candidates, dead rows, stuck rows, enabled count, overflow)``.

    For the markings ``ms`` (each fits ``layout``), the candidates are ``(t, row, successor,
    words, key)`` in marking-major order (row, then transition): ``words`` is what
    :meth:`Layout.pack` gives (an ``int`` for one word, else a tuple), ``key`` the visited-index
    key of the vector step (the word itself when ``exact``, else
    ``sum(mix64(words) * wcoef) mod 2**64``).  ``dead`` are the rows where nothing is
    enabled, ``stuck`` those where no sure move is; ``overflow`` is true when a successor has
    ``m[p] > limits[p]`` for a place (its words are then meaningless: widen the layout and
    fire again).
    """
    lines = [
        "def fire(ms):",
        "    out = []",
        "    push = out.append",
        "    dead = []",
        "    stuck = []",
        "    n = 0",
        "    over = False",
        "    for r, m in enumerate(ms):",
        "        k = 0",
        "        s = 0",
    ]
    for t in range(net.n_transitions):
        conds = [f"m[{p}] >= {v}" for p, v in zip(net.need_idx[t], net.need_val[t], strict=True)]
        conds += [f"m[{p}] < {v}" for p, v in zip(net.inh_idx[t], net.inh_val[t], strict=True)]
        conds += [f"m[{p}] <= {v}" for p, v in zip(net.cap_idx[t], net.cap_val[t], strict=True)]
        terms = []
        for p in range(net.n_places):
            d = int(net.delta[t, p])
            terms.append(f"m[{p}]" if d == 0 else f"m[{p}] {'+' if d > 0 else '-'} {abs(d)}")
        body = ["k += 1"] + (["s += 1"] if net.sure[t] else [])
        body.append("c = (" + ", ".join(terms) + ("," if len(terms) == 1 else "") + ")")
        # m fits the layout: only a place that t increases can overflow its field
        grow = [p for p in sorted(limits) if net.delta[t, p] > 0]
        if grow:
            body.append(f"if {' or '.join(f'c[{p}] > {limits[p]}' for p in grow)}:")
            body.append("    over = True")
        for w in range(layout.words):
            parts = [
                f"c[{p}]" if layout.shift[p] == 0 else f"c[{p}] << {layout.shift[p]}"
                for p in range(layout.n_places)
                if layout.word[p] == w
            ]
            body.append(f"w{w} = {' | '.join(parts) if parts else '0'}")
        if exact:
            body.append(f"push(({t}, r, c, w0, w0))")
        else:
            ws = ", ".join(f"w{w}" for w in range(layout.words))
            hs = " + ".join(f"mix(w{w}) * {int(c)}" for w, c in enumerate(wcoef))
            body.append(f"push(({t}, r, c, ({ws},), ({hs}) & {_M64}))")
        if conds:
            lines.append(f"        if {' and '.join(conds)}:")
            lines += [f"            {b}" for b in body]
        else:
            lines += [f"        {b}" for b in body]
    lines += [
        "        if not k:",
        "            dead.append(r)",
        "        if not s:",
        "            stuck.append(r)",
        "        n += k",
        "    return out, dead, stuck, n, over",
    ]
    return _compile("\n".join(lines), "fire")  # type: ignore[no-any-return]


def _compile(source: str, name: str) -> Any:
    """The function ``name`` defined by ``source`` (generated from integers only)."""
    scope: dict[str, Any] = {"mix": mix64}
    exec(compile(source, f"<pnl.compiler.analysis.thin.{name}>", "exec"), scope)  # noqa: S102
    return scope[name]


class ThinStep:
    """One chunk of a BFS layer explored in Python (see the module doc).

    It owns the buffers of what the chunks record (dead and stuck markings, edges, BFS links)
    until :meth:`flush` hands them over as arrays (the links at least every 65,536 markings),
    and a cache of the markings it added (as tuples) so that the next thin chunk needs no
    unpacking.
    """

    LINKS_MAX = 1 << 16

    def __init__(self, net: CompiledNet, transition_major: bool, keep_edges: bool) -> None:
        self.net = net
        self.fire: Fire = _no_fire
        self.transition_major = transition_major
        self.keep_edges = keep_edges
        self.exact = True
        self.dyn: list[int] = []
        self.dead: list[int] = []
        self.stuck: list[int] = []
        self.src: list[int] = []
        self.dst: list[int] = []
        self.tr: list[int] = []
        self.parents: list[int] = []  # BFS links of the markings added, not yet handed over
        self.vias: list[int] = []
        self.cache_lo = 0
        self.cache: list[Marking] = []

    def relayout(
        self, layout: Layout, dyn: Sequence[int], cur: Sequence[int], exact: bool, wcoef: Any
    ) -> None:
        """Regenerate the fire function for a new layout."""
        self.dyn = list(dyn)
        self.exact = exact
        coefs = [int(c) for c in np.asarray(wcoef).tolist()]
        limits = {p: int(cur[p]) for p in dyn}
        self.fire = fire_function(self.net, layout, limits, exact, coefs)

    def rows(self, lo: int, hi: int, store: Any) -> list[Marking]:
        c0 = self.cache_lo
        if c0 <= lo and hi <= c0 + len(self.cache):
            ms = self.cache[lo - c0 : hi - c0]
            if hi - c0 > 4096:  # drop what no later chunk reads
                del self.cache[: hi - c0]
                self.cache_lo = hi
            return ms
        rows: list[Marking] = store.rows(lo, hi).tolist()
        return rows

    def step(
        self,
        lo: int,
        hi: int,
        store: Any,
        index: Any,
        parents: Any,
        vias: Any,
        max_states: int | None,
        widen: Callable[[Any], tuple[Any, Any]],
    ) -> tuple[int, int, bool]:
        """Explore markings ``lo..hi``: ``(edges fired, edges stored, state budget hit)``.

        ``widen(mx)`` is called with the largest successor value of every dynamic place when
        a field overflows; it re-packs the store, re-keys the index, calls :meth:`relayout`
        and returns the new ``(store, index)``.
        """
        ms = self.rows(lo, hi, store)
        out, dead, stuck, n_en, over = self.fire(ms)
        if over:
            mx = np.array([max(c[2][p] for c in out) for p in self.dyn], dtype=np.int64)
            store, index = widen(mx)
            out = self.fire(ms)[0]
        if self.transition_major and hi - lo > 1:
            out.sort(key=_by_transition)
        if dead:
            self.dead += [lo + r for r in dead]
        if stuck:
            self.stuck += [lo + r for r in stuck]
        if not out:
            return n_en, 0, False
        known = _known(out, index)
        fresh: dict[int, int] = index.fresh  # (after the search: it may have moved levels here)
        refused: dict[int, Any] = {}
        budget_hit = False
        exact = self.exact
        keep = self.keep_edges
        stored = 0
        get = fresh.get
        cache = self.cache
        par_push, via_push = self.parents.append, self.vias.append
        for t, r, m2, words, k in out:
            d = get(k)
            if d is None and known:
                d = known.get(k)
            if d is None:
                if k in refused:
                    d = -1
                    if not exact and refused[k] != words:
                        _collision("collision inside a frontier chunk")
                elif max_states is not None and store.n >= max_states:
                    refused[k] = words
                    budget_hit = True
                    d = -1
                else:
                    d = store.n
                    store.push(words)
                    par_push(lo + r)
                    via_push(t)
                    fresh[k] = d
                    if self.cache_lo + len(cache) != d:
                        self.cache_lo, self.cache = d, []
                        cache = self.cache
                    cache.append(m2)
            elif not exact and tuple(store.arr[d].tolist()) != words:
                _collision("collision with a stored marking")
            if keep and d >= 0:
                self.src.append(lo + r)
                self.dst.append(d)
                self.tr.append(t)
                stored += 1
        if len(fresh) > index.fresh_max:
            index.flush_fresh()
        if len(self.parents) >= self.LINKS_MAX:
            self.flush_links(parents, vias)
        return n_en, stored, budget_hit

    def flush_links(self, parents: Any, vias: Any) -> None:
        """Append the buffered BFS links to the explorer's growable arrays."""
        if self.parents:
            parents.append(np.array(self.parents, dtype=np.int32))
            vias.append(np.array(self.vias, dtype=np.int32))
            self.parents, self.vias = [], []

    def drop_edges(self) -> None:
        self.keep_edges = False
        self.src, self.dst, self.tr = [], [], []

    @property
    def pending(self) -> bool:
        return bool(self.dead or self.stuck or self.src or self.parents)

    def flush(
        self,
        dead: list[Any],
        stuck: list[Any],
        edges: Sequence[list[Any]],
        parents: Any,
        vias: Any,
    ) -> None:
        """Append the buffered records, as arrays, to the explorer's lists and links."""
        self.flush_links(parents, vias)
        if self.dead:
            dead.append(np.array(self.dead, dtype=np.int64))
            self.dead = []
        if self.stuck:
            stuck.append(np.array(self.stuck, dtype=np.int64))
            self.stuck = []
        if self.src:
            for lst, vals in zip(edges, (self.src, self.dst, self.tr), strict=True):
                lst.append(np.array(vals, dtype=np.int32))
            self.src, self.dst, self.tr = [], [], []


def _known(out: Sequence[Candidate], index: Any) -> dict[int, int]:
    """The state numbers, from the sorted levels of the visited ``index``, of the candidates'
    keys that are not in its dict level (:attr:`_Index.fresh`); keys found nowhere are left
    out."""
    if not (index.keys.size or index.pkeys.size):
        return {}
    fresh = index.fresh
    miss = list({c[4] for c in out if c[4] not in fresh})
    if not miss:
        return {}
    known: dict[int, int] = index.search_sorted(miss)
    return known


def _collision(what: str) -> None:
    from pnl.compiler.analysis.statespace import HashCollision

    raise HashCollision(what)


def _no_fire(ms: Sequence[Marking]) -> FireResult:
    raise AssertionError("ThinStep.relayout was not called")
