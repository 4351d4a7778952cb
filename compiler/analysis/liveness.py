"""Liveness, quasi-liveness, reversibility and home markings from a reachability graph.

On a *complete* finite reachability graph:

* ``t`` is quasi-live (L1) iff some edge is labelled ``t``;
* ``t`` is live (L4) iff every *bottom* strongly connected component (one with no edge
  leaving it) contains an edge labelled ``t``: from any marking a bottom SCC is reachable, and
  inside it every edge can be taken again and again;
* the net is reversible iff the graph is one SCC; home markings exist iff there is exactly
  one bottom SCC, and they are exactly its markings.

SCCs are computed with an iterative Tarjan, or with scipy (when installed) on large graphs.

>>> import numpy as np
>>> src, dst, tr = np.array([0, 1]), np.array([1, 0]), np.array([0, 1])
>>> r = analyse(2, 2, (src, dst, tr))
>>> r.live, r.reversible, r.home_markings
([True, True], True, 2)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

Edges = tuple[npt.NDArray[Any], npt.NDArray[Any], npt.NDArray[Any]]


def scc_labels(n: int, src: npt.NDArray[Any], dst: npt.NDArray[Any]) -> npt.NDArray[np.int64]:
    """A component id per node (strongly connected components)."""
    if src.size < 300_000:  # importing scipy costs more than a small Tarjan
        return _tarjan(n, src, dst)
    try:
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import connected_components
    except ImportError:  # pragma: no cover - scipy is optional
        return _tarjan(n, src, dst)
    g = csr_matrix((np.ones(src.size, dtype=np.int8), (src, dst)), shape=(n, n))
    _, labels = connected_components(g, directed=True, connection="strong")
    return np.asarray(labels, dtype=np.int64)


def _tarjan(n: int, src: npt.NDArray[Any], dst: npt.NDArray[Any]) -> npt.NDArray[np.int64]:
    order = np.argsort(src, kind="stable")
    s_dst = dst[order].tolist()
    starts = np.searchsorted(src[order], np.arange(n + 1)).tolist()
    index = [-1] * n
    low = [0] * n
    on = [False] * n
    comp = [-1] * n
    stack: list[int] = []
    counter = 0
    ncomp = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        work = [(root, starts[root])]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on[root] = True
        while work:
            v, i = work[-1]
            if i < starts[v + 1]:
                work[-1] = (v, i + 1)
                w = s_dst[i]
                if index[w] < 0:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on[w] = True
                    work.append((w, starts[w]))
                elif on[w] and index[w] < low[v]:
                    low[v] = index[w]
                continue
            work.pop()
            if work:
                u = work[-1][0]
                if low[v] < low[u]:
                    low[u] = low[v]
            if low[v] == index[v]:
                while True:
                    w = stack.pop()
                    on[w] = False
                    comp[w] = ncomp
                    if w == v:
                        break
                ncomp += 1
    return np.array(comp, dtype=np.int64)


@dataclass(frozen=True)
class Liveness:
    quasi_live: list[bool]  # per transition
    live: list[bool]
    reversible: bool
    home_markings: int  # number of home markings (0: none)
    bottom_components: int
    components: int
    non_live_witness: dict[int, int]  # transition -> a state from which it can never fire


def analyse(n_states: int, n_transitions: int, edges: Edges) -> Liveness:
    """Liveness facts of a complete reachability graph with ``n_states`` nodes."""
    src, dst, tr = (np.asarray(a, dtype=np.int64) for a in edges)
    labels = scc_labels(n_states, src, dst)
    ncomp = int(labels.max()) + 1 if n_states else 0
    leaving = labels[src] != labels[dst]
    not_bottom = np.zeros(ncomp, dtype=bool)
    not_bottom[labels[src[leaving]]] = True
    bottom = np.flatnonzero(~not_bottom)
    quasi = np.zeros(n_transitions, dtype=bool)
    quasi[tr] = True
    inside = ~leaving
    # (component, transition) pairs with an edge inside a bottom component
    is_bottom = ~not_bottom
    sel = inside & is_bottom[labels[src]]
    has = (
        np.zeros((ncomp, n_transitions), dtype=bool) if ncomp * n_transitions < 50_000_000 else None
    )
    live = [False] * n_transitions
    witness: dict[int, int] = {}
    first_state = np.full(ncomp, -1, dtype=np.int64)
    # lowest state index (= closest to the initial marking in BFS order) per component
    order = np.arange(n_states - 1, -1, -1)
    first_state[labels[order]] = order
    if has is not None:
        has[labels[src[sel]], tr[sel]] = True
        for t in range(n_transitions):
            missing = bottom[~has[bottom, t]]
            live[t] = missing.size == 0
            if missing.size:
                witness[t] = int(first_state[missing].min())
    else:  # pragma: no cover - very large graphs: one transition at a time
        for t in range(n_transitions):
            comps = set(np.unique(labels[src[sel & (tr == t)]]).tolist())
            missing = [c for c in bottom.tolist() if c not in comps]
            live[t] = not missing
            if missing:
                witness[t] = int(min(first_state[c] for c in missing))
    home = int(np.count_nonzero(labels == bottom[0])) if bottom.size == 1 else 0
    return Liveness(
        quasi_live=quasi.tolist(),
        live=live,
        reversible=ncomp == 1,
        home_markings=home,
        bottom_components=int(bottom.size),
        components=ncomp,
        non_live_witness=witness,
    )
