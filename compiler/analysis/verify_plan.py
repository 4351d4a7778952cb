"""The pass that plans the explorations: which properties are queries, whether the full
state space is built, the state budget and the exploration's :class:`Budget`.

The full state space is built unless the reductions are on and either only deadlock
freedom is asked (``deadlock_only``: the stubborn-set space, stopped at the first dead
marking that is not final) or ``safety_only`` holds and no query needs the reachability
graph (then every verdict is answered on a reduction of its own: the stubborn sets for
deadlocks, the state equation and reachability-preserving stubborn sets for the
properties, the P-semiflows, the state equation and the quick coverability look for
boundedness)."""

from __future__ import annotations

from dataclasses import dataclass

from pnl.compiler.analysis.query import needs_graph
from pnl.compiler.analysis.statespace import Budget
from pnl.compiler.analysis.stubborn import Stubborn, deadlock_stop
from pnl.compiler.analysis.verify_context import Context
from pnl.compiler.analysis.verify_coverability import CoverabilityLook
from pnl.formula import property_query
from pnl.ir import Property, PropertyKind
from pnl.temporal import Query

NOT_BUILT = "the full state space was not built (the verdicts were answered on reduced spaces)"
UNBOUNDED_MAX_STATES = 200_000  # the state budget of a net the quick look found a pump in


@dataclass(frozen=True)
class Plan:
    """``asked``: the declared properties but deadlock freedom, ``queries`` theirs (none
    with ``deadlock_only``); ``safety``: each verdict on its own reduced space; ``full``:
    the full state space is explored; ``max_states``: the state budget of every
    exploration; ``budget``: the first exploration's."""

    asked: list[Property]
    queries: list[Query]
    deadlock_only: bool
    safety: bool
    full: bool
    max_states: int
    budget: Budget


def plan(ctx: Context) -> Plan:
    o = ctx.options
    only = o.deadlock_only
    asked = [
        p for p in ctx.abstraction.model.properties if p.kind is not PropertyKind.DEADLOCK_FREE
    ]
    queries = [property_query(p) for p in asked] if not only else []
    safety = o.safety_only and o.reduction and not only and not needs_graph(ctx.prepared, queries)
    max_states = o.max_states
    if ctx.get(CoverabilityLook).unbounded:
        max_states = min(max_states, UNBOUNDED_MAX_STATES)
    full = not ((only or safety) and o.reduction)
    return Plan(asked, queries, only, safety, full, max_states, _budget(ctx, max_states))


def _budget(ctx: Context, max_states: int) -> Budget:
    """The first exploration's budget: edges kept for liveness and CTL/LTL properties; with
    ``deadlock_only`` it stops at the first dead marking that is not final."""
    o = ctx.options
    only = o.deadlock_only
    kinds = (PropertyKind.CTL, PropertyKind.LTL)
    temporal = any(p.kind in kinds for p in ctx.abstraction.model.properties)
    return Budget(
        max_states=max_states,
        timeout=ctx.left(),
        keep_edges=not only and (o.liveness or temporal),
        max_stored_edges=o.max_stored_edges,
        max_bytes=o.max_bytes,
        rss_base=ctx.rss0,
        stop=deadlock_stop(Stubborn(ctx.compiled), ctx.final_rows) if only else None,
    )
