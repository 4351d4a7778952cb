"""What the passes of :func:`pnl.compiler.analysis.verify.verify` share: the options, the prepared
net and the results of the passes so far.

:func:`prepare` builds the :class:`Context`: the untimed abstraction of the model
(:mod:`pnl.compiler.analysis.abstraction`), its P-semiflows and the structural bounds they give
(:mod:`pnl.compiler.analysis.invariants`), and the compiled net the explorations run on.  Each pass
is a function ``Context -> result`` (a dataclass of its own); :meth:`Context.add` keeps a
result and :meth:`Context.get` hands it, by its type, to the passes that come after.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> ctx = prepare(b.build(), Options())
>>> ctx.structural, ctx.places_to_bound
({0: 1, 1: 1}, [0, 1])
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from pnl.compiler.analysis.abstraction import Abstraction, abstract
from pnl.compiler.analysis.atoms import AtomContext
from pnl.compiler.analysis.invariants import Invariants, invariants
from pnl.compiler.analysis.memory import peak_rss_bytes
from pnl.compiler.analysis.predicates import holds_on, places_of
from pnl.compiler.analysis.query import Prepared, starts_of
from pnl.compiler.analysis.statespace import CompiledNet, IntArray, Progress, compile_net
from pnl.ir import Net

R = TypeVar("R")


@dataclass(frozen=True)
class Options:
    max_states: int = 3_000_000
    timeout: float | None = None  # seconds for the whole verification
    untimed: bool = False  # judge the plain untimed semantics (timed transitions atomic)
    liveness: bool = True
    max_stored_edges: int = 20_000_000
    max_bytes: int | None = 4_000_000_000
    invariant_timeout: float = 2.0
    coverability_nodes: int = 100_000
    # explore every place, also host output places that the net only fills (by default they
    # are kept at their initial marking: nothing the net does depends on them)
    track_all_places: bool = False
    # the reductions: stubborn sets for the deadlock verdict where they apply (with
    # deadlock_only, or when the full exploration stops short), and the state equation,
    # which may decide properties an incomplete exploration leaves open (docs/verify.md)
    reduction: bool = True
    # only deadlock freedom: no liveness, no properties; the exit code is the deadlock
    # verdict's; with reduction the full state space is not built
    deadlock_only: bool = False
    # deadlock freedom and the properties, each on its reduced space (no liveness;
    # boundedness only where P-semiflows, the state equation, inductive invariants or a
    # quick coverability look decide it, and it counts for the exit code only then);
    # needs `reduction`, and
    # properties the query engine answers on the fly (else the full space is explored)
    safety_only: bool = False


@dataclass
class Context:
    """The model, the options and the prepared net every pass reads, the clock and memory
    baseline the budgets count from, and the passes' results so far."""

    net: Net
    options: Options
    progress: Progress | None
    started: float  # time.monotonic() when the verification began
    rss0: int  # peak resident set size then: the memory budget counts from here
    abstraction: Abstraction
    invariants: Invariants
    invariant_timeout: float  # seconds for each invariant or state-equation computation
    structural: dict[int, int]  # place -> its bound by a positive P-semiflow
    move: list[bool]  # per abstract transition: a move of the net (not of the host)
    compiled: CompiledNet
    prepared: Prepared  # the same, for the query engine
    results: dict[type[Any], object] = field(default_factory=dict)

    def left(self) -> float | None:
        """Seconds left of ``options.timeout`` (``None``: no limit)."""
        if self.options.timeout is None:
            return None
        return max(0.0, self.options.timeout - (time.monotonic() - self.started))

    @property
    def places_to_bound(self) -> list[int]:
        """The places of the abstraction whose bound the verdict needs (not the host's)."""
        a = self.abstraction
        return [p for p in range(len(a.net.places)) if p not in a.host_places]

    def final_rows(self, rows: IntArray) -> np.ndarray:
        """Which of the markings ``rows`` satisfy a declared final marking."""
        ok = np.zeros(rows.shape[0], dtype=bool)
        for f in self.abstraction.model.finals:
            ok |= holds_on(f.predicate, rows)
        return ok

    def add(self, result: object) -> None:
        """Keep a pass's result for the passes after it (one per type)."""
        self.results[type(result)] = result

    def get(self, kind: type[R]) -> R:
        """The result of type ``kind``; a ``KeyError`` if no pass so far gave one."""
        got = self.results[kind]
        assert isinstance(got, kind)
        return got


def observed_places(net: Net) -> frozenset[int]:
    """The places that the model's properties and final markings read."""
    out: set[int] = set()
    for prop in net.properties:
        if prop.predicate is not None:
            out |= places_of(prop.predicate)
    for f in net.finals:
        out |= places_of(f.predicate)
    return frozenset(out)


def prepare(net: Net, options: Options, progress: Progress | None = None) -> Context:
    """The context of a verification of ``net``: its abstraction, P-semiflows (within
    ``options.invariant_timeout``, at most a tenth of ``options.timeout``) and compiled
    net, whose packing uses the P-semiflow bounds."""
    started = time.monotonic()
    rss0 = peak_rss_bytes()
    observed = None if options.track_all_places else observed_places(net)
    a = abstract(net, untimed=options.untimed, observed=observed)
    move = [a.is_net_move(t) for t in range(len(a.net.transitions))]
    sure = [move[t] and t not in a.guarded for t in range(len(move))]
    inv_t = options.invariant_timeout
    if options.timeout is not None:
        inv_t = min(inv_t, options.timeout * 0.1)
    inv = invariants(a.net, timeout=inv_t)
    structural = inv.structural_bounds(a.net)
    cn = compile_net(
        a.net, a.uncapped, move, sure, [structural.get(p) for p in range(len(a.net.places))]
    )
    return Context(
        net=net,
        options=options,
        progress=progress,
        started=started,
        rss0=rss0,
        abstraction=a,
        invariants=inv,
        invariant_timeout=inv_t,
        structural=structural,
        move=move,
        compiled=cn,
        prepared=Prepared(a, inv, cn, AtomContext(cn, starts_of(a))),
    )


Pass = Callable[[Context], object]  # a pass: reads the context, returns its result
