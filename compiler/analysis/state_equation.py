"""The state equation as a proof engine: ``m = m0 + C·x`` over the integers, solved by HiGHS.

Every reachable marking ``m`` of a net satisfies ``m = m0 + C·x`` for the Parikh vector
``x >= 0`` of a firing sequence that reaches it (``C`` the incidence matrix ``post - pre``),
with ``m >= 0`` and ``m[p] <= capacity[p]``.  The converse does not hold: the equation
forgets the order of the firings, the inhibitor arcs and the read arcs.  So its solution set
*over-approximates* the reachable markings, and it is used in one direction only:

* :func:`may_reach` — when no integer solution satisfies a state formula ``φ``, no reachable
  marking does: ``E F φ`` is false and ``A G ¬φ`` holds, without exploring.  When a solution
  exists, nothing follows (``"feasible"``), and the caller explores.
* :func:`max_tokens` — the largest ``Σ m[p]`` over the solutions bounds every reachable
  marking's sum from above (the MCC's UpperBounds); it is the exact answer only when some
  reachable marking attains it.

Inhibitor arcs, read arcs and the order of firings only remove solutions of the real net, so
both answers are sound for nets with them, and for the verifier's untimed abstraction (which
over-approximates timed models in turn).

A state formula (:mod:`pnl.temporal`: linear comparisons, ``fireable``, ``deadlock``,
boolean connectives) becomes linear constraints in negation normal form.  A disjunction is
encoded with 0/1 indicator variables and big-M bounds taken from the places' bounds
(capacities, P-invariants); a constraint whose big-M is infinite (an unbounded place) is left
out.  Leaving a constraint out only enlarges the solution set, so an infeasible answer stays a
proof.  The solver is HiGHS through :func:`scipy.optimize.milp`; its time limit makes the
answer ``"unknown"``.

>>> from pnl.build import NetBuilder
>>> from pnl.ir import Compare
>>> from pnl.temporal import Atom
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B"); _ = b.place("C")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> net = b.build()
>>> may_reach(net, Atom(Compare(((1, 1), (2, 1)), ">=", 2))).status  # B + C >= 2
'infeasible'
>>> may_reach(net, Atom(Compare(((1, 1),), "==", 1))).status
'feasible'
>>> max_tokens(net, (0, 1)).value
1
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from scipy.optimize import Bounds, LinearConstraint
from scipy.sparse import coo_matrix

from pnl.compiler.analysis.highs import solve_milp
from pnl.firing import rule
from pnl.ir import And as PAnd
from pnl.ir import BoolConst, Compare, Net, Transition
from pnl.ir import Not as PNot
from pnl.ir import Or as POr
from pnl.temporal import And, Atom, Const, Deadlock, Fireable, Formula, Not, Or, is_state_formula

INF = float("inf")
FEASIBLE, INFEASIBLE, UNKNOWN = "feasible", "infeasible", "unknown"


@dataclass(frozen=True, slots=True)
class LpResult:
    """``status``: ``infeasible`` (a proof), ``feasible`` (no conclusion) or ``unknown``
    (time limit, or a formula the encoding does not take); ``value``: the optimum of
    :func:`max_tokens` (``None`` when unbounded or unknown)."""

    status: str
    value: int | None = None
    reason: str | None = None
    dropped: int = 0  # constraints left out (unbounded big-M): the relaxation is coarser
    marking: tuple[int, ...] | None = None  # may_reach: the marking of a solution found


# A linear constraint  sum(coef * m[p]) <= rhs, on place variables.
_Lin = tuple[tuple[tuple[int, int], ...], int]
# One alternative of a disjunction: constrains the markings under its indicator variable.
_Alt = Callable[[int | None], None]


@dataclass
class _Model:
    """The constraint system being built: rows over the variables m, x, z."""

    n_p: int
    n_t: int
    ub: list[float]  # upper bound of every place variable
    rows: list[tuple[dict[int, float], float, float]] = field(default_factory=list)
    n_z: int = 0
    dropped: int = 0

    def new_z(self) -> int:
        self.n_z += 1
        return self.n_p + self.n_t + self.n_z - 1

    def add(self, coefs: dict[int, float], lo: float, hi: float) -> None:
        self.rows.append((coefs, lo, hi))

    def literal(self, lin: _Lin, z: int | None) -> None:
        """``lin`` must hold (``z is None``) or must hold when ``z == 1`` (big-M)."""
        terms, rhs = lin
        coefs = {p: float(c) for p, c in terms}
        if z is None:
            self.add(coefs, -INF, float(rhs))
            return
        top = sum(c * self.ub[p] for p, c in terms if c > 0)
        if top == INF:
            self.dropped += 1  # cannot be switched off: leave it out (coarser, still sound)
            return
        big = top - rhs
        if big <= 0:
            return  # holds for every marking within the bounds
        coefs[z] = big  # sum + big*z <= rhs + big
        self.add(coefs, -INF, float(rhs) + big)


def _compare(c: Compare, negated: bool) -> list[list[_Lin]]:
    """``c`` (or ``not c``) as a disjunction of conjunctions of ``<=`` constraints."""
    op = c.op
    if negated:
        op = {"==": "!=", "!=": "==", "<": ">=", "<=": ">", ">": "<=", ">=": "<"}[op]
    pos = tuple(c.terms)
    neg = tuple((p, -k) for p, k in c.terms)
    k = c.const
    le = (pos, k)  # sum <= k
    lt = (pos, k - 1)  # sum < k (integers)
    ge = (neg, -k)  # sum >= k
    gt = (neg, -k - 1)  # sum > k
    return {
        "<=": [[le]],
        "<": [[lt]],
        ">=": [[ge]],
        ">": [[gt]],
        "==": [[le, ge]],
        "!=": [[lt], [gt]],
    }[op]


def _enabled(t: Transition, caps: Sequence[int | None], capped: bool) -> list[_Lin]:
    """The enabling conditions of ``t`` (its :func:`pnl.firing.rule`) as ``<=`` constraints
    (all must hold)."""
    r = rule(t, caps if capped else None)
    out: list[_Lin] = [(((p, -1),), -w) for p, w in r.need]
    out += [(((p, 1),), w - 1) for p, w in r.inhibit]
    out += [(((p, 1),), limit) for p, limit in r.room]
    return out


def _flip(lin: _Lin) -> _Lin:
    """``not (sum <= rhs)`` is ``-sum <= -rhs - 1``."""
    terms, rhs = lin
    return (tuple((p, -c) for p, c in terms), -rhs - 1)


class _Untaken(Exception):
    """A formula the encoding does not take (temporal operators)."""


def _encode(
    model: _Model,
    net: Net,
    f: Formula,
    z: int | None,
    negated: bool,
    capped: Sequence[bool],
) -> None:
    """Constrain the markings to satisfy ``f`` (``not f`` if ``negated``), under ``z``."""
    caps = [p.capacity for p in net.places]
    if isinstance(f, Const):
        if f.value == negated:  # false
            model.literal(((), -1), z)  # 0 <= -1
        return
    if isinstance(f, Not):
        _encode(model, net, f.item, z, not negated, capped)
        return
    if isinstance(f, And | Or):
        conj = isinstance(f, And) != negated
        if conj:
            for item in f.items:
                _encode(model, net, item, z, negated, capped)
        else:
            alts: list[_Alt] = [
                partial(_encode, model, net, g, negated=negated, capped=capped) for g in f.items
            ]
            _disjunction(model, alts, z)
        return
    if isinstance(f, Atom):
        _predicate(model, f.pred, z, negated)
        return
    if isinstance(f, Fireable | Deadlock):
        ts = f.transitions if isinstance(f, Fireable) else tuple(range(len(net.transitions)))
        some = isinstance(f, Fireable) != negated  # "some of ts is enabled"
        conds = [_enabled(net.transitions[t], caps, capped[t]) for t in ts]
        if some:
            _disjunction(model, [partial(_all, model, c) for c in conds], z)
        else:  # every one of ts is disabled: for each, some condition fails
            for c in conds:
                _disjunction(model, [partial(model.literal, _flip(lin)) for lin in c], z)
        return
    raise _Untaken(f"not a state formula: {type(f).__name__}")


def _predicate(model: _Model, pred: object, z: int | None, negated: bool) -> None:
    """A :mod:`pnl.ir` marking predicate, through the same connectives."""
    if isinstance(pred, Compare):
        alts = _compare(pred, negated)
        _disjunction(model, [partial(_all, model, a) for a in alts], z)
    elif isinstance(pred, BoolConst):
        if pred.value == negated:
            model.literal(((), -1), z)
    elif isinstance(pred, PNot):
        _predicate(model, pred.item, z, not negated)
    elif isinstance(pred, PAnd | POr):
        conj = isinstance(pred, PAnd) != negated
        if conj:
            for item in pred.items:
                _predicate(model, item, z, negated)
        else:
            subs: list[_Alt] = [partial(_predicate, model, g, negated=negated) for g in pred.items]
            _disjunction(model, subs, z)
    else:
        raise _Untaken(f"not a marking predicate: {pred!r}")


def _all(model: _Model, lins: list[_Lin], z: int | None) -> None:
    for lin in lins:
        model.literal(lin, z)


def _disjunction(model: _Model, alts: Sequence[_Alt], z: int | None) -> None:
    """One of ``alts`` (callbacks taking their indicator) must hold (when ``z == 1``)."""
    if not alts:
        model.literal(((), -1), z)  # the empty disjunction is false
        return
    if len(alts) == 1:
        alts[0](z)
        return
    zs = [model.new_z() for _ in alts]
    coefs = {zi: 1.0 for zi in zs}
    if z is None:
        model.add(coefs, 1.0, INF)  # sum z_i >= 1
    else:
        coefs[z] = -1.0  # sum z_i >= z
        model.add(coefs, 0.0, INF)
    for alt, zi in zip(alts, zs, strict=True):
        alt(zi)


def place_bounds(net: Net) -> list[float]:
    """An upper bound of every place: its capacity, else its P-invariant bound, else inf."""
    from pnl.compiler.analysis.invariants import invariants

    structural = invariants(net, timeout=1.0).structural_bounds(net)
    out: list[float] = []
    for p in net.places:
        b = [v for v in (p.capacity, structural.get(p.index)) if v is not None]
        out.append(float(min(b)) if b else INF)
    return out


def _solve(
    model: _Model, net: Net, objective: dict[int, float], time_limit: float
) -> tuple[str, float | None, tuple[int, ...] | None]:
    """Solve the system with the state equation; returns (status, objective value, the
    marking of the solution)."""
    n_p, n_t, n_z = model.n_p, model.n_t, model.n_z
    n = n_p + n_t + n_z
    r, c, v = [], [], []
    lo, hi = [], []
    row = 0
    for p in range(n_p):  # m[p] - sum_t C[p,t] x[t] = m0[p]
        r.append(row)
        c.append(p)
        v.append(1.0)
        lo.append(float(net.places[p].initial))
        hi.append(float(net.places[p].initial))
        row += 1
    for t in net.transitions:
        eff: dict[int, int] = {}
        for p, w in t.pre:
            eff[p] = eff.get(p, 0) - w
        for p, w in t.post:
            eff[p] = eff.get(p, 0) + w
        for p, e in eff.items():
            if e:
                r.append(p)
                c.append(n_p + t.index)
                v.append(float(-e))
    for coefs, rlo, rhi in model.rows:
        for var, val in coefs.items():
            r.append(row)
            c.append(var)
            v.append(val)
        lo.append(rlo)
        hi.append(rhi)
        row += 1
    a = coo_matrix((v, (r, c)), shape=(row, n)).tocsr()
    upper = np.array(model.ub + [INF] * n_t + [1.0] * n_z)
    cost = np.zeros(n)
    for var, val in objective.items():
        cost[var] = -val  # milp minimises
    res = solve_milp(
        cost,
        constraints=LinearConstraint(a, np.array(lo), np.array(hi)),
        integrality=np.ones(n),
        bounds=Bounds(np.zeros(n), upper),
        options={"time_limit": max(time_limit, 0.01), "presolve": True, "mip_rel_gap": 0.0},
    )
    if res.status == 0:
        # the dual bound, not the incumbent: an upper bound of the maximum even when the
        # solver stops within its tolerances
        best = getattr(res, "mip_dual_bound", None)
        if best is None or not np.isfinite(best):
            best = res.fun
        marking = None if res.x is None else tuple(int(round(v)) for v in res.x[:n_p])
        return FEASIBLE, None if best is None else -float(best), marking
    if res.status == 2:
        return INFEASIBLE, None, None
    if res.status == 3:
        return "unbounded", None, None
    return UNKNOWN, None, None


def may_reach(
    net: Net,
    formula: Formula,
    *,
    uncapped: frozenset[int] = frozenset(),
    bounds: Sequence[float] | None = None,
    time_limit: float = 5.0,
    invariants: Sequence[tuple[Sequence[int], int]] = (),
) -> LpResult:
    """Can a marking satisfying the state formula ``formula`` solve the state equation?

    ``infeasible`` proves that no reachable marking satisfies it.  ``uncapped``: transitions
    that skip the capacity check (the abstraction's ``T:finish``); ``bounds``: upper bounds
    of the places (default :func:`place_bounds`); ``invariants``: ``(weights, bound)``,
    linear invariants ``Σ weights[p]·m[p] <= bound`` that every reachable marking respects
    (as :mod:`pnl.compiler.analysis.inductive` proves them), added to the system.  A
    ``feasible`` answer gives the marking of the solution found.
    """
    if not is_state_formula(formula):
        return LpResult(UNKNOWN, reason="the state equation takes state formulas only")
    model = _Model(len(net.places), len(net.transitions), list(bounds or place_bounds(net)))
    capped = [t.index not in uncapped for t in net.transitions]
    try:
        _encode(model, net, formula, None, False, capped)
    except _Untaken as err:
        return LpResult(UNKNOWN, reason=str(err))
    for weights, bound in invariants:
        model.add({p: float(w) for p, w in enumerate(weights) if w}, -INF, float(bound))
    status, _, marking = _solve(model, net, {}, time_limit)
    if status == "unbounded":
        status = FEASIBLE
    reason = None if status != UNKNOWN else f"the solver reached its time limit ({time_limit} s)"
    return LpResult(status, None, reason, model.dropped, marking)


def max_tokens(
    net: Net,
    places: Sequence[int],
    *,
    bounds: Sequence[float] | None = None,
    time_limit: float = 5.0,
) -> LpResult:
    """The largest ``sum(m[p] for p in places)`` over the state equation's solutions: an
    upper bound of every reachable marking's (``value None``: unbounded or unknown).

    A place listed twice counts twice.  ``bounds``: upper bounds of the places that every
    reachable marking respects (default: the capacities).  The value is the solver's dual
    bound rounded down (within a tolerance of 1e-6), so it never falls below the optimum.
    """
    if bounds is None:
        ub = [INF if p.capacity is None else float(p.capacity) for p in net.places]
    else:
        ub = [float(b) for b in bounds]
    model = _Model(len(net.places), len(net.transitions), ub)
    objective: dict[int, float] = {}
    for p in places:
        objective[p] = objective.get(p, 0.0) + 1.0
    status, value, _ = _solve(model, net, objective, time_limit)
    if status == FEASIBLE and value is not None:
        return LpResult(FEASIBLE, int(np.floor(value + 1e-6)))
    if status == "unbounded":
        return LpResult(FEASIBLE, None, "the state equation allows any number of tokens")
    if status == INFEASIBLE:  # cannot happen: x = 0 solves it when m0 is within capacities
        return LpResult(INFEASIBLE, None, "the initial marking exceeds a capacity")
    return LpResult(UNKNOWN, None, f"the solver reached its time limit ({time_limit} s)")


__all__ = [
    "FEASIBLE",
    "INFEASIBLE",
    "UNKNOWN",
    "LpResult",
    "max_tokens",
    "may_reach",
    "place_bounds",
]
