"""Explicit-state exploration: the reachability graph of an untimed net.

The interface is the :class:`Explorer` protocol: ``explore(compiled, budget, progress)``
returns a :class:`StateSpace`.  A :class:`CompiledNet` is the successor function compiled from
a :class:`~pnl.ir.Net` into dense arrays (enabling thresholds, inhibitor thresholds, capacity
limits, change vectors), so the inner loop can be replaced by generated native code without
changing either side of the interface.

:class:`VectorExplorer` (the default) explores breadth first, one frontier chunk at a time,
with every transition tested on the whole chunk at once (numpy).  Markings are stored once,
bit-packed (:class:`Layout`): a place with a proven bound (P-invariants) gets just enough bits,
the others start with 2 bits and are widened (the store re-packed) when a marking needs more.
The visited set is a sorted array of 64-bit keys with the state index beside it: the key is
the packed marking itself when it fits one word (exact), else a random linear hash of the
words; every hash hit is verified against the stored marking, so a collision can never merge
two states: it raises :class:`HashCollision` and :func:`explore` retries with another hash.
Chunks of a few markings (thin BFS layers, common on nets without P-invariant bounds) take
the thin step of :mod:`pnl.compiler.analysis.thin` instead: generated Python code and a dict level
of
the visited index, with the vector step's results state for state.

States are numbered in breadth-first order, so ``parent`` links give shortest firing
sequences (:meth:`StateSpace.path`).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 2); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> ss = explore(compile_net(b.build()))
>>> ss.n_states, ss.n_edges, ss.complete, ss.markings.tolist()
(3, 2, True, [[2, 0], [1, 1], [0, 2]])
>>> [ss.net.labels[t] for t in ss.path(2)]
['T', 'T']
"""

from __future__ import annotations

import time
from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from pnl.compiler.analysis.memory import peak_rss_bytes
from pnl.compiler.analysis.thin import MAX_ROWS, MAX_TERMS, MIX1, MIX2, ThinStep
from pnl.firing import rules
from pnl.ir import Net

IntArray = npt.NDArray[np.int64]
Progress = Callable[[int, int, int], None]  # (states, frontier left, depth)
# (frontier chunk, its enabled matrix) -> the enabled transitions to fire (a sub-matrix)
Reducer = Callable[[IntArray, npt.NDArray[np.bool_]], npt.NDArray[np.bool_]]

_BIG = np.iinfo(np.int64).max // 4


@dataclass(frozen=True)
class CompiledNet:
    """The successor function of an untimed net as arrays (one row per transition).

    ``t`` is enabled in ``m`` iff ``m[need_idx[t]] >= need_val[t]`` (input and read arcs),
    ``m[inh_idx[t]] < inh_val[t]`` (inhibitor arcs) and ``m[cap_idx[t]] <= cap_val[t]``
    (capacities of output places, as :func:`pnl.firing.is_enabled`); firing adds
    ``delta[t]``.  ``sure[t]`` marks moves that count against a deadlock for sure (net moves
    without a host guard); ``move[t]`` marks moves of the net (not of the host).
    """

    n_places: int
    labels: tuple[str, ...]
    initial: IntArray
    delta: IntArray  # (T, P)
    need_idx: tuple[IntArray, ...]
    need_val: tuple[IntArray, ...]
    inh_idx: tuple[IntArray, ...]
    inh_val: tuple[IntArray, ...]
    cap_idx: tuple[IntArray, ...]
    cap_val: tuple[IntArray, ...]
    move: npt.NDArray[np.bool_]
    sure: npt.NDArray[np.bool_]
    bounds: tuple[int | None, ...] | None = None  # proven bounds (None: unknown) per place

    @property
    def n_transitions(self) -> int:
        return len(self.labels)

    def enabled(self, t: int, m: Sequence[int]) -> bool:
        """Scalar reference of the vector test (used by tests and replays)."""
        mm = np.asarray(m, dtype=np.int64)
        return bool(
            np.all(mm[self.need_idx[t]] >= self.need_val[t])
            and np.all(mm[self.inh_idx[t]] < self.inh_val[t])
            and np.all(mm[self.cap_idx[t]] <= self.cap_val[t])
        )


def compile_net(
    net: Net,
    uncapped: Collection[int] = (),
    move: Sequence[bool] | None = None,
    sure: Sequence[bool] | None = None,
    bounds: Sequence[int | None] | None = None,
) -> CompiledNet:
    """Compile ``net`` (its arcs and capacities; timing, guards and priorities are ignored):
    the arrays of the :func:`pnl.firing.rules` of its transitions (``uncapped`` ones skip the
    capacity check).

    ``bounds`` are *proven* upper bounds of the places (e.g. from P-invariants, ``None`` when
    unknown): they size the bit fields of the packed markings; the fields of the other places
    start small and are widened when a marking needs it.
    """
    n_p, n_t = len(net.places), len(net.transitions)
    delta = np.zeros((n_t, n_p), dtype=np.int64)
    need_i: list[IntArray] = []
    need_v: list[IntArray] = []
    inh_i: list[IntArray] = []
    inh_v: list[IntArray] = []
    cap_i: list[IntArray] = []
    cap_v: list[IntArray] = []
    for ti, r in enumerate(rules(net, uncapped)):
        for p, d in r.change:
            delta[ti, p] = d
        for store_i, store_v, arcs in (
            (need_i, need_v, r.need),
            (inh_i, inh_v, r.inhibit),
            (cap_i, cap_v, r.room),
        ):
            store_i.append(np.array([p for p, _ in arcs], dtype=np.int64))
            store_v.append(np.array([w for _, w in arcs], dtype=np.int64))
    return CompiledNet(
        n_places=n_p,
        labels=tuple(t.name for t in net.transitions),
        initial=np.array(net.initial_marking(), dtype=np.int64),
        delta=delta,
        need_idx=tuple(need_i),
        need_val=tuple(need_v),
        inh_idx=tuple(inh_i),
        inh_val=tuple(inh_v),
        cap_idx=tuple(cap_i),
        cap_val=tuple(cap_v),
        move=np.array(move if move is not None else [True] * n_t, dtype=bool),
        sure=np.array(sure if sure is not None else [True] * n_t, dtype=bool),
        bounds=None if bounds is None else tuple(None if b is None else int(b) for b in bounds),
    )


@dataclass(frozen=True)
class Budget:
    """Limits of one exploration.  ``None`` means unlimited."""

    max_states: int | None = None
    timeout: float | None = None
    keep_edges: bool = True
    max_stored_edges: int = 20_000_000  # ~10 bytes each; beyond it edges are counted only
    max_bytes: int | None = 4_000_000_000  # what the process may gain (see compiler.memory)
    rss_base: int | None = None  # peak resident size it counts from (default: at the start)
    # ``stop(rows, first)`` sees each batch of new markings (dense rows; ``first`` is the
    # state index of the first row; the initial marking is the batch at 0); the exploration
    # stops at the first row where it returns True.  States are stored in BFS order, so
    # that row has minimal depth: ``StateSpace.hit`` is its index.
    stop: Callable[[IntArray, int], npt.NDArray[np.bool_]] | None = None


@dataclass
class StateSpace:
    """The result of an exploration (possibly partial: see ``complete`` and ``reason``)."""

    net: CompiledNet
    data: npt.NDArray[Any]  # (n, P) markings, or (n, words) packed by `layout`; BFS order
    parent: npt.NDArray[np.int32]  # -1 for the initial marking
    via: npt.NDArray[np.int32]  # transition from the parent
    n_edges: int  # (marking, transition) firings from explored markings
    edges: tuple[npt.NDArray[np.int32], npt.NDArray[np.int32], npt.NDArray[np.int32]] | None
    dead: npt.NDArray[np.int64]  # markings where nothing at all is enabled
    stuck: npt.NDArray[np.int64]  # markings where no sure net move is enabled (superset)
    complete: bool
    reason: str | None = None  # why it is not complete
    seconds: float = 0.0
    explored: int = 0  # markings whose successors were all computed
    depth: int = 0
    stats: dict[str, int] = field(default_factory=dict)
    layout: Layout | None = None
    hit: int | None = None  # the first marking satisfying Budget.stop, if it stopped there
    _dense: npt.NDArray[Any] | None = field(default=None, repr=False)

    @property
    def n_states(self) -> int:
        return int(self.data.shape[0])

    @property
    def markings(self) -> npt.NDArray[Any]:
        """All markings as a dense ``(n, P)`` array (unpacked once, on first use)."""
        if self.layout is None:
            return self.data
        if self._dense is None:
            self._dense = self.layout.unpack(self.data)
        return self._dense

    def column(self, p: int) -> npt.NDArray[Any]:
        """The tokens of place ``p`` in every marking (no full unpacking)."""
        if self.layout is None:
            col: npt.NDArray[Any] = self.data[:, p]
            return col
        return self.layout.column(self.data, p)

    def rows(self, idx: npt.NDArray[Any]) -> npt.NDArray[Any]:
        """The markings with indices ``idx`` as a dense array."""
        if self.layout is None:
            out: npt.NDArray[Any] = self.data[idx]
            return out
        return self.layout.unpack(self.data[idx])

    def column_max(self) -> npt.NDArray[np.int64]:
        """The largest token count of every place."""
        n_p = self.net.n_places
        if self.n_states == 0:
            return np.zeros(n_p, dtype=np.int64)
        return np.array([int(self.column(p).max()) for p in range(n_p)], dtype=np.int64)

    @property
    def view(self) -> ColumnView:
        """Column access for :func:`pnl.compiler.analysis.predicates.holds_on` without unpacking."""
        return ColumnView(self)

    def path(self, i: int) -> list[int]:
        """The transitions of a shortest firing sequence from the initial marking to ``i``."""
        out: list[int] = []
        while self.parent[i] >= 0:
            out.append(int(self.via[i]))
            i = int(self.parent[i])
        out.reverse()
        return out

    def marking(self, i: int) -> tuple[int, ...]:
        return tuple(int(v) for v in self.rows(np.array([i]))[0])

    def bytes_per_state(self) -> float:
        """Bytes allocated per stored state: markings, visited index, BFS links (the spare
        capacity of the growable arrays included; edges and transient buffers excluded)."""

        def alloc(a: npt.NDArray[Any]) -> int:
            base = a.base if isinstance(a.base, np.ndarray) else None
            return int(base.nbytes if base is not None else a.nbytes)

        total = alloc(self.data) + alloc(self.parent) + alloc(self.via)
        total += self.stats.get("index_bytes", 0)
        return total / max(1, self.n_states)

    def to_networkx(self) -> Any:
        """The reachability graph as a ``networkx.MultiDiGraph``.

        Nodes are state indices with attribute ``marking``; edges carry ``transition``
        (its name).  Needs the stored edges (``Budget.keep_edges``).
        """
        import networkx as nx

        if self.edges is None:
            raise ValueError("the edges were not stored (budget); re-explore with keep_edges")
        g = nx.MultiDiGraph()
        dense = self.markings
        for i in range(self.n_states):
            g.add_node(i, marking=tuple(int(v) for v in dense[i]))
        src, dst, tr = self.edges
        labels = self.net.labels
        g.add_edges_from(
            (int(s), int(d), {"transition": labels[int(t)]})
            for s, d, t in zip(src, dst, tr, strict=True)
        )
        return g


class ColumnView:
    """``view[:, p]`` is a column and ``view.shape`` the shape, as for a dense array."""

    def __init__(self, ss: StateSpace) -> None:
        self.ss = ss
        self.shape = (ss.n_states, ss.net.n_places)

    def __getitem__(self, key: tuple[slice, int]) -> npt.NDArray[Any]:
        rows, p = key
        if rows != slice(None):
            raise IndexError("only whole columns: view[:, p]")
        return self.ss.column(p)


_MIX1, _MIX2 = np.uint64(MIX1), np.uint64(MIX2)


def mix64(words: npt.NDArray[np.uint64]) -> npt.NDArray[np.uint64]:
    """splitmix64's finaliser on every word: a bijection of 64-bit words that spreads each
    bit over all bits.  The key of a marking of several words is ``sum(mix64(w) * c)`` with
    random odd ``c``: without the mixing, two markings that differ in the high bits of two
    words collide with a probability of up to 2**-(64 - shift), whatever ``c`` is (found on a
    two-cell robot model, where all three hashes collided).  A bijection keeps the property
    that markings differing in one word never collide.

    >>> w = np.array([[0, 1, 2**63]], dtype=np.uint64)
    >>> [hex(int(x)) for x in mix64(w)[0]]
    ['0x0', '0x5692161d100b05e5', '0x25c26ea579cea98a']
    """
    with np.errstate(over="ignore"):
        x = words ^ (words >> np.uint64(30))
        x = x * _MIX1
        x = x ^ (x >> np.uint64(27))
        x = x * _MIX2
        out: npt.NDArray[np.uint64] = x ^ (x >> np.uint64(31))
    return out


STOPPED = "stopped at a marking satisfying the stop condition"  # StateSpace.reason


class HashCollision(Exception):
    """Two different markings got the same 64-bit key (retry with another hash)."""


class Explorer(Protocol):
    """Anything that computes a :class:`StateSpace` from a :class:`CompiledNet`."""

    def explore(
        self, net: CompiledNet, budget: Budget, progress: Progress | None = None
    ) -> StateSpace: ...


def _dtype_for(maxval: int) -> npt.DTypeLike:
    if maxval < 256:
        return np.uint8
    if maxval < 65536:
        return np.uint16
    if maxval < 2**31:
        return np.int32
    return np.int64


class _Store:
    """A growable (n, P) array of markings in the smallest dtype that fits."""

    def __init__(self, n_places: int) -> None:
        self.arr: npt.NDArray[Any] = np.zeros((1024, n_places), dtype=np.uint8)
        self.n = 0

    def append(self, rows: IntArray) -> None:
        k = rows.shape[0]
        if k == 0:
            return
        mx = int(rows.max()) if rows.size else 0
        need_dt = np.result_type(self.arr.dtype, _dtype_for(mx))
        if need_dt != self.arr.dtype:
            self.arr = self.arr.astype(need_dt)
        if self.n + k > self.arr.shape[0]:
            new = np.zeros((max(2 * self.arr.shape[0], self.n + k), self.arr.shape[1]), need_dt)
            new[: self.n] = self.arr[: self.n]
            self.arr = new
        self.arr[self.n : self.n + k] = rows
        self.n += k

    def rows(self, lo: int, hi: int) -> IntArray:
        return self.arr[lo:hi].astype(np.int64)

    def take(self, idx: npt.NDArray[Any]) -> npt.NDArray[Any]:
        out: npt.NDArray[Any] = self.arr[idx]
        return out

    def final(self) -> npt.NDArray[Any]:
        return self.arr[: self.n]  # a view: no copy at the peak


class Layout:
    """Bit fields for markings whose every place has a proven bound.

    Each place gets ``bit_length(bound)`` bits inside one 64-bit word (a field never straddles
    two words, and a word holds at most 63 bits so that packing in int64 cannot overflow).

    >>> lay = Layout([1, 5, 1])
    >>> w = lay.pack(np.array([[1, 5, 0]]))
    >>> lay.words, lay.unpack(w).tolist()
    (1, [[1, 5, 0]])
    """

    def __init__(self, bounds: Sequence[int]) -> None:
        self.n_places = len(bounds)
        self.word: list[int] = []
        self.shift: list[int] = []
        self.mask: list[int] = []
        used = 0
        w = 0
        for b in bounds:
            width = max(1, int(b).bit_length())
            if used + width > 63:
                w += 1
                used = 0
            self.word.append(w)
            self.shift.append(used)
            self.mask.append((1 << width) - 1)
            used += width
        self.words = w + 1 if bounds else 0
        self._groups: list[tuple[IntArray, IntArray]] = []
        for k in range(self.words):
            ps = [p for p in range(self.n_places) if self.word[p] == k]
            weights = [1 << self.shift[p] for p in ps]
            self._groups.append((np.array(ps, dtype=np.int64), np.array(weights, dtype=np.int64)))

    def pack(self, rows: IntArray) -> npt.NDArray[np.uint64]:
        out = np.empty((rows.shape[0], self.words), dtype=np.uint64)
        for k, (ps, weights) in enumerate(self._groups):
            out[:, k] = np.asarray(rows[:, ps] @ weights).astype(np.uint64)
        return out

    def column(self, words: npt.NDArray[np.uint64], p: int) -> IntArray:
        col = (words[:, self.word[p]] >> np.uint64(self.shift[p])) & np.uint64(self.mask[p])
        return col.astype(np.int64)

    def unpack(self, words: npt.NDArray[np.uint64]) -> IntArray:
        out = np.empty((words.shape[0], self.n_places), dtype=np.int64)
        for p in range(self.n_places):
            out[:, p] = self.column(words, p)
        return out


class _PackedStore:
    """A growable (n, words) array of packed markings (see :class:`Layout`)."""

    def __init__(self, layout: Layout) -> None:
        self.layout = layout
        self.arr: npt.NDArray[np.uint64] = np.zeros((1024, layout.words), dtype=np.uint64)
        self.n = 0
        self._flat: npt.NDArray[np.uint64] | None = None

    def append(self, words: npt.NDArray[Any]) -> None:
        k = words.shape[0]
        if self.n + k > self.arr.shape[0]:
            new = np.zeros((max(2 * self.arr.shape[0], self.n + k), self.layout.words), np.uint64)
            new[: self.n] = self.arr[: self.n]
            self.arr = new
        self.arr[self.n : self.n + k] = words
        self.n += k

    def push(self, words: int | tuple[int, ...]) -> None:
        """Append one packed marking (``int`` for one word, else a tuple of words)."""
        if self.n == self.arr.shape[0]:
            new = np.zeros((2 * self.arr.shape[0], self.layout.words), np.uint64)
            new[: self.n] = self.arr[: self.n]
            self.arr = new
        if self.layout.words == 1:
            if self._flat is None or self._flat.base is not self.arr:
                self._flat = self.arr.reshape(-1)  # a view: 1-d stores cost a fifth
            self._flat[self.n] = words
        else:
            self.arr[self.n] = words
        self.n += 1

    def rows(self, lo: int, hi: int) -> IntArray:
        return self.layout.unpack(self.arr[lo:hi])

    def take(self, idx: npt.NDArray[Any]) -> npt.NDArray[Any]:
        out: npt.NDArray[Any] = self.arr[idx]
        return out

    def final(self) -> npt.NDArray[Any]:
        return self.arr[: self.n]  # a view: no copy at the peak


class _ArcTable:
    """All arcs of one kind as flat columns, grouped by transition.

    ``all_true(F, op)`` is the ``(rows, transitions)`` matrix of
    ``all(op(F[:, p], w) for (p, w) in arcs of t)`` (True for a transition without arcs).
    """

    def __init__(self, idx: Sequence[IntArray], val: Sequence[IntArray], n_t: int) -> None:
        self.n_t = n_t
        ts = [t for t in range(n_t) if len(idx[t])]
        self.ts = np.array(ts, dtype=np.int64)
        self.p = np.concatenate([idx[t] for t in ts]) if ts else np.zeros(0, np.int64)
        self.w = np.concatenate([val[t] for t in ts]) if ts else np.zeros(0, np.int64)
        lens = [len(idx[t]) for t in ts]
        self.starts = np.cumsum([0] + lens[:-1]).astype(np.int64)
        self.n_arcs = int(self.p.size)
        self.full = len(ts) == n_t

    def all_true(self, frontier: IntArray, op: Any) -> npt.NDArray[np.bool_]:
        n = frontier.shape[0]
        if self.n_arcs == 0:
            return np.ones((n, self.n_t), dtype=bool)
        ok = op(frontier[:, self.p], self.w)
        red = np.logical_and.reduceat(ok, self.starts, axis=1)
        if self.full:
            return red
        out = np.ones((n, self.n_t), dtype=bool)
        out[:, self.ts] = red
        return out


class _Grow:
    """A growable 1-d array."""

    def __init__(self, dtype: npt.DTypeLike) -> None:
        self.arr: npt.NDArray[Any] = np.zeros(1024, dtype=dtype)
        self.n = 0

    def append(self, vals: npt.NDArray[Any]) -> None:
        k = vals.size
        if self.n + k > self.arr.size:
            new = np.zeros(max(2 * self.arr.size, self.n + k), dtype=self.arr.dtype)
            new[: self.n] = self.arr[: self.n]
            self.arr = new
        self.arr[self.n : self.n + k] = vals
        self.n += k

    def push(self, val: int) -> None:
        if self.n == self.arr.size:
            new = np.zeros(2 * self.arr.size, dtype=self.arr.dtype)
            new[: self.n] = self.arr
            self.arr = new
        self.arr[self.n] = val
        self.n += 1

    def final(self) -> npt.NDArray[Any]:
        return self.arr[: self.n]  # a view: no copy at the peak


class _Index:
    """Sorted 64-bit keys -> state index, in two levels so that inserts stay cheap.

    New keys go to a small sorted ``pending`` level, merged into the main level when it
    grows past an eighth of it; a lookup searches both.

    The thin step (:class:`pnl.compiler.analysis.thin.ThinStep`) inserts one key at a time, into a
    third level: the dict ``fresh``, where a lookup costs a fraction of a microsecond against
    several for any numpy call.  Keys move between the dict and the sorted levels when what
    the current mix of steps pays for the split exceeds what the move costs: the dict goes
    to the sorted levels when vector lookups have probed it for as many keys as it holds (or
    when it holds more than ``fresh_max`` keys), the sorted levels go to the dict when thin
    chunks have searched them about ``n_sorted / 64`` times.  Every key is in one level.
    """

    FRESH_BYTES = 112  # a dict entry with its two int objects, measured on CPython 3.11
    FRESH_MAX = 1 << 20

    def __init__(self, keys: npt.NDArray[np.uint64], idx: npt.NDArray[np.int32]) -> None:
        self.keys, self.idx = keys, idx
        self.pkeys = np.zeros(0, dtype=np.uint64)
        self.pidx = np.zeros(0, dtype=np.int32)
        self.fresh: dict[int, int] = {}
        self.fresh_max = self.FRESH_MAX
        self.fresh_probes = 0  # keys that vector lookups searched in `fresh`
        self.sorted_searches = 0  # thin lookups in the sorted levels

    @property
    def nbytes(self) -> int:
        arrays = self.keys.nbytes + self.idx.nbytes + self.pkeys.nbytes + self.pidx.nbytes
        return int(arrays + len(self.fresh) * self.FRESH_BYTES)

    @property
    def n_sorted(self) -> int:
        return int(self.keys.size + self.pkeys.size)

    def rekeyed(self, keys: npt.NDArray[np.uint64]) -> _Index:
        """The same index under new keys (``keys[i]`` of state ``i``), levels kept."""
        in_fresh = np.zeros(keys.size, dtype=bool)
        fi = np.fromiter(self.fresh.values(), dtype=np.int64, count=len(self.fresh))
        in_fresh[fi] = True
        rest = np.flatnonzero(~in_fresh)
        order = rest[np.argsort(keys[rest], kind="stable")]
        out = _Index(keys[order], order.astype(np.int32))
        out.fresh = dict(zip(keys[fi].tolist(), fi.tolist(), strict=True))
        return out

    def flush_fresh(self) -> None:
        """Move the ``fresh`` level into the sorted levels."""
        n = len(self.fresh)
        self.fresh_probes = 0
        if n == 0:
            return
        keys = np.fromiter(self.fresh.keys(), dtype=np.uint64, count=n)
        idx = np.fromiter(self.fresh.values(), dtype=np.int32, count=n)
        self.fresh = {}
        order = np.argsort(keys, kind="stable")
        self._insert(keys[order], idx[order])

    def search_sorted(self, keys: list[int]) -> dict[int, int]:
        """``{key: state}`` for the ``keys`` found in the sorted levels (for the thin step);
        moves the sorted levels into ``fresh`` when such searches have cost enough."""
        found, hit = self.lookup(np.array(keys, dtype=np.uint64), fresh=False)
        out = {k: i for k, f, i in zip(keys, found.tolist(), hit.tolist(), strict=True) if f}
        self.sorted_searches += 1
        n = self.n_sorted
        if 64 * self.sorted_searches > n and n + len(self.fresh) <= self.fresh_max:
            for k, ix in ((self.keys, self.idx), (self.pkeys, self.pidx)):
                self.fresh.update(zip(k.tolist(), ix.tolist(), strict=True))
            self.keys, self.idx = self.keys[:0], self.idx[:0]
            self.pkeys, self.pidx = self.pkeys[:0], self.pidx[:0]
            self.sorted_searches = 0
            self.fresh_probes = 0
        return out

    def lookup(
        self, keys: npt.NDArray[np.uint64], fresh: bool = True
    ) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.int32]]:
        out = np.full(keys.size, -1, dtype=np.int32)
        found = np.zeros(keys.size, dtype=bool)
        for k, ix in ((self.keys, self.idx), (self.pkeys, self.pidx)):
            if k.size == 0:
                continue
            pos = np.minimum(np.searchsorted(k, keys), k.size - 1)
            hit = (k[pos] == keys) & ~found
            out[hit] = ix[pos[hit]]
            found |= hit
        if fresh and self.fresh and not found.all():
            miss = np.flatnonzero(~found)
            self.fresh_probes += miss.size
            get = self.fresh.get
            got = np.array([get(k, -1) for k in keys[miss].tolist()], dtype=np.int32)
            out[miss] = got
            found[miss] = got >= 0
        return found, out

    def add(self, keys: npt.NDArray[np.uint64], idx: npt.NDArray[np.int32]) -> None:
        """Add sorted, new ``keys``."""
        if self.fresh and self.fresh_probes >= len(self.fresh):
            self.flush_fresh()
        self._insert(keys, idx)

    def _insert(self, keys: npt.NDArray[np.uint64], idx: npt.NDArray[np.int32]) -> None:
        ins = np.searchsorted(self.pkeys, keys)
        self.pkeys = np.insert(self.pkeys, ins, keys)
        self.pidx = np.insert(self.pidx, ins, idx)
        if self.pkeys.size > max(4096, self.keys.size // 8):
            ins = np.searchsorted(self.keys, self.pkeys)
            self.keys = np.insert(self.keys, ins, self.pkeys)
            self.idx = np.insert(self.idx, ins, self.pidx)
            self.pkeys = np.zeros(0, dtype=np.uint64)
            self.pidx = np.zeros(0, dtype=np.int32)


class VectorExplorer:
    """Breadth-first exploration vectorised over frontier chunks (see the module doc)."""

    def __init__(
        self,
        chunk: int = 16384,
        seed: int = 0x5EED,
        loop_max_transitions: int = 40,
        thin_rows: int = MAX_ROWS,
        thin_after: int = 64,
        reducer: Reducer | None = None,
    ) -> None:
        self.chunk = chunk
        self.seed = seed
        # ``reducer(frontier, enabled) -> fired``: the enabled transitions to fire in each
        # marking of a chunk (a partial-order reduction, :mod:`pnl.compiler.analysis.stubborn`);
        # dead
        # and stuck markings are still judged on all enabled transitions.  It needs the
        # enabled matrix, so it turns off the per-transition loop and the thin step.
        self.reducer = reducer
        if reducer is not None:
            thin_rows, loop_max_transitions = 0, -1
        # chunks of at most this many markings take the thin step (0: never), once more than
        # `thin_after` such chunks were seen (generating its code costs ~100 vector chunks
        # on large nets: small spaces never pay it)
        self.thin_rows = thin_rows
        self.thin_after = thin_after
        # few transitions: one vector pass per transition; many: one pass over all arcs
        self.loop_max_transitions = loop_max_transitions

    def explore(
        self, net: CompiledNet, budget: Budget = Budget(), progress: Progress | None = None
    ) -> StateSpace:
        t0 = time.monotonic()
        n_p, n_t = net.n_places, net.n_transitions
        rng = np.random.default_rng(self.seed)

        # bit fields: proven bounds where known, else a small field widened on demand
        known = net.bounds if net.bounds is not None else (None,) * n_p
        cur = [
            int(b) if b is not None else (1 << max(2, int(net.initial[p]).bit_length())) - 1
            for p, b in enumerate(known)
        ]
        dyn = np.array([p for p in range(n_p) if known[p] is None], dtype=np.int64)
        cur_dyn = np.array([cur[p] for p in dyn.tolist()], dtype=np.int64)
        layout: Layout | None = Layout(cur) if n_p else None

        def key_setup(lay: Layout | None) -> tuple[bool, npt.NDArray[np.uint64]]:
            words = lay.words if lay is not None else 1
            wc = rng.integers(1, 2**63, size=max(1, words), dtype=np.uint64)
            return lay is not None and lay.words == 1, wc * np.uint64(2) + np.uint64(1)

        exact, wcoef = key_setup(layout)  # exact: the key is the packed marking itself

        def encode(rows: IntArray) -> tuple[npt.NDArray[np.uint64], npt.NDArray[Any]]:
            """(64-bit keys, what the store keeps) for a batch of markings."""
            if layout is None:
                return np.zeros(rows.shape[0], dtype=np.uint64), rows
            words = layout.pack(rows)
            if exact:
                return words[:, 0].copy(), words
            with np.errstate(over="ignore"):
                wk: npt.NDArray[np.uint64] = (mix64(words) * wcoef).sum(axis=1, dtype=np.uint64)
            return wk, words

        store: _Store | _PackedStore = _PackedStore(layout) if layout else _Store(n_p)
        init = net.initial.reshape(1, n_p)
        init_key, init_pay = encode(init)
        store.append(init_pay)
        index = _Index(init_key[:0], np.zeros(0, dtype=np.int32))
        index.fresh[int(init_key[0])] = 0
        parents = _Grow(np.int32)
        vias = _Grow(np.int32)
        parents.append(np.array([-1], dtype=np.int32))
        vias.append(np.array([-1], dtype=np.int32))
        e_src: list[npt.NDArray[np.int32]] = []
        e_dst: list[npt.NDArray[np.int32]] = []
        e_tr: list[npt.NDArray[np.int32]] = []
        keep_edges = budget.keep_edges
        stored_edges = 0
        n_edges = 0
        dead: list[IntArray] = []
        stuck: list[IntArray] = []
        complete = True
        reason: str | None = None
        lo, layer_end, depth = 0, 1, 0
        stop = budget.stop

        def first_stop(rows: IntArray, base: int) -> int | None:
            """The state index of the first of the new markings ``rows`` (stored from
            ``base`` on) that satisfies the stop condition."""
            assert stop is not None
            sat = np.flatnonzero(stop(rows, base))
            return base + int(sat[0]) if sat.size else None

        hit = first_stop(init, 0) if stop is not None else None
        if hit is not None:
            complete, reason = False, STOPPED
            lo = store.n  # nothing to explore
        last_progress = 0.0
        explored = 0
        max_states = budget.max_states
        need_t = _ArcTable(net.need_idx, net.need_val, n_t)
        inh_t = _ArcTable(net.inh_idx, net.inh_val, n_t)
        cap_t = _ArcTable(net.cap_idx, net.cap_val, n_t)
        sure_any = bool(net.sure.any())
        single = [len(ix) == 1 for ix in net.need_idx]
        loop_path = n_t <= self.loop_max_transitions

        def widen(mx: IntArray) -> tuple[_PackedStore, _Index]:
            """A field is too narrow: widen it, re-pack the store, re-key the index."""
            nonlocal cur_dyn, layout, exact, wcoef, store, index
            for j, p in enumerate(dyn.tolist()):
                if mx[j] >= 1 << 62:  # a field holds at most 62 bits (a word 63)
                    raise OverflowError(f"a marking has {int(mx[j])} tokens in place {p}")
                if mx[j] > cur[p]:
                    width = max(int(mx[j]).bit_length() + 1, 2 * cur[p].bit_length())
                    cur[p] = (1 << min(width, 62)) - 1
            cur_dyn = np.array([cur[p] for p in dyn.tolist()], dtype=np.int64)
            old_store = store
            layout = Layout(cur)
            exact, wcoef = key_setup(layout)
            store = _PackedStore(layout)
            all_keys = []
            for b0 in range(0, old_store.n, 65536):
                ks, pay = encode(old_store.rows(b0, min(old_store.n, b0 + 65536)))
                store.append(pay)
                all_keys.append(ks)
            del old_store
            ak = np.concatenate(all_keys)
            index = index.rekeyed(ak)
            if thin is not None:
                thin.relayout(layout, dyn.tolist(), cur, exact, wcoef)
            return store, index

        thin: ThinStep | None = None
        thin_seen = 0 if layout is not None and n_p * n_t <= MAX_TERMS else -(2**62)
        tdtype = np.int32
        # bound the candidate arrays (chunk x enabled x places x 8 bytes) to a few MB
        width = max(1, n_p * n_t, need_t.n_arcs + inh_t.n_arcs + cap_t.n_arcs)
        chunk = min(self.chunk, max(64, 4_000_000 // width))
        if budget.max_bytes is not None:  # and the temporaries of a step to a tenth of the budget
            chunk = min(chunk, max(64, budget.max_bytes // (10 * 8 * 4 * width)))

        rss0 = budget.rss_base if budget.rss_base is not None else peak_rss_bytes()
        rss_gain, rss_read = 0, 0.0  # the peak is read at most every 20 ms (thin steps are short)
        while lo < store.n:
            if budget.timeout is not None and time.monotonic() - t0 > budget.timeout:
                complete, reason = False, f"timeout after {budget.timeout:g} s"
                break
            if budget.max_bytes is not None:
                held = store.arr.nbytes + index.nbytes + parents.arr.nbytes + vias.arr.nbytes
                if time.monotonic() - rss_read > 0.02:
                    rss_gain, rss_read = peak_rss_bytes() - rss0, time.monotonic()
                held = max(held, rss_gain)  # what the process gained: edges too
                grow = max(store.arr.nbytes, index.nbytes, parents.arr.nbytes, vias.arr.nbytes)
                # the next doubling of an array, the next steps and a merge of the index fit
                if held + 2 * grow > 0.8 * budget.max_bytes:
                    complete = False
                    reason = f"memory budget of {budget.max_bytes / 1e6:.0f} MB reached"
                    break
            hi = min(lo + chunk, layer_end)
            nf = hi - lo
            if thin is None and nf <= self.thin_rows:
                thin_seen += 1
                if thin_seen > self.thin_after and layout is not None:
                    thin = ThinStep(net, transition_major=loop_path, keep_edges=keep_edges)
                    thin.relayout(layout, dyn.tolist(), cur, exact, wcoef)
            if thin is not None and nf <= self.thin_rows:
                # a thin layer: Python beats numpy's cost per call (see pnl.compiler.analysis.thin)
                base = store.n
                fired, n_kept, full = thin.step(
                    lo, hi, store, index, parents, vias, max_states, widen
                )
                if stop is not None and store.n > base:
                    hit = first_stop(store.rows(base, store.n), base)
                    if hit is not None:
                        complete, reason = False, STOPPED
                n_edges += fired
                if full:
                    complete = False
                    reason = f"state budget of {max_states} markings reached"
                stored_edges += n_kept
                if stored_edges > budget.max_stored_edges and keep_edges:
                    keep_edges = False
                    e_src, e_dst, e_tr = [], [], []
                    thin.drop_edges()
            else:
                if thin is not None and thin.pending:
                    thin.flush(dead, stuck, (e_src, e_dst, e_tr), parents, vias)
                frontier = store.rows(lo, hi)
                if loop_path:
                    cand_l: list[IntArray] = []
                    src_l: list[IntArray] = []
                    tr_l: list[IntArray] = []
                    count = np.zeros(nf, dtype=np.int64)
                    sure = np.zeros(nf, dtype=np.int64)
                    for t in range(n_t):
                        nidx = net.need_idx[t]
                        if single[t]:
                            mask = frontier[:, nidx[0]] >= net.need_val[t][0]
                        elif len(nidx):
                            mask = np.all(frontier[:, nidx] >= net.need_val[t], axis=1)
                        else:
                            mask = np.ones(nf, dtype=bool)
                        if len(net.inh_idx[t]):
                            mask &= np.all(frontier[:, net.inh_idx[t]] < net.inh_val[t], axis=1)
                        if len(net.cap_idx[t]):
                            mask &= np.all(frontier[:, net.cap_idx[t]] <= net.cap_val[t], axis=1)
                        r = np.flatnonzero(mask)
                        if r.size == 0:
                            continue
                        count[r] += 1
                        if net.sure[t]:
                            sure[r] += 1
                        cand_l.append(frontier[r] + net.delta[t])
                        src_l.append(r)
                        tr_l.append(np.full(r.size, t, dtype=np.int64))
                    rows = np.concatenate(src_l) if src_l else np.zeros(0, np.int64)
                    ts = np.concatenate(tr_l) if tr_l else np.zeros(0, np.int64)
                else:
                    # every transition on every marking of the chunk at once: one column per
                    # arc, then an AND over each transition's arcs (see _ArcTable)
                    en = need_t.all_true(frontier, np.greater_equal)
                    if inh_t.n_arcs:
                        en &= inh_t.all_true(frontier, np.less)
                    if cap_t.n_arcs:
                        en &= cap_t.all_true(frontier, np.less_equal)
                    count = en.sum(axis=1)
                    sure = en[:, net.sure].sum(axis=1) if sure_any else np.zeros(nf, np.int64)
                    if self.reducer is not None:
                        en = self.reducer(frontier, en)
                    rows, ts = np.nonzero(en)
                dead.append(np.flatnonzero(count == 0) + lo)
                stuck.append(np.flatnonzero(sure == 0) + lo)
                n_edges += int(count.sum()) if self.reducer is None else int(rows.size)
                # chunks never straddle a BFS layer, so any order of the candidates keeps the
                # FIFO of states a breadth-first queue
                if rows.size:
                    if loop_path:
                        cand = np.concatenate(cand_l)
                    else:
                        cand = frontier[rows] + net.delta[ts]
                    src = (rows + lo).astype(np.int32)
                    tr = ts.astype(tdtype)
                    if dyn.size:
                        mx = cand[:, dyn].max(axis=0)
                        if bool((mx > cur_dyn).any()):
                            widen(mx)
                    if cand.size and int(cand.min()) < 0:
                        raise AssertionError("negative marking: compiled net is inconsistent")
                    keys, payload = encode(cand)
                    # group equal keys first: one lookup per distinct successor, with sorted
                    # needles (numpy's binary search then walks the index with locality)
                    order = np.argsort(keys, kind="stable")
                    sk = keys[order]
                    first = np.ones(sk.size, dtype=bool)
                    first[1:] = sk[1:] != sk[:-1]
                    group = np.cumsum(first) - 1  # group id of each sorted candidate
                    heads = order[first]  # first candidate (lowest position) of each group
                    if not exact and not np.array_equal(payload[order], payload[heads[group]]):
                        raise HashCollision("collision inside a frontier chunk")
                    ukeys = sk[first]
                    found, hit_idx = index.lookup(ukeys)
                    if not exact and found.any():
                        if not np.array_equal(store.take(hit_idx[found]), payload[heads[found]]):
                            raise HashCollision("collision with a stored marking")
                    dst_u = hit_idx.astype(np.int64)
                    newg = np.flatnonzero(~found)
                    if newg.size:
                        # number new states by first appearance (source-major: a BFS queue)
                        appear = newg[np.argsort(heads[newg], kind="stable")]
                        n_new = appear.size
                        allowed = n_new
                        if max_states is not None and store.n + n_new > max_states:
                            allowed = max(0, max_states - store.n)
                            complete = False
                            reason = f"state budget of {max_states} markings reached"
                        base = store.n
                        kept = appear[:allowed]
                        dst_u[kept] = base + np.arange(allowed)
                        dst_u[appear[allowed:]] = -1
                        hk = heads[kept]
                        if stop is not None and allowed:
                            hit = first_stop(cand[hk], base)
                            if hit is not None:
                                complete, reason = False, STOPPED
                        store.append(payload[hk])
                        parents.append(src[hk])
                        vias.append(tr[hk].astype(np.int32))
                        ins = np.sort(kept)  # group ids are in key order
                        index.add(ukeys[ins], dst_u[ins].astype(np.int32))
                    dst = np.empty(keys.size, dtype=np.int32)
                    dst[order] = dst_u[group]
                    if keep_edges:
                        ok = dst >= 0
                        e_src.append(src[ok])
                        e_dst.append(dst[ok])
                        e_tr.append(tr[ok])
                        stored_edges += int(ok.sum())
                        if stored_edges > budget.max_stored_edges:
                            keep_edges = False
                            e_src, e_dst, e_tr = [], [], []
                            if thin is not None:
                                thin.drop_edges()
            explored += nf
            lo = hi
            if lo == layer_end:
                layer_end = store.n
                if lo < layer_end:
                    depth += 1
            if progress is not None and time.monotonic() - last_progress > 0.25:
                last_progress = time.monotonic()
                progress(store.n, store.n - lo, depth)
            if not complete:
                break

        if thin is not None:
            thin.flush(dead, stuck, (e_src, e_dst, e_tr), parents, vias)
        data = store.final()
        parent = parents.final()
        via = vias.final()
        edges = None
        if keep_edges and complete:
            edges = (
                np.concatenate(e_src) if e_src else np.zeros(0, np.int32),
                np.concatenate(e_dst) if e_dst else np.zeros(0, np.int32),
                np.concatenate(e_tr).astype(np.int32) if e_tr else np.zeros(0, np.int32),
            )
        if complete and explored < data.shape[0]:
            complete = False
            reason = reason or "exploration stopped early"
        return StateSpace(
            net=net,
            data=data,
            parent=parent,
            via=via,
            n_edges=n_edges,
            edges=edges,
            dead=np.concatenate(dead) if dead else np.zeros(0, np.int64),
            stuck=np.concatenate(stuck) if stuck else np.zeros(0, np.int64),
            complete=complete,
            reason=reason,
            seconds=time.monotonic() - t0,
            explored=explored,
            depth=depth,
            stats={
                "index_bytes": index.nbytes,
                "edges_dropped": int(budget.keep_edges and edges is None and complete),
            },
            layout=layout,
            hit=hit,
        )


def explore(
    net: CompiledNet,
    budget: Budget = Budget(),
    progress: Progress | None = None,
    explorer: Explorer | None = None,
) -> StateSpace:
    """Explore with ``explorer`` (default :class:`VectorExplorer`), retrying on collisions."""
    if explorer is not None:
        return explorer.explore(net, budget, progress)
    for seed in (0x5EED, 0xC0FFEE, 0xBADC0DE):
        try:
            return VectorExplorer(seed=seed).explore(net, budget, progress)
        except HashCollision:
            continue
    raise HashCollision("three hash functions collided; this should never happen")
