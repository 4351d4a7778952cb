"""The state equation never proves a reachable marking unreachable, nor bounds one too low.

The nets are the verifier's abstractions of random timed nets (capacities, weights, inhibitor
and read arcs, the start/finish split and the room places), explored completely; random state
formulas (linear comparisons, ``fireable``, ``deadlock``, connectives) are checked against
every reachable marking.  The test also asks that the proofs are not vacuous.
"""

from __future__ import annotations

import random
from collections.abc import Sequence

import pytest
from builders import random_timed_net

from pnl.build import NetBuilder
from pnl.compiler.analysis.state_equation import FEASIBLE, INFEASIBLE, max_tokens, may_reach
from pnl.compiler.analysis.verify import Options, verify
from pnl.firing import is_enabled
from pnl.ir import Compare, Net
from pnl.temporal import And, Atom, Const, Deadlock, Fireable, Formula, Not, Or

OPS = ["==", "!=", "<", "<=", ">", ">="]


def random_formula(rnd: random.Random, n_p: int, n_t: int, depth: int = 2) -> Formula:
    pick = rnd.random()
    if depth == 0 or pick < 0.45:
        kind = rnd.random()
        if kind < 0.6:
            terms = sorted(
                (p, rnd.choice([1, 1, 2, -1])) for p in rnd.sample(range(n_p), rnd.randint(1, 2))
            )
            return Atom(Compare(tuple(terms), rnd.choice(OPS), rnd.randint(0, 4)))
        if kind < 0.85:
            return Fireable(tuple(sorted(rnd.sample(range(n_t), rnd.randint(1, min(2, n_t))))))
        return Deadlock() if kind < 0.95 else Const(rnd.random() < 0.5)
    if pick < 0.6:
        return Not(random_formula(rnd, n_p, n_t, depth - 1))
    items = tuple(random_formula(rnd, n_p, n_t, depth - 1) for _ in range(rnd.randint(2, 3)))
    return And(items) if pick < 0.8 else Or(items)


def holds(f: Formula, net: Net, m: Sequence[int], uncapped: frozenset[int]) -> bool:
    caps = [p.capacity for p in net.places]

    def en(t: int) -> bool:
        return is_enabled(net.transitions[t], m, None if t in uncapped else caps)

    if isinstance(f, Atom):
        from pnl.ir import evaluate

        return evaluate(f.pred, m)
    if isinstance(f, Fireable):
        return any(en(t) for t in f.transitions)
    if isinstance(f, Deadlock):
        return not any(en(t) for t in range(len(net.transitions)))
    if isinstance(f, Const):
        return f.value
    if isinstance(f, Not):
        return not holds(f.item, net, m, uncapped)
    if isinstance(f, And):
        return all(holds(g, net, m, uncapped) for g in f.items)
    assert isinstance(f, Or)
    return any(holds(g, net, m, uncapped) for g in f.items)


@pytest.mark.slow
@pytest.mark.parametrize("chunk", range(2))
def test_no_reachable_marking_is_proved_unreachable(chunk: int) -> None:
    proofs = 0
    for seed in range(chunk, 120, 2):
        report = verify(random_timed_net(seed), Options(max_states=5_000, liveness=False))
        if not report.space.complete:
            continue
        a = report.abstraction
        net = a.net
        rows = [tuple(int(v) for v in row) for row in report.space.markings]
        rnd = random.Random(seed)
        for _ in range(8):
            f = random_formula(rnd, len(net.places), len(net.transitions))
            res = may_reach(net, f, uncapped=a.uncapped, time_limit=10.0)
            if res.status == INFEASIBLE:
                proofs += 1
                bad = [m for m in rows if holds(f, net, m, a.uncapped)]
                assert not bad, (seed, f, bad[0], net)
        for p in range(len(net.places)):
            ub = max_tokens(net, (p,), time_limit=10.0)
            if ub.status == FEASIBLE and ub.value is not None:
                assert ub.value >= max(m[p] for m in rows), (seed, p, net)
    assert proofs >= 20  # the engine proves things, not only "feasible"


def test_a_weighted_cycle_is_proved_safe() -> None:
    """Two tokens that move between A and B two at a time: A + B == 3 is never reached,
    nor a marking where both T and U are disabled (no deadlock)."""
    b = NetBuilder("cycle")
    b.place("A", 2)
    b.place("B")
    b.transition("T", {"A": 2}, {"B": 2})
    b.transition("U", {"B": 2}, {"A": 2})
    net = b.build()
    assert may_reach(net, Atom(Compare(((0, 1), (1, 1)), "==", 3))).status == INFEASIBLE
    assert may_reach(net, Atom(Compare(((0, 1),), "==", 1))).status == INFEASIBLE  # integers
    assert may_reach(net, Atom(Compare(((1, 1),), "==", 2))).status == FEASIBLE
    assert may_reach(net, Deadlock()).status == INFEASIBLE
    assert max_tokens(net, (0, 1)).value == 2


def test_inhibitor_arcs_only_remove_solutions() -> None:
    """An inhibitor arc does not enter the equation: the answer over-approximates."""
    b = NetBuilder("inh")
    b.place("A", 1)
    b.place("B", 1)
    b.place("C")
    b.transition("T", {"A": 1}, {"C": 1}, inhibit={"B": 1})
    net = b.build()
    # C == 1 is unreachable (B inhibits T forever), yet the equation has a solution
    assert may_reach(net, Atom(Compare(((2, 1),), "==", 1))).status == FEASIBLE
    # the capacity-free bound is the one of the equation
    assert max_tokens(net, (2,)).value == 1


def test_temporal_formulas_are_not_taken() -> None:
    from pnl.temporal import Exists, Finally

    b = NetBuilder("n")
    b.place("A", 1)
    res = may_reach(b.build(), Exists(Finally(Const(True))))
    assert res.status == "unknown" and "state formulas" in (res.reason or "")
