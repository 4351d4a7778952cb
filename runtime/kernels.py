"""Generated Python kernels for incremental enabling.

For each transition ``t`` the simulator needs three marking updates, each
followed by a re-check of exactly the transitions whose enabling can change:

* ``consume[t]()``  ``m -= pre(t)``; re-check the readers of the pre places;
* ``produce[t]()``  ``m += post(t)`` (and, when ``finishing``, ``pending -=``
  on capacity-bounded post places); re-check the readers of the post places;
* ``promise[t]()``  ``pending += post(t)`` on capacity-bounded post places;
  re-check their capacity readers (``None`` when ``t`` has no such place);
* ``fire[t]()``     consume and produce at once (zero-time firing), one
  re-check of the union (``None`` when it is not needed).

The *readers* of a place are the transitions with a pre, read or inhibitor
arc on it, or a post arc when it has a capacity.  A re-check sets
``en[u]`` to the enabling rule of :func:`pnl.firing.is_enabled` (guards not
included), written from the :class:`pnl.firing.Rule` of ``u``, and keeps
``cands``, the sorted list of the *ranks* of the enabled transitions (rank =
position in the order (priority descending, index ascending)): ``cands[0]`` is
the transition policy ``order`` picks, and one priority level is a contiguous
slice of ``cands``.

The code is generated once per net as Python source with the place indices
and weights as literals and compiled with :func:`exec`; a transition with
many readers calls shared per-transition check functions instead of inlining
them, so the generated code stays linear in the size of the net.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); b.place("A", initial=1); b.place("B")
0
1
>>> b.transition("T", pre={"A": 1}, post={"B": 1})
0
>>> k = Kernels(b.build())
>>> k.m, k.en, k.cands
([1, 0], [True], [0])
>>> k.fire[0]()
>>> k.m, k.en, k.cands
([0, 1], [False], [])
"""

from __future__ import annotations

import bisect
import hashlib
from collections.abc import Callable, Sequence
from types import CodeType

from pnl.firing import Rule, rules, zero_time
from pnl.ir import Net, TimingKind, Transition

_INLINE_LIMIT = 24  # a transition re-checking more readers than this calls shared checks
_CHUNK = 64  # transitions per compiled unit


class Kernels:
    """The marking, pending vector, enabled flags and the generated update functions."""

    def __init__(self, net: Net, rank: Sequence[int] | None = None) -> None:
        n_p, n_t = len(net.places), len(net.transitions)
        self.rank = list(rank) if rank is not None else list(range(n_t))
        self.m: list[int] = [p.initial for p in net.places]
        self.pd: list[int] = [0] * n_p  # pending, maintained on capacity-bounded places only
        self.en: list[bool] = [False] * n_t
        self.cands: list[int] = []  # mode "list": sorted ranks of the enabled transitions
        self.check: list[Callable[[], None]] = []
        self.consume: list[Callable[[], None]] = []
        self.produce: list[Callable[[], None]] = []
        self.finish: list[Callable[[], None]] = []
        self.fire: list[Callable[[], None]] = []
        self.promise: list[Callable[[], None] | None] = []
        for code in _compiled(net, self.rank):
            namespace: dict[str, object] = {}
            exec(code, namespace)
            make = namespace["_make"]
            assert callable(make)
            k, c, p, f, i, q = make(
                self.m,
                self.pd,
                self.en,
                self.cands,
                bisect.insort,
                bisect.bisect_left,
                self.check,
                _missing,
            )
            self.check.extend(k)
            self.consume.extend(c)
            self.produce.extend(p)
            self.finish.extend(f)
            self.fire.extend(i)
            self.promise.extend(q)
        for check in self.check:
            check()


def kernel_source(net: Net, rank: Sequence[int]) -> list[str]:
    """The generated Python source, one unit per chunk of :data:`_CHUNK` transitions.

    Compiling one huge function is superlinear in CPython; chunks keep the
    set-up time linear in the size of the net.
    """
    n_p, n_t = len(net.places), len(net.transitions)
    caps = [p.capacity for p in net.places]
    derived = rules(net)
    readers: list[set[int]] = [set() for _ in range(n_p)]
    for u, r in enumerate(derived):
        for p, _ in (*r.need, *r.inhibit, *r.room):
            readers[p].add(u)
    conds = [_condition(r) for r in derived]
    return [
        _chunk_source(net, lo, min(n_t, lo + _CHUNK), readers, conds, rank, caps, derived)
        for lo in range(0, n_t, _CHUNK)
    ]


# Compiled kernels of the last few nets, keyed by their generated source: many runs of
# one net (seeds, experiments, a model loaded again) compile it once.  Compiling is
# about 90% of the set-up; generating the source to look it up is cheap.
_CACHE: dict[bytes, list[CodeType]] = {}
_CACHE_SIZE = 8


def _compiled(net: Net, rank: Sequence[int]) -> list[CodeType]:
    sources = kernel_source(net, rank)
    key = hashlib.sha256("\n".join(sources).encode()).digest()  # the digest, not the text
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    codes = [
        compile(src, f"<pnl kernels {net.name} #{i}>", "exec") for i, src in enumerate(sources)
    ]
    if len(_CACHE) >= _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = codes
    return codes


def _chunk_source(
    net: Net,
    lo: int,
    hi: int,
    readers: Sequence[set[int]],
    conds: Sequence[str],
    rank: Sequence[int],
    caps: Sequence[int | None],
    derived: Sequence[Rule],
) -> str:
    """Python source of ``_make(...)`` returning the kernels of transitions ``lo .. hi-1``."""
    src: list[str] = ["def _make(m, pd, en, cands, insort, bisect_left, K, _missing):"]
    present: list[set[str]] = []
    for u in range(lo, hi):
        src.append(f"    def k{u}():")
        src.extend(_recheck(u, conds[u], rank[u], "        "))
    for t in net.transitions[lo:hi]:
        ti = t.index
        single, may_zero, may_delay = needs(t)
        capped = [(p, w) for p, w in t.post if caps[p] is not None]
        pre_readers = sorted(set().union(*(readers[p] for p, _ in t.pre)))
        post_readers = sorted(set().union(*(readers[p] for p, _ in t.post)))
        cap_readers = sorted(set().union(*(readers[p] for p, _ in capped)))
        made = {"k"}
        produce = [f"m[{p}] += {w}" for p, w in t.post]
        if not single:
            made.add("c")
            take = [f"m[{p}] -= {w}" for p, w in t.pre]
            src += _kernel(f"c{ti}", take, pre_readers, conds, rank)
        if may_zero:
            made.add("p")
            src += _kernel(f"p{ti}", produce, post_readers, conds, rank)
        if may_delay:
            made.add("f")
            release = [f"pd[{p}] -= {w}" for p, w in capped]
            src += _kernel(f"f{ti}", release + produce, post_readers, conds, rank)
            if capped:
                made.add("q")
                promise = [f"pd[{p}] += {w}" for p, w in capped]
                src += _kernel(f"q{ti}", promise, cap_readers, conds, rank)
        if single:
            made.add("i")
            change = derived[ti].change
            both = sorted(set().union(*(readers[p] for p, _ in change)))
            src += _kernel(f"i{ti}", [f"m[{p}] += {d}" for p, d in change], both, conds, rank)
        present.append(made)
    src.append("    return (")
    for letter in "kcpfiq":
        missing = "None" if letter == "q" else "_missing"
        names = [f"{letter}{t}" if letter in present[t - lo] else missing for t in range(lo, hi)]
        src.append("        [" + ", ".join(names) + "],")
    src.append("    )")
    return "\n".join(_fill_empty_bodies(src)) + "\n"


def needs(t: Transition) -> tuple[bool, bool, bool]:
    """Which kernels ``t`` uses: ``(single, may_zero, may_delay)``.

    *single*: always zero time (:func:`pnl.firing.zero_time`) and no action, fired by
    ``fire[t]`` alone; otherwise ``consume[t]``, then ``produce[t]`` when the drawn duration
    may be 0 (*may_zero*) and ``finish[t]`` / ``promise[t]`` when it may be > 0.
    """
    tm = t.timing
    if zero_time(tm):
        return (t.action is None, t.action is not None, False)
    if tm.kind is TimingKind.FIXED:
        return (False, False, True)
    if tm.kind is TimingKind.EXPONENTIAL:
        return (False, tm.delay == 0, True)
    return (False, tm.low == 0, tm.high > 0)


def _missing() -> None:
    raise AssertionError("kernel not generated for this transition's timing")


def _condition(r: Rule) -> str:
    """The enabling test of :class:`pnl.firing.Rule` ``r`` as a Python expression."""
    parts = [f"m[{p}] >= {w}" for p, w in r.need]
    parts += [f"m[{p}] < {w}" for p, w in r.inhibit]
    parts += [f"m[{p}] + pd[{p}] <= {lim}" for p, lim in r.room]
    return " and ".join(parts) if parts else "True"


def _recheck(u: int, cond: str, rank: int, ind: str) -> list[str]:
    return [
        f"{ind}if {cond}:",
        f"{ind}    if not en[{u}]:",
        f"{ind}        en[{u}] = True",
        f"{ind}        insort(cands, {rank})",
        f"{ind}elif en[{u}]:",
        f"{ind}    en[{u}] = False",
        f"{ind}    del cands[bisect_left(cands, {rank})]",
    ]


def _kernel(
    name: str, edits: Sequence[str], us: Sequence[int], conds: Sequence[str], rank: Sequence[int]
) -> list[str]:
    """The source of the kernel ``name``: the statements ``edits`` (changes of ``m`` and
    ``pd``), then the re-check of each transition of ``us`` (those reading what they change)."""
    return [f"    def {name}():", *(f"        {e}" for e in edits), *_rechecks(us, conds, rank)]


def _rechecks(us: Sequence[int], conds: Sequence[str], rank: Sequence[int]) -> list[str]:
    if len(us) > _INLINE_LIMIT:
        return [f"        K[{u}]()" for u in us]
    out: list[str] = []
    for u in us:
        out.extend(_recheck(u, conds[u], rank[u], "        "))
    return out


def _fill_empty_bodies(lines: Sequence[str]) -> list[str]:
    """Give every generated ``def`` with no body a ``pass``."""
    out: list[str] = []
    for i, line in enumerate(lines):
        out.append(line)
        if line.startswith("    def "):
            nxt = lines[i + 1] if i + 1 < len(lines) else ""
            if not nxt.startswith("        "):
                out.append("        pass")
    return out
