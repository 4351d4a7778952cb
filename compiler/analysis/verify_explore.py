"""The pass that explores and judges deadlock freedom.

Per the :class:`~pnl.compiler.analysis.verify_plan.Plan`, either the full state space is explored
(and, with the reductions, when it stops at a budget before deciding, the stubborn-set
space answers deadlock freedom within what is left of the budgets), or only the
stubborn-set space (:mod:`pnl.compiler.analysis.stubborn`), which holds every dead and stuck
marking when complete."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pnl.compiler.analysis.memory import peak_rss_bytes
from pnl.compiler.analysis.query import step_info, step_names
from pnl.compiler.analysis.statespace import Budget, StateSpace, explore
from pnl.compiler.analysis.stubborn import explore_reduced
from pnl.compiler.analysis.verify_context import Context
from pnl.compiler.analysis.verify_plan import Plan
from pnl.compiler.analysis.verify_verdict import (
    HOLDS,
    UNKNOWN,
    DeadlockDetail,
    Verdict,
    counterexample,
)

STUBBORN = "stubborn-deadlock"  # the reduction's name in the report's ``applied``


@dataclass(frozen=True)
class Exploration:
    """``space``: the state space the later passes read (the full one, or ``reduced``
    when the full one is not built); ``reduced``: the stubborn-set space, if one was
    explored; ``deadlock``: the deadlock-freedom verdict; ``applied``: the reductions it
    was answered with."""

    space: StateSpace
    reduced: StateSpace | None
    deadlock: Verdict
    applied: tuple[str, ...]


def explore_space(ctx: Context) -> Exploration:
    p = ctx.get(Plan)
    if not p.full:
        reduced = reduced_space(ctx, p.max_states, ctx.left())
        deadlock, _ = deadlock_verdict(ctx, reduced)
        return Exploration(reduced, reduced, deadlock, (STUBBORN,))
    ss = explore(ctx.compiled, p.budget, ctx.progress)
    deadlock, decided = deadlock_verdict(ctx, ss)
    remaining = ctx.left()
    if (
        not ctx.options.reduction
        or decided
        or ss.reason is None
        or "stop condition" in ss.reason
        or (remaining is not None and remaining <= 0.05)
    ):
        return Exploration(ss, None, deadlock, ())
    # the full space is too big for its budget: answer deadlock freedom on the reduced
    # space, within what is left of the time and memory budgets
    reduced = reduced_space(ctx, p.max_states, remaining)
    verdict, decided = deadlock_verdict(ctx, reduced)
    if decided:
        return Exploration(ss, reduced, verdict, (STUBBORN,))
    return Exploration(ss, reduced, deadlock, ())


def reduced_space(ctx: Context, max_states: int, timeout: float | None) -> StateSpace:
    """The stubborn-set exploration for the deadlock verdict, stopped at the first dead
    marking that is not final.  Sure seeds keep the stuck markings (host waits) too.  Its
    memory budget is what the process has not used of ``options.max_bytes`` since
    ``ctx.rss0`` (at least a tenth of it)."""
    max_bytes = ctx.options.max_bytes
    if max_bytes is not None:
        max_bytes = max(max_bytes // 10, max_bytes - max(0, peak_rss_bytes() - ctx.rss0))
    budget = Budget(max_states=max_states, timeout=timeout, keep_edges=False, max_bytes=max_bytes)
    return explore_reduced(ctx.compiled, budget, ctx.progress, "sure", True, ctx.final_rows)


def deadlock_verdict(ctx: Context, ss: StateSpace) -> tuple[Verdict, bool]:
    """Deadlock freedom from the dead and stuck markings of ``ss`` (full or reduced: both
    hold every dead and stuck marking when complete), minus the declared final markings;
    ``ss.hit`` is a dead non-final marking where the exploration stopped.  Also says whether
    the verdict is decided: a dead marking was found, or ``ss`` is complete."""
    a = ctx.abstraction
    net = ctx.net

    def final_mask(idx: np.ndarray) -> np.ndarray:
        if not a.model.finals or not idx.size:
            return np.zeros(idx.size, dtype=bool)
        return ctx.final_rows(ss.rows(idx))

    dead = ss.dead
    stuck = ss.stuck
    dead_bad = dead[~final_mask(dead)] if dead.size else dead
    stuck_bad = stuck[~final_mask(stuck)] if stuck.size else stuck
    n_final_dead = int(dead.size - dead_bad.size)
    if ss.hit is not None:
        dead_bad = np.append(dead_bad, ss.hit)
    n_dead = int(dead.size) + (ss.hit is not None)
    if dead_bad.size:
        i = int(dead_bad.min())
        path = ss.path(i)
        found = DeadlockDetail(
            step_info(a, path), net.marking_text(ss.marking(i)), n_dead, n_final_dead
        )
        return counterexample(a, path, "a dead marking is reachable", found), True
    if stuck_bad.size:
        i = int(stuck_bad.min())
        path = ss.path(i)
        waits = DeadlockDetail(step_info(a, path), None, n_dead, n_final_dead)
        reason = (
            "the net may wait forever on the host (only guarded transitions or host moves "
            f"enabled) in {net.marking_text(ss.marking(i))}"
        )
        return Verdict(UNKNOWN, step_names(a, path), reason, waits), ss.complete
    counts = DeadlockDetail(dead_markings=n_dead, final_dead_markings=n_final_dead)
    if ss.complete:
        return Verdict(HOLDS, None, None, counts), True
    return Verdict(UNKNOWN, None, ss.reason or "exploration incomplete", counts), False
