"""P- and T-semiflows (semi-positive invariants) by the Farkas / Fourier-Motzkin algorithm.

A P-semiflow is ``y >= 0, y != 0`` with ``y . C = 0`` (``C`` the place x transition
incidence matrix): ``y . m`` is the same in every reachable marking, whatever the inhibitor,
read arcs and capacities (they only restrict firing).  A T-semiflow is ``x >= 0`` with
``C . x = 0``: firing a sequence with Parikh vector ``x`` returns to the same marking.
:func:`semiflows` returns the minimal-support semiflows (each scaled to gcd 1), which generate
every semiflow by non-negative rational combinations.

Structural consequence used by the verifier: a place ``p`` with ``y[p] > 0`` in some
P-semiflow is bounded by ``floor(y . m0 / y[p])`` without any exploration.

>>> semiflows([[-1, 1], [1, -1]])  # two places exchanging one token
[{0: 1, 1: 1}]
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from math import gcd

from pnl.ir import Net


class TooManySemiflows(Exception):
    """The elimination grew beyond its budget (the result would be incomplete)."""


def _normal(vec: dict[int, int]) -> dict[int, int]:
    g = 0
    for v in vec.values():
        g = gcd(g, v)
    return {k: v // g for k, v in vec.items()} if g > 1 else vec


# A row of the elimination: its equation part (column -> value), its combination of the
# variables (variable -> coefficient) and its support (the bit set of those variables).
_Row = tuple[dict[int, int], dict[int, int], int]


class _Deadline:
    """Raises :class:`TooManySemiflows` once ``timeout`` seconds have passed since it began."""

    def __init__(self, timeout: float) -> None:
        self.t0 = time.monotonic()
        self.timeout = timeout

    def check(self) -> None:
        if time.monotonic() - self.t0 > self.timeout:
            raise TooManySemiflows(f"timeout after {self.timeout:g} s")


def semiflows(
    matrix: Sequence[Sequence[int]], max_rows: int = 4000, timeout: float = 5.0
) -> list[dict[int, int]]:
    """Minimal-support semi-positive ``y`` (as ``{row: coef}``) with ``y . matrix = 0``.

    ``matrix`` has one row per variable (place, for P-semiflows) and one column per
    equation.  Raises :class:`TooManySemiflows` past ``max_rows`` or ``timeout`` seconds.
    """
    deadline = _Deadline(timeout)
    cols = len(matrix[0]) if len(matrix) else 0
    rows: list[_Row] = [
        ({j: v for j, v in enumerate(mrow) if v}, {i: 1}, 1 << i) for i, mrow in enumerate(matrix)
    ]
    for j in range(cols):
        rows = _eliminate(rows, j, max_rows, deadline)
    out = [dict(sorted(_normal(r[1]).items())) for r in rows]
    out.sort(key=lambda d: sorted(d.items()))
    return out


def _eliminate(rows: list[_Row], j: int, max_rows: int, deadline: _Deadline) -> list[_Row]:
    """The rows with a zero in column ``j``: those that have one, and the minimal-support
    combinations of a positive with a negative one."""
    zero = [r for r in rows if j not in r[0]]
    pos = [r for r in rows if r[0].get(j, 0) > 0]
    neg = [r for r in rows if r[0].get(j, 0) < 0]
    new: list[_Row] = []
    for a in pos:
        for b in neg:
            sup = a[2] | b[2]
            if any((r[2] & sup) == r[2] for r in zero):
                continue  # not minimal: contains the support of a kept row
            new.append(_combine(a, b, j, sup))
            if len(new) % 256 == 0:
                deadline.check()
                if len(new) > 4 * max_rows:
                    raise TooManySemiflows(f"more than {max_rows} candidate rows")
        deadline.check()
    rows = zero + _minimal(new, deadline)
    if len(rows) > max_rows:
        raise TooManySemiflows(f"more than {max_rows} candidate rows")
    return rows


def _combine(a: _Row, b: _Row, j: int, sup: int) -> _Row:
    """The combination of ``a`` (positive in column ``j``) and ``b`` (negative there) that
    cancels column ``j``, divided by the gcd of all its entries; ``sup`` its support."""
    fa, fb = -b[0][j], a[0][j]
    g = gcd(fa, fb)
    fa, fb = fa // g, fb // g
    eq = {k: v for k, v in _sum(a[0], fa, b[0], fb).items() if v}
    comb = _sum(a[1], fa, b[1], fb)
    g2 = 0
    for v in (*eq.values(), *comb.values()):
        g2 = gcd(g2, v)
    if g2 > 1:
        eq = {k: v // g2 for k, v in eq.items()}
        comb = {k: v // g2 for k, v in comb.items()}
    return eq, comb, sup


def _sum(x: dict[int, int], fx: int, y: dict[int, int], fy: int) -> dict[int, int]:
    """``fx * x + fy * y`` (keys of ``x`` first, then the new ones of ``y``)."""
    out: dict[int, int] = {}
    for k, v in x.items():
        out[k] = out.get(k, 0) + fx * v
    for k, v in y.items():
        out[k] = out.get(k, 0) + fy * v
    return out


def _minimal(new: list[_Row], deadline: _Deadline) -> list[_Row]:
    """The rows of ``new`` whose support contains no other kept row's, smallest first."""
    new.sort(key=lambda r: bin(r[2]).count("1"))
    kept: list[_Row] = []
    for n_r, r in enumerate(new):
        if n_r % 256 == 0:
            deadline.check()
        if any((k[2] & r[2]) == k[2] for k in kept):
            continue
        kept.append(r)
    return kept


@dataclass(frozen=True)
class Invariants:
    """P- and T-semiflows of a net, or the reason they could not be computed."""

    p: list[dict[int, int]] | None
    t: list[dict[int, int]] | None
    p_reason: str | None = None
    t_reason: str | None = None

    def structural_bounds(self, net: Net) -> dict[int, int]:
        """``{place: bound}`` for every place covered by a P-semiflow."""
        m0 = net.initial_marking()
        out: dict[int, int] = {}
        for y in self.p or []:
            total = sum(c * m0[p] for p, c in y.items())
            for p, c in y.items():
                b = total // c
                if p not in out or b < out[p]:
                    out[p] = b
        return out


def incidence(net: Net) -> list[list[int]]:
    """The place x transition incidence matrix ``post - pre``."""
    c = [[0] * len(net.transitions) for _ in net.places]
    for t in net.transitions:
        for p, w in t.pre:
            c[p][t.index] -= w
        for p, w in t.post:
            c[p][t.index] += w
    return c


def p_semiflows(net: Net, timeout: float = 2.0) -> Invariants:
    """The P-semiflows only (they bound places and token sums), within ``timeout`` seconds;
    without T-semiflows."""
    try:
        return Invariants(semiflows(incidence(net), timeout=timeout), None)
    except TooManySemiflows as e:
        return Invariants(None, None, str(e))


def invariants(net: Net, timeout: float = 5.0) -> Invariants:
    """Compute both kinds of semiflows, each within ``timeout`` seconds."""
    c = incidence(net)
    p: list[dict[int, int]] | None
    t: list[dict[int, int]] | None
    p_reason = t_reason = None
    try:
        p = semiflows(c, timeout=timeout)
    except TooManySemiflows as e:
        p, p_reason = None, str(e)
    ct = [[c[i][j] for i in range(len(c))] for j in range(len(net.transitions))]
    try:
        t = semiflows(ct, timeout=timeout) if net.places else [{j: 1} for j in range(len(ct))]
    except TooManySemiflows as e:
        t, t_reason = None, str(e)
    return Invariants(p, t, p_reason, t_reason)


def semiflow_text(y: dict[int, int], names: Sequence[str]) -> str:
    """``2*A + B``."""
    return " + ".join(f"{c}*{names[i]}" if c != 1 else names[i] for i, c in sorted(y.items()))
