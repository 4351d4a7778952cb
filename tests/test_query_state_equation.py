"""The state equation inside the query engine answers only what exploration would answer.

Random nets (timed, with capacities, weights, inhibitor and read arcs, some with host places;
each also read ``untimed``, where the abstraction is exact) and random state formulas: with
the state equation on (asked first, or after a few explored markings) every ``E F p`` /
``A G p`` and upper bound gets the answer and the witness of the complete exploration with it
off, whether the LP (technique ``STATE_EQUATION``) or the exploration decided it; what the
engine hands the LP is checked against every explored marking.  The corpus's
ReachabilityCardinality and UpperBounds files of the small models still agree with the
contest, with some answers from the LP.  Each test also asks that the LP decided something
(the proofs are not vacuous).
"""

from __future__ import annotations

import random
from dataclasses import replace
from pathlib import Path

import pytest
from builders import random_timed_net, small_mcc_models
from test_state_equation import random_formula

from pnl.build import NetBuilder
from pnl.compiler.analysis.query import (
    QueryOptions,
    QueryResult,
    check_queries,
    lp_place_bounds,
    on_abstraction,
    prepare,
)
from pnl.compiler.analysis.state_equation import INFEASIBLE, max_tokens, may_reach
from pnl.compiler.analysis.statespace import Budget, explore
from pnl.compiler.analysis.verify import Options, verify
from pnl.compiler.formats.mcc_oracle import oracle_path, read_oracle
from pnl.compiler.formats.mcc_xml import read_labelled_properties
from pnl.compiler.formats.pnml_read import load_pnml
from pnl.ir import Compare, HostRole, Net
from pnl.temporal import All, Atom, Exists, Finally, Globally, Query

# the LP first (after=0), or after an exploration of a few markings, which decides some
# queries, before the LP and a second exploration decide the rest
# the LP alone, on and off (the other reductions change which shortest witness is found)
ON = QueryOptions(
    max_states=20_000, state_equation_timeout=5.0, state_equation_after=0, reduction=False
)
OFF = QueryOptions(max_states=20_000, state_equation=False, reduction=False)


def with_hosts(net: Net, rnd: random.Random) -> Net:
    """``net`` with one place turned into a host input or output place."""
    p = rnd.randrange(len(net.places))
    role = rnd.choice([HostRole.INPUT, HostRole.OUTPUT])
    places = tuple(replace(q, host=role) if q.index == p else q for q in net.places)
    return replace(net, places=places)


def over_capacity(net: Net, rnd: random.Random) -> Net:
    """``net`` with a capped place starting above its capacity (a PNML net may)."""
    capped = [p for p in net.places if p.capacity is not None]
    if not capped:
        return net
    p = rnd.choice(capped)
    assert p.capacity is not None
    bigger = replace(p, initial=p.capacity + 1)
    return replace(net, places=tuple(bigger if q is p else q for q in net.places))


def random_net(seed: int) -> Net:
    rnd = random.Random(seed * 7 + 1)
    net = random_timed_net(seed)
    if rnd.random() < 0.15:
        net = over_capacity(net, rnd)
    return with_hosts(net, rnd) if rnd.random() < 0.3 else net


def _finite(net: Net, untimed: bool) -> bool:
    prep = prepare(net, untimed)
    return explore(prep.compiled, Budget(max_states=OFF.max_states, keep_edges=False)).complete


def _answer(r: QueryResult) -> object:
    return (r.status, r.value) if r.logic == "bound" else r.status


@pytest.mark.slow
def test_state_equation_answers_agree_with_exploration() -> None:
    decided = holds_or_violated = 0
    for seed in range(140):
        net = random_net(seed)
        rnd = random.Random(seed)
        queries = []
        for k in range(6):
            f = random_formula(rnd, len(net.places), len(net.transitions))
            quant = Exists(Finally(f)) if k % 2 == 0 else All(Globally(f))
            queries.append(Query(f"q{k}", quant, "ctl"))
        subset = tuple(sorted(rnd.choices(range(len(net.places)), k=rnd.randint(1, 3))))
        queries.append(Query("ub", None, "bound", subset))
        for untimed in (False, True):
            if not _finite(net, untimed):
                continue  # the exploration cannot finish (see the pump tests below)
            opts = replace(ON, untimed=untimed, state_equation_after=seed % 3 * 4)
            on = check_queries(net, queries, opts)
            off = check_queries(net, queries, replace(OFF, untimed=untimed))
            for q, a, b in zip(queries, on, off, strict=True):
                # the same answer, the same shortest witness, whoever decided it
                assert (_answer(a), a.witness) == (_answer(b), b.witness), (seed, q, a, b, net)
                if "STATE_EQUATION" in a.techniques:
                    decided += 1
                    holds_or_violated += a.status != "unknown"
    assert decided >= 100 and holds_or_violated >= 50, (decided, holds_or_violated)


def test_proofs_and_ceilings_hold_on_every_explored_marking() -> None:
    """What the engine hands the LP (the abstraction's net, its place bounds, ``fireable``
    turned into abstract transitions) checked against the complete state space, with the
    engine's own evaluation of the atoms: no proved-unreachable target holds in a reachable
    marking, no LP maximum is below a reachable sum (a place listed twice counts twice)."""
    proofs = ceilings = 0
    for seed in range(60):
        net = random_net(seed)
        rnd = random.Random(seed + 1000)
        for untimed in (False, True):
            prep = prepare(net, untimed)
            ss = explore(prep.compiled, Budget(max_states=20_000, keep_edges=False))
            if not ss.complete:
                continue
            a, rows = prep.abstraction, ss.markings
            bounds = lp_place_bounds(a, prep.invariants)
            for _ in range(6):
                f = random_formula(rnd, len(net.places), len(net.transitions))
                target = on_abstraction(f, prep.atoms.starts)
                r = may_reach(a.net, target, uncapped=a.uncapped, bounds=bounds, time_limit=5)
                if r.status == INFEASIBLE:
                    proofs += 1
                    assert not prep.atoms.evaluate(f, rows).any(), (seed, untimed, f, net)
            places = rnd.choices(range(len(net.places)), k=3)
            r = max_tokens(a.net, places, bounds=bounds, time_limit=5)
            if r.value is not None:
                ceilings += 1
                top = max(sum(int(m[p]) for p in places) for m in rows)
                assert r.value >= top, (seed, untimed, places, net)
    assert proofs >= 30 and ceilings >= 30, (proofs, ceilings)


def test_an_unbounded_net_gets_the_proof_without_exploring() -> None:
    """A token pump: exploration never ends, the state equation proves B's parity.  (The
    reachability-preserving stubborn sets prove it too, by exploring three markings: once B
    passes 3 nothing lowers it; that is checked last.)"""
    b = NetBuilder("pump")
    b.place("A", 1)
    b.place("B")
    b.transition("T", {"A": 1}, {"A": 1, "B": 2})
    net = b.build()
    odd = Atom(Compare(((1, 1),), "==", 3))  # B is always even
    qs = [Query("odd", Exists(Finally(odd)), "ctl"), Query("even", All(Globally(odd)), "ctl")]
    lp_only = QueryOptions(max_states=1_000, reduction=False)
    on = check_queries(net, qs, lp_only)
    assert [r.status for r in on] == ["violated", "violated"]  # AG fails at once: B == 0
    assert on[0].techniques == ("STATE_EQUATION",) and on[1].witness == []
    off = replace(lp_only, state_equation=False)
    assert check_queries(net, qs[:1], off)[0].status == "unknown"
    (pruned,) = check_queries(net, qs[:1], replace(off, reduction=True))
    assert pruned.status == "violated" and "STUBBORN_SETS" in pruned.techniques


def test_upper_bound_stops_at_the_lp_bound() -> None:
    """No P-semiflow covers C (U destroys its tokens, P pumps D), yet the equation bounds C
    by twice the initial tokens of B: the exploration stops at the first marking with
    C == 4, while without the LP it never ends."""
    b = NetBuilder("ub")
    b.place("A", 1)
    b.place("B", 2)
    b.place("C")
    b.place("D")
    b.transition("T", {"B": 1}, {"C": 2})
    b.transition("U", {"C": 1}, {})
    b.transition("P", {"A": 1}, {"A": 1, "D": 1})
    q = Query("c", None, "bound", (2,))
    (r,) = check_queries(b.build(), [q], QueryOptions(max_states=1_000))
    assert (r.status, r.value, r.techniques) == ("holds", 4, ("EXPLICIT", "STATE_EQUATION"))
    no_lp = QueryOptions(max_states=1_000, state_equation=False)
    assert check_queries(b.build(), [q], replace(no_lp, structural=False))[0].status == "unknown"
    # the structural reductions drop the pump (D is read by nothing): the rest is finite
    (r,) = check_queries(b.build(), [q], no_lp)
    assert (r.status, r.value) == ("holds", 4) and "STRUCTURAL_REDUCTION" in r.techniques


def test_the_report_uses_it_when_the_exploration_stops() -> None:
    import pnl

    net = pnl.loads(
        """net N { place a = 1, b, c;
        transition PUMP: a -> a, b;
        transition MOVE: b -> c;
        property never: reachable a == 2;
        property one: invariant a == 1; }"""
    )
    got = {n: v for n, _, v in verify(net, Options(max_states=200, liveness=False)).properties}
    assert got["never"].status == "violated"
    assert got["never"].reason == "no solution of the state equation satisfies it"
    assert got["one"].status == "holds"
    off = verify(net, Options(max_states=200, liveness=False, reduction=False))
    assert {v.status for _, _, v in off.properties} == {"unknown"}


LP_FIRST = QueryOptions(state_equation_after=0)


@pytest.mark.slow
def test_corpus_oracles_with_the_state_equation(corpus: Path) -> None:
    models = small_mcc_models(2_000)
    assert models
    wrong: list[str] = []
    by_lp = total = 0
    for model in models:
        d = corpus / "mcc" / model
        net = load_pnml(str(d / "model.pnml"))
        for exam in ("ReachabilityCardinality", "UpperBounds"):
            path = d / f"{exam}.xml"
            if not path.is_file():
                continue
            labelled = read_labelled_properties(path, net)
            oracle = read_oracle(oracle_path(d, exam))
            results = check_queries(net, [q for _, q in labelled], LP_FIRST)
            for (label, q), r in zip(labelled, results, strict=True):
                total += 1
                by_lp += "STATE_EQUATION" in r.techniques
                got = r.value if q.logic == "bound" else r.status == "holds"
                if r.status == "unknown" or got != oracle.get(label):
                    wrong.append(f"{model} {label}: {r.status} {got} vs {oracle.get(label)}")
    assert not wrong, "\n".join(wrong)
    assert by_lp >= 60, (by_lp, total)


@pytest.mark.parametrize("flag", [[], ["--no-reduction"]])
def test_cli_switch(tmp_path: Path, flag: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    from pnl.cli import main

    m = tmp_path / "n.pnl"
    m.write_text("net N { place a = 1, b; transition PUMP: a -> a, b; }")
    args = ["verify", str(m), "--query", "EF a == 2", "--format", "mcc", "--max-states", "50"]
    assert main([*args, *flag]) == (3 if flag else 1)
    out = capsys.readouterr().out
    # with the reductions, the stubborn sets (no transition raises a) or the LP prove it
    assert ("FALSE TECHNIQUES" in out) == (not flag), out
