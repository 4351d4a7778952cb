"""The pass that answers the model's declared properties.

Every declared property but deadlock freedom (which reads the final markings and host
waits: the exploration pass's verdict) is a query of the one engine
(:mod:`pnl.compiler.analysis.query`): answered on the explored state space, or, when the plan
answers each verdict on its own reduced space (``safety``), by
:func:`~pnl.compiler.analysis.query.check_queries` with the state equation first."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

from pnl.compiler.analysis.query import (
    QueryOptions,
    QueryResult,
    QueryStats,
    answer_on_space,
    check_queries,
)
from pnl.compiler.analysis.verify_context import Context
from pnl.compiler.analysis.verify_explore import Exploration
from pnl.compiler.analysis.verify_plan import Plan
from pnl.compiler.analysis.verify_verdict import UNKNOWN, VIOLATED, PropertyDetail, Verdict
from pnl.ir import Property, PropertyKind

SKIPPED = "not checked (--deadlock-only)"


@dataclass(frozen=True)
class PropertyVerdicts:
    """``verdicts``: (name, origin, verdict) of each declared property, in order;
    ``applied``: the reductions the query engine used; ``stored``: the markings its
    explorations stored (off the exploration pass's spaces)."""

    verdicts: list[tuple[str, str, Verdict]]
    applied: tuple[str, ...]
    stored: int


def properties(ctx: Context) -> PropertyVerdicts:
    p = ctx.get(Plan)
    ex = ctx.get(Exploration)
    o = ctx.options
    stats = QueryStats()
    qopts = QueryOptions(state_equation=o.reduction, timeout=ctx.left())
    if p.safety:
        qopts = replace(
            qopts,
            max_states=p.max_states,
            max_bytes=o.max_bytes,
            invariant_timeout=o.invariant_timeout,
            state_equation_after=0,  # the LP first: no exploration for what it proves
        )
        got = check_queries(ctx.net, p.queries, qopts, ctx.progress, ctx.prepared, stats)
    else:
        got = answer_on_space(ctx.prepared, ex.space, p.queries, qopts)
    answers = dict(zip((q.name for q in p.asked), got, strict=False))
    verdicts = []
    for prop in ctx.abstraction.model.properties:
        if prop.kind is PropertyKind.DEADLOCK_FREE:
            v = ex.deadlock
        elif p.deadlock_only:
            v = Verdict(UNKNOWN, None, SKIPPED)
        else:
            v = _verdict(ctx, prop, answers)
        verdicts.append((prop.name, str(prop.origin), v))
    return PropertyVerdicts(verdicts, tuple(stats.applied), stats.stored)


def _verdict(ctx: Context, prop: Property, answers: Mapping[str, QueryResult]) -> Verdict:
    r = answers[prop.name]
    end = None if r.end is None else ctx.net.marking_text(r.end)
    reason = r.reason
    if reason is None and r.status == VIOLATED and prop.kind is PropertyKind.REACHABLE:
        reason = "no reachable marking satisfies it (exhaustive)"
        if "STATE_EQUATION" in r.techniques:
            reason = "no solution of the state equation satisfies it"
    return Verdict(r.status, r.witness, reason, PropertyDetail(r.witness_steps, r.loop, end))
