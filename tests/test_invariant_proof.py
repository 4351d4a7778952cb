"""The state equation refined by inductive invariants (pnl.compiler.analysis.invariant_proof)
proves only what holds: on random nets with weights, inhibitor and read arcs and capacities
a proof that no dead marking is reachable is never contradicted by the complete
reachability set of pnl.firing, nor by the full space of a random timed model's
abstraction; it proves Robot 3 deadlock-free without exploring."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pytest
from builders import random_model, random_timed_net, reference_space, untimed_nets
from hypothesis import given, settings

from pnl import load
from pnl.compiler.analysis.invariant_proof import prove_unreachable, stuck_formula
from pnl.compiler.analysis.statespace import compile_net
from pnl.compiler.analysis.verify import Options, verify
from pnl.compiler.analysis.verify_context import prepare
from pnl.compiler.analysis.verify_explore import invariant_deadlock
from pnl.compiler.analysis.verify_proved_bounds import proved_bounds
from pnl.ir import Net
from pnl.temporal import Deadlock


@settings(max_examples=300, deadline=None)
@given(untimed_nets(capacities=True, max_places=5, max_transitions=5))
def test_a_proved_deadlock_freedom_holds(net: Net) -> None:
    got = reference_space(net, limit=20_000)
    if got is None:
        return
    proof = prove_unreachable(net, compile_net(net), Deadlock(), time_limit=20.0)
    if proof.proved:
        assert got[2] == 0, [i.text(net.place_names) for i in proof.invariants]
    else:
        assert proof.reason


def test_invariants_refute_what_the_state_equation_admits() -> None:
    """The collision manager's pattern: a test inhibited by its own order; the equation
    alone admits a dead marking (stage and order marked), one invariant excludes it."""
    from pnl.build import NetBuilder
    from pnl.compiler.analysis.state_equation import may_reach

    b = NetBuilder("orders")
    b.place("check", 1), b.place("stage"), b.place("order", capacity=1)
    b.transition("colliding", pre={"check": 1}, post={"stage": 1}, inhibit={"order": 1})
    b.transition("halting", pre={"stage": 1}, post={"check": 1, "order": 1})
    b.transition("forgetting", pre={"check": 1, "order": 1}, post={"check": 1})
    net = b.build()
    assert may_reach(net, Deadlock()).status == "feasible"
    proof = prove_unreachable(net, compile_net(net), Deadlock())
    assert proof.proved and len(proof.invariants) >= 1
    # without the inhibitor arc the dead marking is reachable: no proof
    b.transition("testing", pre={"check": 1}, post={"stage": 1})
    worse = b.build()
    assert reference_space(worse) is not None
    assert not prove_unreachable(worse, compile_net(worse), Deadlock()).proved


@pytest.mark.slow
@pytest.mark.parametrize("generator", [random_model, random_timed_net])
def test_random_timed_models_agree_with_their_full_space(generator: Callable[[int], Net]) -> None:
    """The verifier's proof on the untimed abstraction of timed, prioritised, guarded,
    host-connected random models: where it proves deadlock freedom the full space has no
    dead or stuck marking that is not final (most of these models have one)."""
    proved = compared = 0
    for seed in range(150):
        net = generator(seed)
        base = Options(max_states=5_000, liveness=False)
        full = verify(net, replace(base, reduction=False))
        if not full.space.complete:
            continue
        compared += 1
        ctx = prepare(net, base)
        ctx.add(proved_bounds(ctx))
        verdict = invariant_deadlock(ctx)
        if verdict is not None:
            proved += 1
            assert verdict.status == "holds"
            assert full.deadlock_free.status == "holds", seed
    assert compared > 80 and proved > 0, (compared, proved)


def test_robot3_deadlock_free_without_exploring() -> None:
    ctx = prepare(load("models/dual_arm/robot3.pnl"), Options(deadlock_only=True))
    ctx.add(proved_bounds(ctx))
    verdict = invariant_deadlock(ctx)
    assert verdict is not None and verdict.status == "holds"
    assert verdict.to_json()["invariants"]
    a = ctx.abstraction
    formula = stuck_formula(ctx.compiled, [f.predicate for f in a.model.finals])
    assert "Fireable" in repr(formula)


ORDERS = """
net Orders {
    place check = 1, stage, order capacity 1;
    transition colliding: check -> stage inhibit order;
    transition halting: stage -> check, order;
    transition forgetting: check, order -> check;
}
"""


def test_cli_proof_in_the_json(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    """With a budget of one marking the stubborn-set space cannot decide: the proof does,
    and the report on standard output stays valid JSON (the solver's C output is
    silenced)."""
    import json

    from pnl.cli import main

    path = tmp_path / "orders.pnl"
    path.write_text(ORDERS)
    argv = ["verify", str(path), "--deadlock-only", "--max-states", "1", "--format", "json"]
    assert main(argv) == 0
    j = json.loads(capfd.readouterr().out)
    assert j["deadlock_free"]["status"] == "holds"
    assert j["deadlock_free"]["invariants"] == ["stage + order <= 1"]
    assert "invariant-deadlock" in j["reduction"]["applied"]
    assert main([*argv, "--no-reduction"]) == 3  # unknown: the budget is reached


def test_query_engine_refines_the_state_equation() -> None:
    """``A G not (stage and order)``: the state equation admits the marking, one inductive
    invariant excludes it, so the query holds without exploring (a budget of one marking);
    without the refinement it stays unknown."""
    from pnl import loads
    from pnl.compiler.analysis.query import QueryOptions, check_queries
    from pnl.formula import parse_query

    net = loads(ORDERS)
    q = parse_query("AG not (stage == 1 and order == 1)", net)
    opts = QueryOptions(state_equation_after=0, max_states=1, reduction=False)
    (r,) = check_queries(net, [q], opts)
    assert r.status == "holds" and "INDUCTIVE_INVARIANTS" in r.techniques
    (plain,) = check_queries(net, [q], replace(opts, invariant_refinement=0.0))
    assert plain.status == "unknown"
