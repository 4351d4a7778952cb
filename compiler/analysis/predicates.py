"""Marking predicates evaluated on many markings at once (vectorised :func:`pnl.ir.evaluate`).

>>> import numpy as np
>>> from pnl.ir import Compare
>>> holds_on(Compare(((0, 1), (1, 1)), "<=", 1), np.array([[1, 0], [1, 1]])).tolist()
[True, False]
"""

from __future__ import annotations

import operator
from typing import Any

import numpy as np
import numpy.typing as npt

from pnl.ir import And, BoolConst, Compare, Not, Or, Predicate

_OPS = {
    "==": operator.eq,
    "!=": operator.ne,
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
}


def holds_on(pred: Predicate, markings: Any) -> npt.NDArray[np.bool_]:
    """A boolean per row of ``markings`` (one marking per row, places as columns).

    ``markings`` is a 2-d array or anything with ``.shape`` and ``[:, p]`` column access
    (:class:`pnl.compiler.analysis.statespace.ColumnView`).
    """
    n = markings.shape[0]
    if isinstance(pred, Compare):
        columns = [(c, markings[:, p].astype(np.int64)) for p, c in pred.terms]
        reach = sum(abs(c) * int(col.max(initial=0)) for c, col in columns)
        if reach + abs(pred.const) >= 2**62:  # int64 could overflow: exact integers
            exact = np.zeros(n, dtype=object)
            for c, col in columns:
                exact += c * col.astype(object)
            return np.array([_OPS[pred.op](int(v), pred.const) for v in exact], dtype=bool)
        total = np.zeros(n, dtype=np.int64)
        for c, col in columns:
            total += c * col
        return np.asarray(_OPS[pred.op](total, pred.const), dtype=bool)
    if isinstance(pred, BoolConst):
        return np.full(n, pred.value, dtype=bool)
    if isinstance(pred, And):
        out = np.ones(n, dtype=bool)
        for item in pred.items:
            out &= holds_on(item, markings)
        return out
    if isinstance(pred, Or):
        out = np.zeros(n, dtype=bool)
        for item in pred.items:
            out |= holds_on(item, markings)
        return out
    if isinstance(pred, Not):
        return ~holds_on(pred.item, markings)
    raise TypeError(f"not a predicate: {pred!r}")


def places_of(pred: Predicate) -> set[int]:
    """The places a predicate reads."""
    if isinstance(pred, Compare):
        return {p for p, _ in pred.terms}
    if isinstance(pred, BoolConst):
        return set()
    if isinstance(pred, Not):
        return places_of(pred.item)
    out: set[int] = set()
    for item in pred.items:
        out |= places_of(item)
    return out
