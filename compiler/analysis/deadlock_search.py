"""The search for a reachable deadlock with both reductions: structural, then stubborn sets.

:func:`find_deadlock` answers "is a marking where nothing is enabled reachable?" of a
compiled abstraction.  With ``structural``, the abstraction's net is first reduced with the
deadlock-preserving rules of :mod:`pnl.compiler.analysis.reduce` (the reduced net has a reachable
deadlock iff the original has), then the reduced net's stubborn-set space
(:mod:`pnl.compiler.analysis.stubborn`) is explored up to its first dead marking; a witness of the
reduced net is lifted back (:meth:`~pnl.compiler.analysis.reduce.Reduction.lift`) to a firing
sequence of the original, replayable as any other witness.

The structural step is taken only where the compiled net is the plain net (``plain``: no
transition whose capacity checks the abstraction skips), since the reduced net is compiled
without such exceptions.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("chain"); _ = b.place("a", 1); _ = b.place("b"); _ = b.place("c")
>>> _ = b.transition("t1", pre={"a": 1}, post={"b": 1})
>>> _ = b.transition("t2", pre={"b": 1}, post={"c": 1})
>>> net = b.build()
>>> r = find_deadlock(net, compile_net(net), Budget(), structural=True)
>>> r.found, r.steps, r.applied[0]
(True, [0, 1], 'structural-deadlock')
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pnl.compiler.analysis.invariants import p_semiflows
from pnl.compiler.analysis.reduce import Reduction, reduce
from pnl.compiler.analysis.statespace import Budget, CompiledNet, Progress, compile_net
from pnl.compiler.analysis.stubborn import explore_reduced
from pnl.ir import Net


@dataclass
class DeadlockSearch:
    found: bool  # a dead marking is reachable (``steps`` reach one)
    complete: bool  # the search ended: ``found`` False then proves there is none
    steps: list[int] | None  # transitions of the original net from m0 to a dead marking
    reason: str | None  # why it is incomplete
    stored: int  # markings stored by the search
    applied: list[str] = field(default_factory=list)  # the reductions used
    summary: str | None = None  # what the structural reduction did


def _compiled(net: Net, invariant_timeout: float) -> CompiledNet:
    """``net`` compiled with P-semiflow bounds to size its packed markings."""
    sb = p_semiflows(net, invariant_timeout).structural_bounds(net)
    return compile_net(net, bounds=[sb.get(p) for p in range(len(net.places))])


def find_deadlock(
    net: Net,
    compiled: CompiledNet,
    budget: Budget,
    progress: Progress | None = None,
    *,
    structural: bool = True,
    plain: bool = True,
    invariant_timeout: float = 2.0,
) -> DeadlockSearch:
    """Search ``net`` (compiled as ``compiled``) for a reachable deadlock (see the module)."""
    red: Reduction | None = None
    target = compiled
    applied = ["stubborn-deadlock"]
    if structural and plain:
        red = reduce(net, preserve="deadlock")
        if red.rules:
            target = _compiled(red.net, invariant_timeout)
            applied.insert(0, "structural-deadlock")
        else:
            red = None
    rs = explore_reduced(target, budget, progress, stop_at_deadlock=True)
    hit = rs.hit
    if hit is None and rs.dead.size:  # the initial marking, or one found while expanding
        hit = int(rs.dead.min())
    steps: list[int] | None = None
    if hit is not None:
        steps = list(rs.path(hit))
        if red is not None:
            names = red.lift([red.net.transitions[t].name for t in steps])
            steps = [net.transition_index(n) for n in names]
    return DeadlockSearch(
        found=hit is not None,
        complete=rs.complete or hit is not None,
        steps=steps,
        reason=None if rs.complete else rs.reason,
        stored=rs.n_states,
        applied=applied,
        summary=red.summary() if red is not None else None,
    )
