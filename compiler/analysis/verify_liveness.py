"""The pass that judges liveness, quasi-liveness and reversibility on the complete
reachability graph (:mod:`pnl.compiler.analysis.liveness`).

Only moves of the net count (not the host's).  On an inexact abstraction a transition
that never fires in it never fires in the model either (quasi-liveness violated stays
violated), but liveness and reversibility of the abstraction do not transfer: they are
``unknown`` with the abstraction's facts."""

from __future__ import annotations

from dataclasses import dataclass

from pnl.compiler.analysis.abstraction import Abstraction
from pnl.compiler.analysis.liveness import Liveness, analyse
from pnl.compiler.analysis.query import step_info
from pnl.compiler.analysis.statespace import StateSpace
from pnl.compiler.analysis.verify_context import Context
from pnl.compiler.analysis.verify_explore import Exploration
from pnl.compiler.analysis.verify_plan import Plan
from pnl.compiler.analysis.verify_verdict import (
    HOLDS,
    UNKNOWN,
    VIOLATED,
    DeadTransitionsDetail,
    LivenessDetail,
    ReversibilityDetail,
    TransitionLiveness,
    Verdict,
    counterexample,
)


@dataclass(frozen=True)
class LivenessVerdicts:
    """The three verdicts, and the graph analysis they come from (``None`` when not run)."""

    analysis: Liveness | None
    live: Verdict
    quasi_live: Verdict
    reversible: Verdict


def liveness(ctx: Context) -> LivenessVerdicts:
    ss = ctx.get(Exploration).space
    skipped = _not_judged(ctx, ss)
    if skipped is not None:
        none = Verdict(UNKNOWN, None, skipped)
        return LivenessVerdicts(None, none, none, none)
    assert ss.edges is not None
    a = ctx.abstraction
    lv = analyse(ss.n_states, len(a.net.transitions), ss.edges)
    return LivenessVerdicts(lv, _live(ctx, ss, lv), _quasi_live(ctx, lv), _reversible(a.exact, lv))


def _not_judged(ctx: Context, ss: StateSpace) -> str | None:
    """Why liveness is not judged, if it is not."""
    p = ctx.get(Plan)
    if not ctx.options.liveness or p.deadlock_only or p.safety:
        return "liveness not requested"
    if not ss.complete:
        return ss.reason or "exploration incomplete"
    if ss.edges is None:
        return (
            f"the reachability graph has {ss.n_edges} edges, more than the "
            f"{ctx.options.max_stored_edges} stored (raise --max-edges)"
        )
    return None


def _live(ctx: Context, ss: StateSpace, lv: Liveness) -> Verdict:
    a = ctx.abstraction
    tnames = [t.name for t in a.net.transitions]
    per = {tnames[t]: TransitionLiveness(lv.live[t], lv.quasi_live[t]) for t in range(len(tnames))}
    not_live = [t for t in range(len(tnames)) if not lv.live[t] and ctx.move[t]]
    if not not_live and a.exact:
        return Verdict(HOLDS, None, None, LivenessDetail(transitions=per))
    if not not_live:
        return Verdict(
            UNKNOWN,
            None,
            "live in the abstraction only: " + "; ".join(a.inexact_reasons),
            LivenessDetail(transitions=per),
        )
    t = not_live[0]
    path = ss.path(lv.non_live_witness[t])
    detail = LivenessDetail(step_info(a, path), tnames[t], tuple(tnames[x] for x in not_live), per)
    live = counterexample(a, path, f"{tnames[t]} can never fire again after this run", detail)
    if not a.exact:
        live.reason = "liveness of the abstraction does not transfer to the model: " + "; ".join(
            a.inexact_reasons
        )
    return live


def _quasi_live(ctx: Context, lv: Liveness) -> Verdict:
    a = ctx.abstraction
    tnames = [t.name for t in a.net.transitions]
    dead = [tnames[t] for t in range(len(tnames)) if not lv.quasi_live[t] and ctx.move[t]]
    if dead:
        # never firing in the over-approximation: it never fires in the model either
        return Verdict(VIOLATED, None, None, DeadTransitionsDetail(tuple(dead)))
    return _quasi_holds(a)


def _quasi_holds(a: Abstraction) -> Verdict:
    if a.exact:
        return Verdict(HOLDS)
    return Verdict(UNKNOWN, None, "every transition fires in the abstraction only")


def _reversible(exact: bool, lv: Liveness) -> Verdict:
    reason = None if exact else "abstraction only"
    if lv.reversible:
        return Verdict(
            HOLDS if exact else UNKNOWN, None, reason, ReversibilityDetail(lv.home_markings)
        )
    return Verdict(
        VIOLATED if exact else UNKNOWN,
        None,
        reason,
        ReversibilityDetail(lv.home_markings, lv.components, lv.bottom_components),
    )
