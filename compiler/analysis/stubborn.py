"""Deadlock-preserving stubborn sets: a partial-order reduction of the explored net.

:func:`explore_reduced` explores breadth first, like
:func:`pnl.compiler.analysis.statespace.explore`,
but fires in each marking only the enabled transitions of a *stubborn set* (Valmari; Schmidt
for nets with read arcs), computed by :class:`Stubborn` from the compiled net.  The reduced
space keeps every reachable dead marking (no transition enabled), and with
``keys="sure"`` every *stuck* marking too (no sure move enabled, see
:class:`~pnl.compiler.analysis.statespace.CompiledNet`), so a deadlock verdict on it is the verdict
of the full space; ``docs/verify.md`` ("Partial-order reduction") gives the argument for
inhibitor arcs, read arcs and capacities.

A stubborn set ``S`` in a marking ``m`` is closed under two rules:

* for an enabled ``t`` in ``S``: every transition in *conflict* with ``t`` (one of the two
  can disable the other in a marking where both are enabled: it decreases a place the other
  needs below that need, or increases a place the other inhibits or fills up to its capacity);
* for a disabled ``t`` in ``S``: for one failing condition of ``t`` (its *scapegoat*), every
  transition that can make it hold: a place below its need -> the transitions that increase
  it; an inhibitor or capacity place too full -> the transitions that decrease it.

Every enabled seed is tried (only sure ones with ``keys="sure"`` when one is enabled) and
the set with the fewest enabled transitions is fired.  The relations are computed once per
net as bitsets; a stubborn set depends only on the *status* of every transition (enabled, or
its first failing condition), so it is computed once per distinct status vector (cached) and
applied to a whole frontier chunk with numpy.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n")
>>> for i in range(3): _ = b.place(f"a{i}", 1); _ = b.place(f"b{i}")
>>> for i in range(3): _ = b.transition(f"t{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
>>> from pnl.compiler.analysis.statespace import compile_net
>>> cn = compile_net(b.build())
>>> rs = explore_reduced(cn)
>>> rs.n_states, rs.complete, [cn.labels[t] for t in rs.path(int(rs.dead[0]))]
(4, True, ['t0', 't1', 't2'])
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from typing import Literal

import numpy as np
import numpy.typing as npt

from pnl.compiler.analysis.statespace import (
    Budget,
    CompiledNet,
    HashCollision,
    IntArray,
    Progress,
    StateSpace,
    VectorExplorer,
)

BoolArray = npt.NDArray[np.bool_]
Keys = Literal["any", "sure"]

NEED, INHIBIT, CAPACITY = 0, 1, 2
_BIG = np.iinfo(np.int64).max // 4


def _bits(mask: npt.NDArray[np.bool_]) -> int:
    """A boolean vector as a Python int bitset (bit ``i`` for entry ``i``)."""
    return int.from_bytes(np.packbits(mask, bitorder="little").tobytes(), "little")


class Stubborn:
    """The dependency relations of a compiled net and its stubborn sets.

    ``conflict[t]``: the transitions that can disable ``t`` or that ``t`` can disable, in a
    marking where both are enabled (a bitset).  Conditions are the enabling tests of the
    compiled net, one per arc: ``(transition, kind, place, value)`` with ``kind`` NEED
    (``m[p] >= value``), INHIBIT (``m[p] < value``) or CAPACITY (``m[p] <= value``);
    ``fixers[c]`` are the transitions that can make condition ``c`` hold when it fails.
    ``keys="sure"`` takes only sure transitions as seeds when one is enabled, and fires
    every enabled transition in a marking where none is (a stuck marking).
    """

    def __init__(self, net: CompiledNet, keys: Keys = "any", cache_max: int = 1 << 18) -> None:
        self.net = net
        self.keys = keys
        self.cache_max = cache_max
        self.cache: dict[bytes, BoolArray] = {}
        self.misses = 0
        n_t = net.n_transitions
        self.n_t = n_t
        self.sure_bits = _bits(net.sure)
        self._conditions()
        self.conflict = self._conflicts()
        # seeds with few conflicts first; the closures after the first get `work` visits
        self.rank = [c.bit_count() for c in self.conflict]
        self.work = max(4096, 8 * n_t)
        # no reduction worth its cost: if after `probe` markings fewer than a fraction
        # `useful` of them fired fewer than all enabled transitions, or the stubborn sets
        # cost more than `slow` seconds a marking while fewer than half were reduced,
        # every marking is expanded fully from then on (a cost heuristic: full expansion
        # is a stubborn set too)
        self.probe, self.useful, self.slow = 512, 0.15, 1e-3
        self.seen = self.n_reduced = 0
        self.spent = 0.0
        self.off = False

    # ---------------------------------------------------------------- static relations

    def _conditions(self) -> None:
        net = self.net
        d = net.delta
        ct: list[int] = []
        ck: list[int] = []
        cp: list[int] = []
        cv: list[int] = []
        for t in range(self.n_t):
            for kind, idx, val in (
                (NEED, net.need_idx[t], net.need_val[t]),
                (INHIBIT, net.inh_idx[t], net.inh_val[t]),
                (CAPACITY, net.cap_idx[t], net.cap_val[t]),
            ):
                for p, v in zip(idx.tolist(), val.tolist(), strict=True):
                    ct.append(t)
                    ck.append(kind)
                    cp.append(p)
                    cv.append(v)
        self.c_t = np.array(ct, dtype=np.int64)
        self.c_kind = np.array(ck, dtype=np.int64)
        self.c_place = np.array(cp, dtype=np.int64)
        self.c_val = np.array(cv, dtype=np.int64)
        fixers: list[int] = []
        for k, p in zip(ck, cp, strict=True):
            col = d[:, p]
            fixers.append(_bits(col > 0) if k == NEED else _bits(col < 0))
        self.fixers = fixers
        # each transition's conditions, fewest fixers first: the scapegoat is the first
        # failing one in this order
        by_t: list[list[int]] = [[] for _ in range(self.n_t)]
        for c, t in enumerate(ct):
            by_t[t].append(c)
        for cs in by_t:
            cs.sort(key=lambda c: fixers[c].bit_count())
        self.conds_of = [tuple(cs) for cs in by_t]
        depth = max((len(cs) for cs in by_t), default=0)
        n_c = len(ct)
        # pos[j, t]: the j-th condition of t (n_c: a column that never fails)
        self.pos = np.full((depth, self.n_t), n_c, dtype=np.int64)
        for t, cs in enumerate(by_t):
            self.pos[: len(cs), t] = cs
        self.status_dtype = np.uint8 if depth < 255 else np.uint16
        self.groups = [np.flatnonzero(self.c_kind == k) for k in (NEED, INHIBIT, CAPACITY)]

    def _conflicts(self) -> list[int]:
        """Bitsets of the symmetric conflict relation, built place by place."""
        net = self.net
        n_t, n_p = self.n_t, net.n_places
        need = np.zeros((n_t, n_p), dtype=np.int64)
        has_need = np.zeros((n_t, n_p), dtype=bool)
        upper = np.full((n_t, n_p), _BIG, dtype=np.int64)  # largest m[p] enabling t
        watch = np.zeros((n_t, n_p), dtype=bool)  # t has an inhibitor/capacity test on p
        inh = np.full((n_t, n_p), _BIG, dtype=np.int64)
        cap = np.full((n_t, n_p), _BIG, dtype=np.int64)
        for t in range(n_t):
            need[t, net.need_idx[t]] = net.need_val[t]
            has_need[t, net.need_idx[t]] = True
            inh[t, net.inh_idx[t]] = net.inh_val[t]
            cap[t, net.cap_idx[t]] = net.cap_val[t]
            watch[t, net.inh_idx[t]] = True
            watch[t, net.cap_idx[t]] = True
        upper = np.minimum(inh - 1, cap)
        dis = np.zeros((n_t, n_t), dtype=bool)  # dis[u, t]: u can disable t
        d = net.delta
        for p in range(n_p):
            dec = np.flatnonzero(d[:, p] < 0)
            inc = np.flatnonzero(d[:, p] > 0)
            needs = np.flatnonzero(has_need[:, p])
            if dec.size and needs.size:
                # both enabled with m[p] at least max(need_u, need_t); u leaves m[p] + d_u
                lo = np.maximum(need[dec, p][:, None], need[needs, p][None, :])
                hi = np.minimum(upper[dec, p][:, None], upper[needs, p][None, :])
                hit = (lo <= hi) & (lo + d[dec, p][:, None] < need[needs, p][None, :])
                dis[np.ix_(dec, needs)] |= hit
            watchers = np.flatnonzero(watch[:, p])
            if inc.size and watchers.size:
                lo = np.maximum(need[inc, p][:, None], need[watchers, p][None, :])
                hi = np.minimum(upper[inc, p][:, None], upper[watchers, p][None, :])
                after = hi + d[inc, p][:, None]  # the largest m[p] after u
                hit = (lo <= hi) & (after > upper[watchers, p][None, :])
                dis[np.ix_(inc, watchers)] |= hit
        rel = dis | dis.T
        np.fill_diagonal(rel, False)
        return [_bits(rel[t]) for t in range(n_t)]

    # ---------------------------------------------------------------- per marking

    def status(self, rows: IntArray) -> npt.NDArray[np.unsignedinteger]:
        """``(rows, transitions)``: 0 where enabled, else 1 + the position of the
        scapegoat (the first failing condition) in the transition's ordered conditions."""
        n = rows.shape[0]
        fail = np.zeros((n, self.c_t.size + 1), dtype=bool)
        for kind, g in zip((NEED, INHIBIT, CAPACITY), self.groups, strict=True):
            if g.size == 0:
                continue
            col = rows[:, self.c_place[g]]
            v = self.c_val[g]
            if kind == NEED:
                fail[:, g] = col < v
            elif kind == INHIBIT:
                fail[:, g] = col >= v
            else:
                fail[:, g] = col > v
        out = np.zeros((n, self.n_t), dtype=self.status_dtype)
        for j in range(self.pos.shape[0] - 1, -1, -1):
            out[fail[:, self.pos[j]]] = j + 1
        return out

    def enabled(self, rows: IntArray) -> BoolArray:
        """The enabled matrix of ``rows`` (the compiled net's test)."""
        st: BoolArray = self.status(rows) == 0
        return st

    def dead(self, rows: IntArray) -> BoolArray:
        """Markings of ``rows`` where no transition is enabled."""
        out: BoolArray = ~np.any(self.enabled(rows), axis=1)
        return out

    def closure(
        self, st: list[int], seed: int, en: int, bound: int = 1 << 62, work: int = -1
    ) -> tuple[int, int, bool, int]:
        """The smallest set containing the transitions of bitset ``seed`` and closed under
        the two rules, in a marking whose status vector is ``st`` (``en``: its enabled
        transitions as a bitset).  Returns ``(set, enabled transitions in it, complete,
        work left)``: it gives up (``complete`` False) once the set has ``bound`` enabled
        transitions or after ``work`` visits (a negative ``work``: no limit)."""
        conflict, fixers, conds_of = self.conflict, self.fixers, self.conds_of
        s, todo = seed, []
        n_en = (seed & en).bit_count()
        b = seed
        while b:
            low = b & -b
            b ^= low
            todo.append(low.bit_length() - 1)
        while todo and n_en < bound and work != 0:
            work -= 1
            t = todo.pop()
            k = st[t]
            add = (conflict[t] if k == 0 else fixers[conds_of[t][k - 1]]) & ~s
            if add:
                s |= add
                n_en += (add & en).bit_count()
                while add:
                    low = add & -add
                    add ^= low
                    todo.append(low.bit_length() - 1)
        return s, n_en, not todo, work

    def fired(self, status: npt.NDArray[np.unsignedinteger]) -> BoolArray:
        """The enabled transitions of a smallest stubborn set for one status vector."""
        st = status.tolist()
        en = _bits(status == 0)
        if en == 0:
            return np.zeros(self.n_t, dtype=bool)
        seeds = en
        if self.keys == "sure":
            seeds = en & self.sure_bits
            if seeds == 0:  # stuck: every enabled transition (keeps every stuck marking)
                every: BoolArray = np.asarray(status == 0)
                return every
        order = self.seed_order(seeds)
        best, best_n = en, en.bit_count() + 1
        work = -1  # visits left for the closures after the first (which always completes)
        for seed in order:
            s, n_en, done, work = self.closure(st, 1 << seed, en, best_n, work)
            if done and n_en < best_n:
                best, best_n = s & en, n_en
                if best_n == 1:
                    break
            if work < 0:
                work = self.work
            elif work == 0:
                break
        return self.mask(best)

    def seed_order(self, seeds: int) -> list[int]:
        """The transitions of the bitset ``seeds``, fewest conflicts first (the order in
        which their closures are tried)."""
        order: list[int] = []
        while seeds:
            low = seeds & -seeds
            seeds ^= low
            order.append(low.bit_length() - 1)
        order.sort(key=self.rank.__getitem__)
        return order

    def mask(self, bits: int) -> BoolArray:
        """A bitset of transitions as a boolean vector."""
        out = np.zeros(self.n_t, dtype=bool)
        raw = bits.to_bytes((self.n_t + 7) // 8, "little")
        out[:] = np.unpackbits(np.frombuffer(raw, dtype=np.uint8), bitorder="little")[
            : self.n_t
        ].astype(bool)
        return out

    def signature(self, frontier: IntArray) -> npt.NDArray[np.uint8] | None:
        """Extra columns of the cache key beside the status vector (none here: a stubborn
        set for deadlocks depends on the status only); subclasses whose sets depend on
        more of the marking return them."""
        return None

    def choose(self, status: npt.NDArray[np.unsignedinteger], extra: bytes) -> BoolArray:
        """The transitions to fire for one status vector and signature (``fired``)."""
        return self.fired(status)

    def reduce(self, frontier: IntArray, enabled: BoolArray) -> BoolArray:
        """The transitions to fire in each marking of ``frontier`` (a sub-matrix of
        ``enabled``); the explorer's :data:`~pnl.compiler.analysis.statespace.Reducer`.  Full
        expansion (every enabled transition) is a stubborn set too: it is used from the
        point where the reduction turns out useless (see ``probe``)."""
        if self.off:
            return enabled
        t0 = time.perf_counter()
        st = self.status(frontier)
        if st.shape[0] == 0 or self.n_t == 0:
            return enabled
        sig = self.signature(frontier)
        raw = np.ascontiguousarray(st).view(np.uint8).reshape(st.shape[0], -1)
        if sig is not None:
            raw = np.ascontiguousarray(np.hstack([raw, sig]))
        keys = raw.view(np.dtype((np.void, raw.shape[1]))).ravel()
        uniq, first, inv = np.unique(keys, return_index=True, return_inverse=True)
        table = np.empty((uniq.size, self.n_t), dtype=bool)
        cache = self.cache
        n_st = st.shape[1] * st.itemsize
        for k in range(uniq.size):
            key = uniq[k].tobytes()
            got = cache.get(key)
            if got is None:
                self.misses += 1
                got = self.choose(st[first[k]], key[n_st:])
                if len(cache) >= self.cache_max:
                    cache.clear()
                cache[key] = got
            table[k] = got
        out: BoolArray = table[inv.ravel()] & enabled
        self.seen += frontier.shape[0]
        self.n_reduced += int((out.sum(axis=1) < enabled.sum(axis=1)).sum())
        self.spent += time.perf_counter() - t0
        if self.seen >= self.probe:
            few = self.n_reduced < self.useful * self.seen
            costly = self.spent > self.slow * self.seen and 2 * self.n_reduced < self.seen
            self.off = few or costly
        return out


def explore_reduced(
    net: CompiledNet,
    budget: Budget | None = None,
    progress: Progress | None = None,
    keys: Keys = "any",
    stop_at_deadlock: bool = False,
    final: Callable[[IntArray], BoolArray] | None = None,
) -> StateSpace:
    """Explore the stubborn-set reduced space of ``net`` breadth first.

    When it is complete, its dead markings (``dead``) are exactly the dead markings of the
    full space (with ``keys="sure"`` its stuck markings too).  ``stop_at_deadlock`` stops
    at the first dead marking stored that ``final`` (a mask over dense rows) does not accept:
    ``hit`` is its index, not yet expanded, and ``path(hit)`` a witness.  Edges are not kept
    (the reduced graph is no reachability graph).  ``stats["stubborn_sets"]`` counts the
    distinct stubborn sets computed.
    """
    sb = Stubborn(net, keys)
    b = replace(budget or Budget(), keep_edges=False)
    if stop_at_deadlock:
        b = replace(b, stop=deadlock_stop(sb, final))
    for seed in (0x5EED, 0xC0FFEE, 0xBADC0DE):
        try:
            ss = VectorExplorer(seed=seed, reducer=sb.reduce).explore(net, b, progress)
        except HashCollision:
            continue
        ss.stats["stubborn_sets"] = sb.misses
        return ss
    raise HashCollision("three hash functions collided; this should never happen")


def deadlock_stop(
    sb: Stubborn, final: Callable[[IntArray], BoolArray] | None = None
) -> Callable[[IntArray, int], BoolArray]:
    """A :attr:`Budget.stop <pnl.compiler.analysis.statespace.Budget.stop>` that stops at a dead
    marking that ``final`` does not accept."""

    def stop(rows: IntArray, first: int) -> BoolArray:
        mask = sb.dead(rows)
        if final is not None and mask.any():
            mask &= ~final(rows)
        return mask

    return stop


__all__ = ["CAPACITY", "INHIBIT", "NEED", "Keys", "Stubborn", "deadlock_stop", "explore_reduced"]
