"""Proofs that no reachable marking satisfies a state formula: the state equation, refined
by inductive invariants until it has no solution (counterexample-guided).

The state equation (:func:`~pnl.compiler.analysis.state_equation.may_reach`) ignores the
order of firings and the inhibitor arcs, so a formula it cannot refute may still be
unreachable.  :func:`prove_unreachable` takes the marking of its solution and asks
:func:`~pnl.compiler.analysis.inductive.separating_invariant` for an inductive invariant
that this marking violates (an invariant of every reachable marking, which may rest on
inhibitor arcs and capacities); the invariant joins the equation's constraints and the
equation is asked again.  When it has no solution any more, no reachable marking satisfies
the formula: a proof, with the invariants as its certificate.  When a solution's marking
violates no invariant the search finds, or a budget runs out, nothing follows (the marking
may be reachable: the caller explores).

The verifier proves deadlock freedom this way (:func:`stuck_formula`: no sure move enabled
and no final marking declared), where the stubborn-set exploration does not end: the
two-cell line of ``models/dual_arm/two_cells.pnl``, whose cells' cyclic behaviours multiply
even in the reduced space.

>>> from pnl.build import NetBuilder
>>> from pnl.compiler.analysis.statespace import compile_net
>>> from pnl.temporal import Deadlock
>>> b = NetBuilder("orders")
>>> _ = b.place("check", 1); _ = b.place("stage"); _ = b.place("order", capacity=1)
>>> _ = b.transition("colliding", pre={"check": 1}, post={"stage": 1}, inhibit={"order": 1})
>>> _ = b.transition("halting", pre={"stage": 1}, post={"check": 1, "order": 1})
>>> _ = b.transition("forgetting", pre={"check": 1, "order": 1}, post={"check": 1})
>>> net = b.build()
>>> may_reach(net, Deadlock()).status   # e.g. stage and order: halting full, the rest idle
'feasible'
>>> proof = prove_unreachable(net, compile_net(net), Deadlock())
>>> proof.proved, [i.text(net.place_names) for i in proof.invariants]
(True, ['stage + order <= 1'])
"""

from __future__ import annotations

import time
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

from pnl.compiler.analysis.inductive import Invariant, separating_invariant
from pnl.compiler.analysis.state_equation import FEASIBLE, INFEASIBLE, may_reach
from pnl.compiler.analysis.statespace import CompiledNet
from pnl.ir import Net, Predicate
from pnl.temporal import And, Atom, Fireable, Formula, Not


@dataclass(frozen=True)
class UnreachableProof:
    """``proved``: no reachable marking satisfies the formula, by the state equation with
    ``invariants``; else ``reason`` says why not; ``rounds``: the equation's solutions."""

    proved: bool
    invariants: tuple[Invariant, ...]
    rounds: int
    reason: str | None = None


def prove_unreachable(
    net: Net,
    compiled: CompiledNet,
    formula: Formula,
    *,
    uncapped: Collection[int] = (),
    bounds: Sequence[float] | None = None,
    time_limit: float = 60.0,
    max_rounds: int = 200,
    flows: Sequence[Mapping[int, int]] | None = None,
) -> UnreachableProof:
    """Prove that no reachable marking of ``net`` satisfies the state formula ``formula``
    (see the module's docstring).  ``compiled``: ``net`` compiled with ``uncapped`` (the
    transitions that skip the capacity check); ``bounds``: place bounds every reachable
    marking respects; ``flows``: the P-semiflows of ``net``, if known (they speed up the
    search for invariants); at most ``time_limit`` seconds and ``max_rounds``
    refinements."""
    end = time.monotonic() + time_limit
    found: list[Invariant] = []
    skip = frozenset(uncapped)
    for rounds in range(max_rounds + 1):
        left = end - time.monotonic()
        if left <= 0:
            break
        lp = may_reach(
            net,
            formula,
            uncapped=skip,
            bounds=bounds,
            time_limit=left,
            invariants=[(i.weights, i.bound) for i in found],
        )
        if lp.status == INFEASIBLE:
            return UnreachableProof(True, tuple(found), rounds)
        if lp.status != FEASIBLE or lp.marking is None:
            return UnreachableProof(False, tuple(found), rounds, lp.reason or lp.status)
        left = end - time.monotonic()
        if left <= 0:
            break
        inv = separating_invariant(compiled, lp.marking, bounds, found, left, flows)
        if inv is None:
            shown = net.marking_text(lp.marking)
            why = f"the state equation admits {shown}, which no inductive invariant found excludes"
            return UnreachableProof(False, tuple(found), rounds + 1, why)
        found.append(inv)
    return UnreachableProof(
        False, tuple(found), len(found), f"out of time or rounds ({len(found)} invariants)"
    )


def stuck_formula(compiled: CompiledNet, finals: Sequence[Predicate]) -> Formula:
    """A marking where no sure move of ``compiled`` is enabled (a dead or a stuck marking,
    as the explorer counts them) and none of ``finals`` holds."""
    sure = tuple(t for t in range(compiled.n_transitions) if compiled.sure[t])
    items: list[Formula] = [Not(Fireable(sure))]
    items += [Not(Atom(f)) for f in finals]
    return items[0] if len(items) == 1 else And(tuple(items))


__all__ = ["UnreachableProof", "prove_unreachable", "stuck_formula"]
