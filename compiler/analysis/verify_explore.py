"""The pass that explores and judges deadlock freedom.

Per the :class:`~pnl.compiler.analysis.verify_plan.Plan`, either the full state space is explored
(and, with the reductions, when it stops at a budget before deciding, the stubborn-set
space answers deadlock freedom within what is left of the budgets), or only the
stubborn-set space (:mod:`pnl.compiler.analysis.stubborn`), which holds every dead and stuck
marking when complete.  With the reductions, when neither decides, the state equation
refined by inductive invariants may prove deadlock freedom without exploring
(:mod:`pnl.compiler.analysis.invariant_proof`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pnl.compiler.analysis.invariant_proof import prove_unreachable, stuck_formula
from pnl.compiler.analysis.memory import peak_rss_bytes
from pnl.compiler.analysis.query import step_info, step_names
from pnl.compiler.analysis.statespace import Budget, StateSpace, explore
from pnl.compiler.analysis.stubborn import explore_reduced
from pnl.compiler.analysis.verify_context import Context
from pnl.compiler.analysis.verify_plan import Plan
from pnl.compiler.analysis.verify_proved_bounds import ProvedBounds, bounds_vector
from pnl.compiler.analysis.verify_verdict import (
    HOLDS,
    UNKNOWN,
    DeadlockDetail,
    InvariantProofDetail,
    Verdict,
    counterexample,
)

STUBBORN = "stubborn-deadlock"  # the reduction's name in the report's ``applied``
INVARIANTS = "invariant-deadlock"  # deadlock freedom proved by the invariant proof
FIRST_LOOK = 250_000  # markings of the stubborn-set space before the invariant proof
PROOF_SECONDS = 600.0  # the invariant proof's budget without a timeout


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
        return _reduced_only(ctx, p)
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
    proved = invariant_deadlock(ctx)
    if proved is not None:
        return Exploration(ss, reduced, proved, (INVARIANTS,))
    return Exploration(ss, reduced, deadlock, ())


def _reduced_only(ctx: Context, p: Plan) -> Exploration:
    """Deadlock freedom without the full space: the stubborn-set space up to
    :data:`FIRST_LOOK` markings, then the invariant proof, then the stubborn-set space
    within the whole budget."""
    first = min(p.max_states, FIRST_LOOK)
    reduced = reduced_space(ctx, first, ctx.left())
    deadlock, decided = deadlock_verdict(ctx, reduced)
    if decided:
        return Exploration(reduced, reduced, deadlock, (STUBBORN,))
    proved = invariant_deadlock(ctx)
    if proved is not None:
        return Exploration(reduced, reduced, proved, (STUBBORN, INVARIANTS))
    if first < p.max_states:
        reduced = reduced_space(ctx, p.max_states, ctx.left())
        deadlock, _ = deadlock_verdict(ctx, reduced)
    return Exploration(reduced, reduced, deadlock, (STUBBORN,))


def invariant_deadlock(ctx: Context) -> Verdict | None:
    """Deadlock freedom proved by the state equation and inductive invariants
    (:mod:`pnl.compiler.analysis.invariant_proof`): no dead or stuck marking that is not
    final is reachable.  ``None`` when the proof does not succeed within what is left of
    the timeout (:data:`PROOF_SECONDS` without one), or without the reductions."""
    if not ctx.options.reduction:
        return None
    left = ctx.left()
    seconds = PROOF_SECONDS if left is None else left
    if seconds < 0.5:
        return None
    a = ctx.abstraction
    bounds = bounds_vector(ctx, ctx.get(ProvedBounds).known)
    formula = stuck_formula(ctx.compiled, [f.predicate for f in a.model.finals])
    proof = prove_unreachable(
        a.net,
        ctx.compiled,
        formula,
        uncapped=a.uncapped,
        bounds=bounds,
        time_limit=seconds,
        flows=ctx.invariants.p,
    )
    if not proof.proved:
        return None
    names = a.net.place_names
    texts = tuple(i.text(names) for i in proof.invariants)
    why = (
        "proved without exploring: no dead or stuck marking that is not final solves the "
        f"state equation with {len(texts)} inductive invariant{'s' * (len(texts) != 1)}"
    )
    return Verdict(HOLDS, None, why, InvariantProofDetail(texts, proof.rounds))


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
