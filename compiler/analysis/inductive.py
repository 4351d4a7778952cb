"""Place bounds from inductive linear invariants that may rest on inhibitor arcs and capacities.

The P-semiflows and the state equation ignore inhibitor arcs, so a place that is bounded only
because its producer waits for an inhibitor (an arm's ``READY_TO_PICK``: ``PLACING`` is
inhibited by it) is unbounded for them.  :func:`inductive_bounds` looks for a weight vector
``y >= 0`` with ``y[p] = 1`` and a bound ``b >= y·m0`` such that ``y·m <= b`` in every
reachable marking ``m`` of a compiled net, proved by induction over one firing: for each
transition ``t``

* either ``y·Δt <= 0`` (firing ``t`` never raises ``y·m``), or
* ``y·m + y·Δt <= b`` for every marking ``m`` in which ``t`` is enabled and which solves
  the state equation ``m = m0 + C·x`` (``x >= 0``, ``m >= 0``) within the bounds already
  known.  That polyhedron contains every reachable marking that enables ``t``; the enabling
  conditions of ``t`` bound it from below (input and read arcs) *and from above* (inhibitor
  arcs: ``m[q] <= w - 1``; capacities: ``m[q] <= c``), which is where the inhibitor arcs
  enter.  The second case is certified by a feasible solution of the dual linear program
  (Farkas): multipliers ``μ`` (free, ``Cᵀμ <= 0``), ``ν, α, β >= 0`` of the equation, the
  known bounds, the lower and the upper enabling conditions, with
  ``μ + ν - α + β >= y`` and ``μ·m0 + ν·U - α·need + β·top + y·Δt <= b``.

Both cases are linear in ``y``, ``b`` and the multipliers, so one mixed-integer program (a
0/1 choice of the case for each transition with an upper enabling condition; the others
must satisfy the first) finds the invariant with the least ``b``, which bounds ``m[p]``.
The invariant holds in the initial marking and is kept by every firing, so by induction in
every reachable one, and ``m[p] <= y·m`` since ``y >= 0``.  The certificate is checked
again after the solver: the weights must be fractions of denominator 720, the first case
is checked exactly, the dual certificates within a tolerance of 1e-6 (as the state
equation's bounds; ``y·m`` is a multiple of 1/720, so that tolerance cannot add a token).
A solution that does not check is no proof, and the place stays open here.

Sound for any net :class:`~pnl.compiler.analysis.statespace.CompiledNet` describes (weights,
inhibitor and read arcs, capacities, the verifier's untimed abstraction of timed models):
it only assumes the enabling test and the effect of each transition.

>>> from pnl.build import NetBuilder
>>> from pnl.compiler.analysis.statespace import compile_net
>>> b = NetBuilder("n")
>>> _ = b.place("idle", 1); _ = b.place("busy"); _ = b.place("job")
>>> _ = b.transition("take", pre={"idle": 1}, post={"busy": 1, "job": 1})
>>> _ = b.transition("done", pre={"busy": 1}, post={"idle": 1}, inhibit={"job": 1})
>>> _ = b.transition("use", pre={"job": 1})
>>> inductive_bounds(compile_net(b.build()), [2])   # job <= 1: `done` waits for it
{2: 1}
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.optimize import Bounds, LinearConstraint
from scipy.sparse import coo_matrix

from pnl.compiler.analysis.highs import solve_milp
from pnl.compiler.analysis.statespace import CompiledNet

INF = float("inf")
_Y = 4.0  # the largest weight of y (the target's weight is 1)
_L = 1e3  # the largest multiplier
_TOL = 1e-6
_B = 1e4  # the largest bound sought
_DEN = 720  # the weights of an accepted invariant are multiples of 1/_DEN (>> _TOL)


@dataclass(frozen=True)
class Invariant:
    """``Σ weights[q]·m[q] <= bound`` in every reachable marking (weights and bound in
    units of 1/:data:`_DEN`)."""

    weights: tuple[int, ...]
    bound: int

    def bound_of(self, q: int) -> int | None:
        """The bound of ``m[q]`` it gives (``None``: ``q`` has no weight)."""
        w = self.weights[q]
        return None if w <= 0 else self.bound // w

    def text(self, names: Sequence[str]) -> str:
        """As a linear inequality over the place names, in lowest terms.

        >>> Invariant((720, 0, 1440), 720).text(["a", "b", "c"])
        'a + 2 c <= 1'
        """
        g = math.gcd(self.bound, *self.weights)
        terms = [
            names[q] if w == g else f"{w // g} {names[q]}" for q, w in enumerate(self.weights) if w
        ]
        return " + ".join(terms) + f" <= {self.bound // g if g else 0}"


@dataclass
class _Rows:
    """A sparse constraint system ``lo <= A·v <= hi`` being built."""

    r: list[int] = field(default_factory=list)
    c: list[int] = field(default_factory=list)
    v: list[float] = field(default_factory=list)
    lo: list[float] = field(default_factory=list)
    hi: list[float] = field(default_factory=list)

    def add(self, coefs: dict[int, float], lo: float, hi: float) -> None:
        row = len(self.lo)
        for var, val in coefs.items():
            if val:
                self.r.append(row)
                self.c.append(var)
                self.v.append(val)
        self.lo.append(lo)
        self.hi.append(hi)


@dataclass(frozen=True)
class _Guarded:
    """The multipliers of one transition with upper enabling conditions (inhibitors,
    capacities): variable indices of its case choice ``g`` (1: ``y·Δt <= 0``), ``μ``,
    ``ν`` (per place with a known bound), ``α`` (per input/read condition) and ``β`` (per
    upper condition)."""

    t: int
    g: int
    mu: int  # first of n_places
    nu: dict[int, int]  # place -> variable
    alpha: tuple[tuple[int, int, int], ...]  # (variable, place, need)
    beta: tuple[tuple[int, int, int], ...]  # (variable, place, top)
    gamma: tuple[int, ...]  # per known invariant


def _upper_conditions(net: CompiledNet, t: int) -> list[tuple[int, int]]:
    """``(place, top)``: ``t`` is enabled only when ``m[place] <= top``."""
    out = [(int(p), int(v) - 1) for p, v in zip(net.inh_idx[t], net.inh_val[t], strict=True)]
    out += [(int(p), int(v)) for p, v in zip(net.cap_idx[t], net.cap_val[t], strict=True)]
    return out


class _Program:
    """The mixed-integer program (see the module's docstring) of the invariant with the
    least bound that weighs ``target`` by 1, or (``point``) of one that ``point`` violates
    the most; ``invariants``: invariants already proved, which bound the polyhedra of the
    second case like the known bounds."""

    def __init__(
        self,
        net: CompiledNet,
        known: Sequence[float],
        invariants: Sequence[Invariant] = (),
        target: int | None = None,
        point: Sequence[int] | None = None,
        flows: Sequence[Mapping[int, int]] | None = None,
    ) -> None:
        self.net = net
        # μ ranges over the P-subvariants (Cᵀμ <= 0), or over the span of ``flows``
        # (P-semiflows: Cᵀμ = 0 by construction, a smaller program)
        self.flows = None
        if flows is not None:
            self.flows = np.zeros((len(flows), net.n_places), dtype=np.int64)
            for k, f in enumerate(flows):
                for q, w in f.items():
                    self.flows[k, q] = w
        self.invariants = invariants
        self.point = None if point is None else np.asarray(point, dtype=np.int64)
        n_p = net.n_places
        self.n_p = n_p
        self.delta = np.asarray(net.delta, dtype=np.int64)
        self.m0 = np.asarray(net.initial, dtype=np.int64)
        self.known = known
        self.lo: list[float] = [0.0] * n_p
        self.hi: list[float] = [_Y] * n_p
        if target is not None:
            self.lo[target] = self.hi[target] = 1.0
        self.integral: list[int] = [0] * n_p
        self.b = self._var(0.0, _B)  # the invariant's bound b >= y·m0
        self.guarded: list[_Guarded] = []
        for t in range(net.n_transitions):
            ups = _upper_conditions(net, t)
            if ups and self.delta[t].any():
                self.guarded.append(self._multipliers(t, ups))

    def _var(self, lo: float, hi: float, integral: int = 0) -> int:
        self.lo.append(lo)
        self.hi.append(hi)
        self.integral.append(integral)
        return len(self.lo) - 1

    def _multipliers(self, t: int, ups: list[tuple[int, int]]) -> _Guarded:
        net = self.net
        g = self._var(0.0, 1.0, 1)
        width = self.n_p if self.flows is None else self.flows.shape[0]
        mu = len(self.lo)
        for _ in range(width):
            self._var(-_L, _L)
        nu = {q: self._var(0.0, _L) for q in range(self.n_p) if math.isfinite(self.known[q])}
        alpha = tuple(
            (self._var(0.0, _L), int(q), int(w))
            for q, w in zip(net.need_idx[t], net.need_val[t], strict=True)
        )
        beta = tuple((self._var(0.0, _L), q, top) for q, top in ups)
        gamma = tuple(self._var(0.0, _L) for _ in self.invariants)
        return _Guarded(t, g, mu, nu, alpha, beta, gamma)

    def rows(self) -> _Rows:
        n_p, d, m0 = self.n_p, self.delta, self.m0
        rows = _Rows()
        by_t = {g.t: g for g in self.guarded}
        for t in range(self.net.n_transitions):
            eff = {q: float(d[t, q]) for q in np.flatnonzero(d[t]).tolist()}
            if t not in by_t:
                rows.add(eff, -INF, 0.0)  # y·Δt <= 0
                continue
            gd = by_t[t]
            spread = _Y * float(np.abs(d[t]).sum()) + 1.0
            # g = 1: y·Δt <= 0 (else up to `spread`)
            rows.add({**eff, gd.g: spread}, -INF, spread)
            # g = 0: the dual certificate; with g = 1 zero multipliers satisfy it
            for q in range(n_p):
                rows.add(self._cover(gd, q), 0.0, INF)
            if self.flows is None:
                for s in range(self.net.n_transitions):  # Cᵀμ <= 0
                    nz = np.flatnonzero(d[s]).tolist()
                    if nz:
                        rows.add({gd.mu + q: float(d[s, q]) for q in nz}, -INF, 0.0)
            obj = self._value(gd, t)
            obj[gd.g] = -spread
            rows.add(obj, -INF, 0.0)
        init = {q: float(m0[q]) for q in range(n_p) if m0[q]}
        rows.add({**init, self.b: -1.0}, -INF, 0.0)  # y·m0 <= b
        if self.point is not None:  # y·point >= b + 1/2
            at = {q: float(self.point[q]) for q in range(n_p) if self.point[q]}
            rows.add({**at, self.b: -1.0}, 0.5, INF)
        return rows

    def _cover(self, gd: _Guarded, q: int) -> dict[int, float]:
        """The dual constraint of place ``q`` (``μ + ν - α + β + Σγ·inv - y >= 0`` at
        ``q``, relaxed by ``Y·g``)."""
        if self.flows is None:
            coefs = {gd.mu + q: 1.0, q: -1.0, gd.g: _Y}
        else:
            coefs = {gd.mu + k: float(w) for k, w in enumerate(self.flows[:, q]) if w}
            coefs.update({q: -1.0, gd.g: _Y})
        if q in gd.nu:
            coefs[gd.nu[q]] = 1.0
        for var, p, _ in gd.alpha:
            if p == q:
                coefs[var] = coefs.get(var, 0.0) - 1.0
        for var, p, _ in gd.beta:
            if p == q:
                coefs[var] = coefs.get(var, 0.0) + 1.0
        for var, inv in zip(gd.gamma, self.invariants, strict=True):
            if inv.weights[q]:
                coefs[var] = inv.weights[q] / _DEN
        return coefs

    def _value(self, gd: _Guarded, t: int) -> dict[int, float]:
        """The dual objective plus ``y·Δt - b`` (at most 0 for a certificate)."""
        n_p, d, m0 = self.n_p, self.delta, self.m0
        if self.flows is None:
            obj = {gd.mu + q: float(m0[q]) for q in range(n_p) if m0[q]}
        else:
            at0 = self.flows @ m0
            obj = {gd.mu + k: float(v) for k, v in enumerate(at0.tolist()) if v}
        for q, var in gd.nu.items():
            obj[var] = float(self.known[q])
        for var, _, w in gd.alpha:
            obj[var] = -float(w)
        for var, _, top in gd.beta:
            obj[var] = float(top)
        for var, inv in zip(gd.gamma, self.invariants, strict=True):
            obj[var] = inv.bound / _DEN
        for q in np.flatnonzero(d[t]).tolist():
            obj[q] = obj.get(q, 0.0) + float(d[t, q])
        obj[self.b] = -1.0
        return obj

    def solve(self, time_limit: float) -> Invariant | None:
        """A checked invariant that bounds the target, or ``None`` (none found)."""
        rows = self.rows()
        n = len(self.lo)
        a = coo_matrix((rows.v, (rows.r, rows.c)), shape=(len(rows.lo), n)).tocsr()
        cost = np.zeros(n)
        cost[self.b] = 1.0
        if self.point is not None:  # violated the most: the least b - y·point
            cost[: self.n_p] = -self.point
        res = solve_milp(
            cost,
            constraints=LinearConstraint(a, np.array(rows.lo), np.array(rows.hi)),
            integrality=np.array(self.integral),
            bounds=Bounds(np.array(self.lo), np.array(self.hi)),
            options={"time_limit": max(time_limit, 0.01), "presolve": True},
        )
        if res.x is None:
            return None
        return self.check(res.x)

    def check(self, x: npt.NDArray[np.float64]) -> Invariant | None:
        """The solver's invariant, checked again by itself: its weights as fractions of
        denominator :data:`_DEN` (else it is rejected), each transition that raises
        ``y·m`` (exactly, in integers) certified by its multipliers."""
        n_p, d, m0 = self.n_p, self.delta, self.m0
        scaled = x[:n_p] * _DEN
        y_int = np.rint(scaled).astype(np.int64)
        if (np.abs(scaled - y_int) > 1e-5).any() or (y_int < 0).any():
            return None
        y = y_int / _DEN
        b = int(math.floor((x[self.b] + _TOL) * _DEN))  # the bound, times _DEN
        if int(m0 @ y_int) > b:
            return None
        if self.point is not None and int(self.point @ y_int) <= b:
            return None
        by_t = {g.t: g for g in self.guarded}
        for t in range(self.net.n_transitions):
            rise = int(d[t] @ y_int)
            if rise <= 0:
                continue
            gd = by_t.get(t)
            if gd is None or not self._dual_ok(gd, x, y, rise / _DEN, b / _DEN):
                return None
        return Invariant(tuple(int(v) for v in y_int), b)

    def _dual_ok(
        self,
        gd: _Guarded,
        x: npt.NDArray[np.float64],
        y: npt.NDArray[np.float64],
        rise: float,
        b: float,
    ) -> bool:
        d, m0 = self.delta, self.m0
        if self.flows is None:
            mu = x[gd.mu : gd.mu + self.n_p]
        else:
            mu = self.flows.T @ x[gd.mu : gd.mu + self.flows.shape[0]]
        if (d @ mu > _TOL).any():
            return False
        cover = mu - y
        value = float(m0 @ mu) + rise
        for q, var in gd.nu.items():
            if x[var] < -_TOL:
                return False
            cover[q] += x[var]
            value += x[var] * float(self.known[q])
        for var, q, w in gd.alpha:
            if x[var] < -_TOL:
                return False
            cover[q] -= x[var]
            value -= x[var] * w
        for var, q, top in gd.beta:
            if x[var] < -_TOL:
                return False
            cover[q] += x[var]
            value += x[var] * top
        for var, inv in zip(gd.gamma, self.invariants, strict=True):
            if x[var] < -_TOL:
                return False
            cover += x[var] * np.asarray(inv.weights, dtype=np.float64) / _DEN
            value += x[var] * inv.bound / _DEN
        # y·m' is a multiple of 1/_DEN for an integer marking m', so within _TOL of b it
        # is at most b
        return bool((cover >= -_TOL).all()) and value <= b + _TOL


def inductive_bounds(
    net: CompiledNet,
    places: Sequence[int],
    known: Sequence[float] | None = None,
    time_limit: float = 5.0,
    flows: Sequence[Mapping[int, int]] | None = None,
) -> dict[int, int]:
    """A bound of each of ``places`` that an inductive invariant proves (see the module's
    docstring), within ``time_limit`` seconds in all; ``known``: bounds every reachable
    marking respects (``inf``: none), used by the proofs and extended by each bound found,
    so a bound may rest on an earlier one; ``flows``: the net's P-semiflows, if known (as
    in :func:`separating_invariant`).  Without inhibitor arcs and capacities an
    invariant is a P-subvariant, whose bound the state equation already gives: nothing is
    tried."""
    ub = [INF] * net.n_places if known is None else [float(b) for b in known]
    out: dict[int, int] = {}
    if not any(_upper_conditions(net, t) for t in range(net.n_transitions)):
        return out  # no inhibitor arc nor capacity: nothing beyond the state equation
    end = time.monotonic() + time_limit
    todo = [p for p in places if not math.isfinite(ub[p])]
    progress = True
    while todo and progress:
        progress = False
        for p in list(todo):
            left = end - time.monotonic()
            if left <= 0:
                return out
            got = _solve(net, ub, (), p, None, flows, left)
            if got is None:
                continue
            for q in list(todo):  # it bounds every place it weighs
                bq = got.bound_of(q)
                if bq is not None:
                    out[q] = bq
                    ub[q] = float(bq)
                    todo.remove(q)
            progress = True
    return out


def separating_invariant(
    net: CompiledNet,
    point: Sequence[int],
    known: Sequence[float] | None = None,
    invariants: Sequence[Invariant] = (),
    time_limit: float = 5.0,
    flows: Sequence[Mapping[int, int]] | None = None,
) -> Invariant | None:
    """An inductive invariant (as :func:`inductive_bounds` finds them) that the marking
    ``point`` violates, so ``point`` is not reachable; ``invariants``: ones already proved,
    which the proof may use.  ``None``: none found within ``time_limit`` seconds.

    With ``flows`` (P-semiflows of the net) the smaller program whose certificates take
    ``μ`` in their span is tried first (a few times faster), then the full one."""
    ub = [INF] * net.n_places if known is None else [float(b) for b in known]
    if not any(_upper_conditions(net, t) for t in range(net.n_transitions)):
        return None
    return _solve(net, ub, invariants, None, point, flows, time_limit)


def _solve(
    net: CompiledNet,
    known: Sequence[float],
    invariants: Sequence[Invariant],
    target: int | None,
    point: Sequence[int] | None,
    flows: Sequence[Mapping[int, int]] | None,
    time_limit: float,
) -> Invariant | None:
    """The program of :class:`_Program`, first with its certificates in the span of
    ``flows`` (when given: a few times smaller), then with every P-subvariant."""
    end = time.monotonic() + time_limit
    if flows is not None:
        got = _Program(net, known, invariants, target, point, flows).solve(time_limit)
        if got is not None:
            return got
    left = end - time.monotonic()
    return None if left <= 0 else _Program(net, known, invariants, target, point).solve(left)


__all__ = ["Invariant", "inductive_bounds", "separating_invariant"]
