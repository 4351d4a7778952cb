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
included) and keeps ``cands``, the sorted list of the *ranks* of the enabled
transitions (rank = position in the order (priority descending, index
ascending)): ``cands[0]`` is the transition policy ``order`` picks, and one
priority level is a contiguous slice of ``cands``.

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
from collections.abc import Callable, Sequence

from pnl.ir import Net

_INLINE_LIMIT = 24  # a transition re-checking more readers than this calls shared checks


class Kernels:
    """The marking, pending vector, enabled flags and the generated update functions."""

    def __init__(self, net: Net, rank: Sequence[int] | None = None) -> None:
        n_p, n_t = len(net.places), len(net.transitions)
        self.rank = list(rank) if rank is not None else list(range(n_t))
        self.m: list[int] = [p.initial for p in net.places]
        self.pd: list[int] = [0] * n_p  # pending, maintained on capacity-bounded places only
        self.en: list[bool] = [False] * n_t
        self.cands: list[int] = []  # mode "list": sorted ranks of the enabled transitions
        caps = [p.capacity for p in net.places]
        readers: list[set[int]] = [set() for _ in range(n_p)]
        for t in net.transitions:
            for p, _ in (*t.pre, *t.read, *t.inhibit):
                readers[p].add(t.index)
            for p, _ in t.post:
                if caps[p] is not None:
                    readers[p].add(t.index)
        conds = [_condition(net, u, caps) for u in range(n_t)]

        src: list[str] = [
            "def _make(m, pd, en, cands, insort, bisect_left):",
        ]
        for u in range(n_t):
            src.append(f"    def k{u}():")
            src.extend(_recheck(u, conds[u], self.rank[u], "        "))
        for t in net.transitions:
            ti = t.index
            capped = [(p, w) for p, w in t.post if caps[p] is not None]
            pre_readers = sorted(set().union(*(readers[p] for p, _ in t.pre)))
            post_readers = sorted(set().union(*(readers[p] for p, _ in t.post)))
            cap_readers = sorted(set().union(*(readers[p] for p, _ in capped)))
            src.append(f"    def c{ti}():")
            src.extend(f"        m[{p}] -= {w}" for p, w in t.pre)
            src.extend(_rechecks(pre_readers, conds, self.rank))
            src.append(f"    def p{ti}():")
            src.extend(f"        m[{p}] += {w}" for p, w in t.post)
            src.extend(_rechecks(post_readers, conds, self.rank))
            src.append(f"    def f{ti}():")
            src.extend(f"        pd[{p}] -= {w}" for p, w in capped)
            src.extend(f"        m[{p}] += {w}" for p, w in t.post)
            src.extend(_rechecks(post_readers, conds, self.rank))
            if capped:
                src.append(f"    def q{ti}():")
                src.extend(f"        pd[{p}] += {w}" for p, w in capped)
                src.extend(_rechecks(cap_readers, conds, self.rank))
            src.append(f"    def i{ti}():")
            delta: dict[int, int] = {}
            for p, w in t.pre:
                delta[p] = delta.get(p, 0) - w
            for p, w in t.post:
                delta[p] = delta.get(p, 0) + w
            src.extend(f"        m[{p}] += {d}" for p, d in sorted(delta.items()) if d)
            changed = [p for p, d in delta.items() if d]
            both = sorted(set().union(*(readers[p] for p in changed)))
            src.extend(_rechecks(both, conds, self.rank))
        src.append("    return (")
        for letter in "kcpfi":
            src.append("        [" + ", ".join(f"{letter}{t}" for t in range(n_t)) + "],")
        src.append(
            "        ["
            + ", ".join(
                f"q{t.index}" if any(caps[p] is not None for p, _ in t.post) else "None"
                for t in net.transitions
            )
            + "],"
        )
        src.append("    )")
        code = "\n".join(_fill_empty_bodies(src)) + "\n"
        namespace: dict[str, object] = {}
        exec(compile(code, f"<pnl kernels {net.name}>", "exec"), namespace)
        make = namespace["_make"]
        assert callable(make)
        k, c, p, f, i, q = make(
            self.m,
            self.pd,
            self.en,
            self.cands,
            bisect.insort,
            bisect.bisect_left,
        )
        self.check: list[Callable[[], None]] = k
        self.consume: list[Callable[[], None]] = c
        self.produce: list[Callable[[], None]] = p
        self.finish: list[Callable[[], None]] = f
        self.fire: list[Callable[[], None]] = i
        self.promise: list[Callable[[], None] | None] = q
        self.source = code
        for u in range(n_t):
            k[u]()


def _condition(net: Net, ti: int, caps: Sequence[int | None]) -> str:
    t = net.transitions[ti]
    need: dict[int, int] = {}
    for p, w in (*t.pre, *t.read):
        need[p] = max(need.get(p, 0), w)
    parts = [f"m[{p}] >= {w}" for p, w in sorted(need.items())]
    parts += [f"m[{p}] < {w}" for p, w in t.inhibit]
    consumed = dict(t.pre)
    for p, w in t.post:
        cap = caps[p]
        if cap is not None:
            parts.append(f"m[{p}] + pd[{p}] <= {cap - w + consumed.get(p, 0)}")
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


def _rechecks(us: Sequence[int], conds: Sequence[str], rank: Sequence[int]) -> list[str]:
    if len(us) > _INLINE_LIMIT:
        return [f"        k{u}()" for u in us]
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
