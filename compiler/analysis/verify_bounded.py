"""The pass that judges boundedness and gives each model place its bounds.

A complete full state space decides it (its column maxima are the bounds); else a longer
coverability search (when the quick look was needed, did not finish and the full space is
incomplete) may find a pump or prove it bounded; else the proved bounds
(:mod:`pnl.compiler.analysis.verify_proved_bounds`) decide it when they cover every place.
Host-controlled places (host inputs, and host outputs kept at their initial marking) are
not bounded by the net: they have no bound and the verdict's reason says so."""

from __future__ import annotations

from dataclasses import dataclass

from pnl.compiler.analysis.abstraction import Abstraction
from pnl.compiler.analysis.coverability import Coverability, coverability
from pnl.compiler.analysis.query import step_info, step_names
from pnl.compiler.analysis.verify_context import Context
from pnl.compiler.analysis.verify_coverability import CoverabilityLook
from pnl.compiler.analysis.verify_explore import Exploration
from pnl.compiler.analysis.verify_plan import NOT_BUILT, Plan
from pnl.compiler.analysis.verify_proved_bounds import ProvedBounds
from pnl.compiler.analysis.verify_verdict import (
    HOLDS,
    UNKNOWN,
    PumpSteps,
    UnboundedDetail,
    Verdict,
    counterexample,
)

NO_BOUNDS = (
    "not proved by the P-semiflows, the state equation, inductive invariants or a quick "
    "coverability look, and not checked further (--safety-only: the full state space was "
    "not built)"
)

Bounds = dict[str, int | None]  # model place name -> its bound (None: none known)


@dataclass(frozen=True)
class Boundedness:
    """``verdict``; ``bounds``: each model place's exact bound where known; ``upper``: an
    upper bound where known; ``coverability``: the last coverability search, if any."""

    verdict: Verdict
    bounds: Bounds
    upper: Bounds
    coverability: Coverability | None


def boundedness(ctx: Context) -> Boundedness:
    a = ctx.abstraction
    ex = ctx.get(Exploration)
    cov = longer_coverability(ctx)
    names = a.net.place_names[: a.n_model_places]
    bounds: Bounds = {n: None for n in names}
    upper = _proved_upper(ctx, cov)
    if ex.space.complete and ctx.get(Plan).full:
        verdict = _from_space(ctx, bounds, upper)
    elif cov is not None and (cov.unbounded or cov.complete):
        verdict = _from_coverability(a, cov, bounds, upper)
    else:
        verdict = _from_proofs(ctx, cov)
    note = _host_note(a)
    if note and verdict.status == HOLDS:
        verdict.reason = (verdict.reason or "") + note
    return Boundedness(verdict, bounds, upper, cov)


def longer_coverability(ctx: Context) -> Coverability | None:
    """The quick look's coverability graph, or a longer search's (up to
    ``options.coverability_nodes`` nodes, within the time left, 10 s without a timeout)
    when the quick one was needed and incomplete and the full space is incomplete too."""
    look = ctx.get(CoverabilityLook)
    cov = look.graph
    p = ctx.get(Plan)
    space = ctx.get(Exploration).space
    remaining = ctx.left()
    if (
        p.deadlock_only
        or p.safety
        or not look.needed
        or (space.complete and p.full)
        or cov is None
        or cov.complete
        or (remaining is not None and remaining <= 0.2)
    ):
        return cov
    a = ctx.abstraction
    o = ctx.options
    return coverability(
        a.net,
        a.uncapped,
        max_nodes=min(o.coverability_nodes, o.max_states),
        timeout=10.0 if remaining is None else remaining,
    )


def _proved_upper(ctx: Context, cov: Coverability | None) -> Bounds:
    """Upper bounds from the proofs: the proved bounds, a complete coverability graph's."""
    a = ctx.abstraction
    known = ctx.get(ProvedBounds).known
    names = a.net.place_names
    upper: Bounds = {names[p]: None for p in range(a.n_model_places)}
    for p in range(a.n_model_places):
        if p in a.untracked:  # kept at its initial marking: its bound is the host's
            continue
        if p in known:
            upper[names[p]] = known[p]
        if cov is not None and cov.complete and p in cov.bounds:
            upper[names[p]] = cov.bounds[p]
    return upper


def _host_in(a: Abstraction, p: int) -> bool:
    return p in a.host_places and a.model.places[p].host.value == "in"


def _from_space(ctx: Context, bounds: Bounds, upper: Bounds) -> Verdict:
    """Bounded: the complete full space's column maxima are the bounds (upper bounds
    only, on an inexact abstraction)."""
    a = ctx.abstraction
    names = a.net.place_names
    colmax = ctx.get(Exploration).space.column_max()
    for p in range(a.n_model_places):
        if p in a.untracked or _host_in(a, p):
            continue
        val = int(colmax[p])
        upper[names[p]] = val
        if a.exact:
            bounds[names[p]] = val
    if a.exact:
        return Verdict(HOLDS, None, None)
    return Verdict(HOLDS, None, "bounds are upper bounds (state space of the abstraction)")


def _from_coverability(a: Abstraction, cov: Coverability, bounds: Bounds, upper: Bounds) -> Verdict:
    """The coverability graph's verdict: a pump (unbounded), or bounded if complete."""
    names = a.net.place_names
    n_model = a.n_model_places
    if cov.unbounded:
        verdict = _unbounded(a, cov)
        for p in cov.unbounded:
            if p < n_model:
                upper[names[p]] = None
    else:
        verdict = Verdict(HOLDS, None, "proved by the Karp-Miller coverability graph")
    if cov.complete and a.exact:
        for p, b in cov.bounds.items():
            if p < n_model:
                bounds[names[p]] = b
    return verdict


def _unbounded(a: Abstraction, cov: Coverability) -> Verdict:
    pump = cov.pump
    if pump is None:
        return Verdict(UNKNOWN, None, "unbounded in the coverability graph, no witness")
    names = a.net.place_names
    ts = pump.prefix + pump.cycle
    steps = PumpSteps(
        tuple(step_names(a, pump.prefix)),
        tuple(step_names(a, pump.cycle)),
        tuple(sorted(names[p] for p in pump.places)),
    )
    places = tuple(sorted(names[p] for p in cov.unbounded))
    return counterexample(a, ts, "unbounded", UnboundedDetail(step_info(a, ts), steps, places))


def _from_proofs(ctx: Context, cov: Coverability | None) -> Verdict:
    """Without a complete space nor a decisive coverability graph: bounded if the
    P-semiflows, or they with the state equation and the inductive invariants, bound
    every place; else unknown."""
    places = ctx.places_to_bound
    if all(p in ctx.structural for p in places):
        return Verdict(HOLDS, None, "every place is covered by a positive P-invariant")
    proved = ctx.get(ProvedBounds)
    if proved.all_known(places):
        by = ["a positive P-invariant"]
        if any(p in proved.state_equation for p in places):
            by.append("the state equation")
        if any(p in proved.inductive for p in places):
            by.append("an inductive invariant (inhibitor arcs and capacities included)")
        said = ", ".join(by[:-1]) + " or " + by[-1] if len(by) > 1 else by[0]
        return Verdict(HOLDS, None, "every place is bounded by " + said)
    p = ctx.get(Plan)
    if p.safety:
        return Verdict(UNKNOWN, None, NO_BOUNDS)
    space = ctx.get(Exploration).space
    why = (space.reason if p.full else NOT_BUILT) or "exploration incomplete"
    if cov is not None and cov.reason:
        why += f"; {cov.reason}"
    return Verdict(UNKNOWN, None, why)


def _host_note(a: Abstraction) -> str:
    names = a.net.place_names
    uncounted = [names[p] for p in sorted(a.host_places) if _host_in(a, p) or p in a.untracked]
    if not uncounted:
        return ""
    return "; host-controlled places are not bounded by the net: " + ", ".join(uncounted)
