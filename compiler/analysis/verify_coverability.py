"""The pass that looks for a pump before exploring: a quick Karp-Miller coverability
search (:mod:`pnl.compiler.analysis.coverability`) when some place has no bound proved yet.  A
pump caps the exploration of an unbounded net; the boundedness pass
(:mod:`pnl.compiler.analysis.verify_bounded`) may search longer."""

from __future__ import annotations

from dataclasses import dataclass

from pnl.compiler.analysis.coverability import Coverability, coverability
from pnl.compiler.analysis.verify_context import Context
from pnl.compiler.analysis.verify_proved_bounds import ProvedBounds


@dataclass(frozen=True)
class CoverabilityLook:
    """``needed``: some place to bound has no proved bound; ``graph``: the quick search's
    result (``None`` when not needed)."""

    needed: bool
    graph: Coverability | None

    @property
    def unbounded(self) -> bool:
        """A pump was found: the net is unbounded."""
        return self.graph is not None and bool(self.graph.unbounded)


def quick_coverability(ctx: Context) -> CoverabilityLook:
    """At most 3,000 nodes and half a second (a twentieth of ``options.timeout``)."""
    if ctx.get(ProvedBounds).all_known(ctx.places_to_bound):
        return CoverabilityLook(False, None)
    o = ctx.options
    a = ctx.abstraction
    graph = coverability(
        a.net,
        a.uncapped,
        max_nodes=min(3_000, o.coverability_nodes, o.max_states),
        timeout=0.5 if o.timeout is None else min(0.5, o.timeout * 0.05),
    )
    return CoverabilityLook(True, graph)
