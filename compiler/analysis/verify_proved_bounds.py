"""The pass that bounds places before any exploration: the P-semiflows' structural bounds
(from the context) and, with the reductions, the state equation's bound of each place no
P-semiflow covers, then an inductive invariant's bound of each place still open
(:mod:`pnl.compiler.analysis.inductive`: the places whose bound rests on an inhibitor arc or a
capacity, which the state equation ignores)."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from pnl.compiler.analysis.abstraction import Abstraction
from pnl.compiler.analysis.inductive import inductive_bounds
from pnl.compiler.analysis.invariants import Invariants
from pnl.compiler.analysis.query import lp_place_bounds
from pnl.compiler.analysis.state_equation import FEASIBLE, max_tokens
from pnl.compiler.analysis.verify_context import Context

INDUCTIVE_SHARE = 2.5


@dataclass(frozen=True)
class ProvedBounds:
    """Place -> a bound proved without exploring: ``state_equation`` holds the state
    equation's, ``inductive`` the inductive invariants' (places the others leave open),
    ``known`` those and the structural bounds (which win where both are)."""

    state_equation: dict[int, int]
    inductive: dict[int, int]
    known: dict[int, int]

    def all_known(self, places: Sequence[int]) -> bool:
        return all(p in self.known for p in places)


def proved_bounds(ctx: Context) -> ProvedBounds:
    """The bounds proved by the P-semiflows and (``options.reduction``) the state
    equation and the inductive invariants, within ``ctx.invariant_timeout`` for the state
    equation and :data:`INDUCTIVE_SHARE` times that for the inductive invariants (one
    mixed-integer program per place)."""
    lp: dict[int, int] = {}
    ind: dict[int, int] = {}
    if ctx.options.reduction:
        open_places = [p for p in ctx.places_to_bound if p not in ctx.structural]
        lp = lp_bounds(ctx.abstraction, ctx.invariants, open_places, ctx.invariant_timeout)
        rest = [p for p in open_places if p not in lp]
        if rest:
            ub = bounds_vector(ctx, lp)
            seconds = INDUCTIVE_SHARE * ctx.invariant_timeout
            ind = inductive_bounds(ctx.compiled, rest, ub, seconds, ctx.invariants.p)
    return ProvedBounds(lp, ind, {**lp, **ind, **ctx.structural})


def bounds_vector(ctx: Context, proved: Mapping[int, int]) -> list[float]:
    """An upper bound of every place of the abstraction (``inf``: none known): the
    capacity and P-semiflow bounds of
    :func:`~pnl.compiler.analysis.query.lp_place_bounds`, tightened by ``proved``."""
    out = lp_place_bounds(ctx.abstraction, ctx.invariants)
    for p, b in proved.items():
        out[p] = min(out[p], float(b))
    return out


def lp_bounds(
    a: Abstraction, inv: Invariants, places: Sequence[int], seconds: float
) -> dict[int, int]:
    """The state equation's bound of each of ``places`` it bounds, within ``seconds`` in
    all (an integer program each; a time limit leaves the rest unbounded)."""
    out: dict[int, int] = {}
    if not places:
        return out
    end = time.monotonic() + seconds
    ub = lp_place_bounds(a, inv)
    for p in places:
        left = end - time.monotonic()
        if left <= 0:
            break
        r = max_tokens(a.net, [p], bounds=ub, time_limit=min(left, 1.0))
        if r.status == FEASIBLE and r.value is not None:
            out[p] = r.value
    return out
