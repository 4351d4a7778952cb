"""Token bounds for the C back end's integer widths, as ``pnlc verify`` proves them.

:func:`proved_bounds` runs the verifier (:func:`pnl.compiler.analysis.verify.verify`) with a
small budget and keeps its *sound upper bounds* (``upper_bounds``: from positive
P-invariants, a complete coverability graph, or the complete state space of the
untimed abstraction, whose runs include every timed run).  Places it cannot bound
(host ``in`` places, unbounded or unexplored ones) get ``None``; the C view then
falls back to the declared capacity or to the default width.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 3); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> proved_bounds(b.build())
[3, 3]
"""

from __future__ import annotations

from pnl.compiler.analysis.verify import Options, verify
from pnl.ir import Net


def proved_bounds(net: Net, timeout: float = 10.0, max_states: int = 200_000) -> list[int | None]:
    """Per place (by index): a proved upper bound on its tokens, or ``None``."""
    report = verify(net, Options(max_states=max_states, timeout=timeout, liveness=False))
    return [report.upper_bounds.get(p.name) for p in net.places]
