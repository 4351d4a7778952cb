"""Structural upper bounds of token sums from P-semiflows (:mod:`pnl.compiler.analysis.invariants`).

For a P-semiflow ``y`` (``y . m`` constant over reachable markings) covering every place of a
set ``S`` (``y[p] > 0``), ``sum(m[p] for p in S) <= floor(y . m0 / min(y[p] for p in S))``.
Each place alone is bounded the same way, and the sum of those bounds bounds the sum too;
:func:`structural_sum_bound` returns the smallest of these bounds (``None``: no semiflow covers
some place of ``S``).  The bound is sound but not always attained: the MCC's UpperBounds answer
is the exact maximum, so :mod:`pnl.compiler.analysis.query` explores unless the initial marking (or
some explored marking) already attains it.

>>> structural_sum_bound([{0: 1, 1: 1}], [3, 0], [0, 1]), structural_sum_bound([], [3, 0], [0])
(3, None)
"""

from __future__ import annotations

from collections.abc import Sequence


def structural_sum_bound(
    semiflows: Sequence[dict[int, int]], m0: Sequence[int], places: Sequence[int]
) -> int | None:
    """The smallest structural bound of ``sum(m[p] for p in places)`` (``None`` if unknown).

    A place listed twice counts twice.
    """
    if not places:
        return 0
    best: int | None = None
    single: dict[int, int] = {}
    for y in semiflows:
        total = sum(c * m0[p] for p, c in y.items())
        for p, c in y.items():
            b = total // c
            if p not in single or b < single[p]:
                single[p] = b
        if all(y.get(p, 0) > 0 for p in places) and len(set(places)) == len(places):
            b = total // min(y[p] for p in places)
            best = b if best is None else min(best, b)
    if all(p in single for p in places):
        s = sum(single[p] for p in places)
        best = s if best is None else min(best, s)
    return best
