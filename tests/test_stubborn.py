"""Stubborn sets (:mod:`pnl.compiler.analysis.stubborn`) keep every deadlock.

The reduced exploration must find exactly the dead markings of the full one (the
deadlock-preservation theorem), with ``keys="sure"`` the stuck markings too, and witnesses
that replay on the net: on random nets with weights, inhibitor and read arcs and capacities,
on hand-made nets where each kind of dependency matters, on the corpus (the published
deadlock answers, MCC and TAPAAL), on random timed and host-connected models through
``verify`` (the verdict mapping with final markings and host waits), and on the robot
models.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from builders import random_model, untimed_nets
from conftest import CORPUS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pnl import load
from pnl.build import NetBuilder
from pnl.cli import main
from pnl.compiler.analysis.query import QueryOptions, check_queries
from pnl.compiler.analysis.statespace import Budget, StateSpace, compile_net, explore
from pnl.compiler.analysis.stubborn import Stubborn, explore_reduced
from pnl.compiler.analysis.verify import Options, replay, verify
from pnl.compiler.formats.pnml_read import load_pnml
from pnl.formula import parse_query
from pnl.ir import Net

ROOT = Path(__file__).resolve().parent.parent
Marking = tuple[int, ...]


def markings(ss: StateSpace, idx: np.ndarray) -> set[Marking]:
    if not idx.size:
        return set()
    return {tuple(int(v) for v in row) for row in ss.rows(idx)}


def nets() -> st.SearchStrategy[Net]:
    """Random nets: weights, inhibitor arcs, read arcs above the consumption, capacities,
    sometimes a transition without inputs."""
    return untimed_nets(
        capacities=True,
        max_places=5,
        max_transitions=6,
        capacity_choices=(None, None, None, 1, 2, 3),
        initial_up_to_capacity=True,
        sources=True,
        max_post_arcs=2,
        max_inhibit_weight=3,
        max_read_weight=3,
        reads_above_pre=True,
    )


def check_preserved(net: Net, sure: list[bool] | None = None) -> tuple[int, int] | None:
    """Full and reduced spaces of ``net`` (None when the full one is too big); asserts
    that the reduced one has the same dead (and stuck) markings and replayable witnesses."""
    cn = compile_net(net, sure=sure)
    full = explore(cn, Budget(max_states=3000, keep_edges=False))
    if not full.complete:
        return None
    keys = "sure" if sure is not None else "any"
    red = explore_reduced(cn, Budget(max_states=3000), keys=keys)
    assert red.complete and red.n_states <= full.n_states
    assert markings(red, red.dead) == markings(full, full.dead)
    if sure is not None:
        assert markings(red, red.stuck) == markings(full, full.stuck)
    sb = Stubborn(cn)
    rows = full.markings
    en = sb.enabled(rows)
    for t in range(cn.n_transitions):
        ref = [cn.enabled(t, m) for m in rows.tolist()]
        assert en[:, t].tolist() == ref
    for i in red.dead.tolist():  # every witness is a run of the net to that marking
        seen = replay(net, [cn.labels[t] for t in red.path(i)])
        assert seen[-1] == red.marking(i)
    first = explore_reduced(cn, Budget(max_states=3000), stop_at_deadlock=True)
    assert (first.hit is not None) == bool(full.dead.size)
    if first.hit is not None:
        m = replay(net, [cn.labels[t] for t in first.path(first.hit)])[-1]
        assert not any(cn.enabled(t, m) for t in range(cn.n_transitions))
    return full.n_states, red.n_states


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(nets())
def test_reduced_space_has_every_dead_marking(net: Net) -> None:
    check_preserved(net)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(nets(), st.lists(st.booleans(), min_size=6, max_size=6))
def test_sure_keys_keep_every_stuck_marking(net: Net, sure: list[bool]) -> None:
    check_preserved(net, sure[: len(net.transitions)])


def _two_deadlocks_by_inhibitor() -> Net:
    """``t1`` and ``t2`` share no input place; only ``t2``'s inhibitor arc on ``q``, which
    ``t1`` fills, makes them dependent: firing ``t1`` first leads to a second deadlock."""
    b = NetBuilder("inh")
    b.place("p", 1)
    b.place("r", 1)
    b.place("q")
    b.place("s")
    b.transition("t1", pre={"r": 1}, post={"q": 1})
    b.transition("t2", pre={"p": 1}, post={"s": 1}, inhibit={"q": 1})
    return b.build()


def _read_arc_conflict() -> Net:
    """``t`` consumes ``p``, which ``u`` only reads: ``u`` cannot disable ``t``, but ``t``
    disables ``u``, so both must be explored."""
    b = NetBuilder("read")
    b.place("p", 1)
    b.place("r", 2)
    b.place("q")
    b.transition("t", pre={"p": 1})
    b.transition("u", pre={"r": 1}, post={"q": 1}, read={"p": 1})
    return b.build()


def _capacity_conflict() -> Net:
    """``a`` and ``b`` both feed ``c`` (capacity 1): each disables the other."""
    b = NetBuilder("cap")
    b.place("x", 1)
    b.place("y", 1)
    b.place("c", 0, capacity=1)
    b.place("ya")
    b.place("yb")
    b.transition("a", pre={"x": 1}, post={"c": 1, "ya": 1})
    b.transition("b", pre={"y": 1}, post={"c": 1, "yb": 1})
    return b.build()


@pytest.mark.parametrize(
    "make, dead",
    [(_two_deadlocks_by_inhibitor, 2), (_read_arc_conflict, 3), (_capacity_conflict, 2)],
)
def test_each_kind_of_dependency_is_honoured(make, dead: int) -> None:  # type: ignore[no-untyped-def]
    net = make()
    check_preserved(net)
    cn = compile_net(net)
    assert explore_reduced(cn).dead.size == dead


def test_independent_transitions_are_fired_in_one_order() -> None:
    b = NetBuilder("n")
    for i in range(8):
        b.place(f"a{i}", 1)
        b.place(f"b{i}")
        b.transition(f"t{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
    cn = compile_net(b.build())
    full, red = explore(cn), explore_reduced(cn)
    assert (full.n_states, red.n_states) == (256, 9)
    assert markings(full, full.dead) == markings(red, red.dead)


# ---------------------------------------------------------------- the verdict through verify


@pytest.mark.parametrize("untimed", [False, True])
def test_verify_gives_the_same_deadlock_verdict_on_the_reduced_space(untimed: bool) -> None:
    compared = 0
    for seed in range(50):
        net = random_model(seed)
        full = verify(
            net, Options(max_states=5_000, liveness=False, untimed=untimed, reduction=False)
        )
        if not full.space.complete:
            continue
        red = verify(net, Options(max_states=5_000, deadlock_only=True, untimed=untimed))
        assert red.applied == ("stubborn-deadlock",) and red.states is None
        f, r = full.deadlock_free, red.deadlock_free
        assert r.status == f.status, (seed, f, r)
        assert (r.witness is None) == (f.witness is None), seed
        if r.witness is not None:
            replay(net, r.witness, untimed=untimed)
        if red.reduced is not None and red.reduced.complete:  # the same dead markings
            for key in ("dead_markings", "final_dead_markings"):
                assert r.extra[key] == f.extra[key], seed
        compared += 1
    assert compared > 30


@pytest.mark.parametrize(
    "name", ["robot1.pnl", "robot2.pnl", "robot2_zones.pnl", "naive/robot3_no_parking.pnl"]
)
def test_robot_models_keep_their_deadlock_verdict(name: str) -> None:
    net = load(str(ROOT / "models" / "dual_arm" / name))
    if name.startswith("naive"):  # 873,510 markings: the full figures of that space
        full_status, full_extra = "holds", {"dead_markings": 8, "final_dead_markings": 8}
    else:
        full = verify(net, Options(liveness=False))
        assert full.space.complete
        full_status, full_extra = full.deadlock_free.status, full.deadlock_free.extra
    red = verify(net, Options(deadlock_only=True))
    assert red.reduced is not None and red.reduced.complete
    assert red.deadlock_free.status == full_status
    assert red.deadlock_free.extra == full_extra


def test_robot3_deadlock_freedom_on_a_few_percent_of_the_markings() -> None:
    """The full space has 2,818,008 markings, 8 of them dead and final (``pnlc verify
    models/dual_arm/robot3.pnl --no-liveness``)."""
    net = load(str(ROOT / "models" / "dual_arm" / "robot3.pnl"))
    r = verify(net, Options(deadlock_only=True))
    assert r.deadlock_free.status == "holds"
    assert r.deadlock_free.extra == {"dead_markings": 8, "final_dead_markings": 8}
    assert r.reduced is not None and r.reduced.n_states <= 0.05 * 2_818_008
    assert r.exit_code() == 0


def test_a_small_budget_falls_back_on_the_reduced_space() -> None:
    net = load(str(ROOT / "models" / "dual_arm" / "robot2.pnl"))
    r = verify(net, Options(max_states=2000, liveness=False))
    assert r.states is None and r.applied == ("stubborn-deadlock",)
    assert r.deadlock_free.status == "holds"
    plain = verify(net, Options(max_states=2000, liveness=False, reduction=False))
    assert plain.deadlock_free.status == "unknown" and plain.reduced is None


# ---------------------------------------------------------------- corpus

LARGE = {"Kanban-PT-00005", "Railroad-PT-010", "SharedMemory-PT-000010"}
SLOW = {"TokenRing-PT-010", "Anderson-PT-04", "Philosophers-PT-000010", "SwimmingPool-PT-01"}


def _rows(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with path.open() as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


MCC = [r for r in _rows(CORPUS / "mcc" / "ANSWERS.tsv") if r["model"] not in LARGE | SLOW]
TAPAAL = [r for r in _rows(CORPUS / "tapaal" / "ANSWERS.tsv") if r["states"].isdigit()]


@pytest.mark.parametrize("row", MCC, ids=[r["model"] for r in MCC])
def test_mcc_deadlock_answers_on_the_reduced_space(row: dict[str, str]) -> None:
    net = load_pnml(str(CORPUS / "mcc" / row["model"] / "model.pnml"))
    q = parse_query("EF deadlock", net)
    (res,) = check_queries(net, [q])
    assert "STUBBORN_SETS" in res.techniques
    assert res.status == ("holds" if row["ReachabilityDeadlock"] == "TRUE" else "violated")
    cn = compile_net(net)
    if res.witness is not None:
        m = replay(net, res.witness)[-1]
        assert not any(cn.enabled(t, m) for t in range(cn.n_transitions))
    red = explore_reduced(cn)
    assert red.complete and red.dead.size == int(row["n_deadlock_markings(ours)"])


@pytest.mark.parametrize("row", TAPAAL, ids=[r["net"] for r in TAPAAL])
def test_tapaal_dead_markings_on_the_reduced_space(row: dict[str, str]) -> None:
    folder = CORPUS / "tapaal" / row["folder"] / row["net"]
    net = load_pnml(str(folder / "model.pnml"))
    red = explore_reduced(compile_net(net), Budget(max_states=200_000))
    assert red.complete and red.dead.size == int(row["deadlock_markings"])
    assert red.n_states <= int(row["states"])


# ---------------------------------------------------------------- command line


def test_cli_deadlock_only_and_no_reduction(capsys) -> None:  # type: ignore[no-untyped-def]
    model = str(ROOT / "models" / "dual_arm" / "robot2.pnl")
    assert main(["verify", model, "--deadlock-only", "--format", "json", "--no-progress"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["states"] is None and doc["deadlock_free"]["status"] == "holds"
    assert doc["reduction"]["applied"] == ["stubborn-deadlock"]
    assert 0 < doc["reduction"]["stored"] < 9988
    argv = ["verify", model, "--deadlock-only", "--no-reduction", "--format", "json"]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["states"] == 9988 and doc["reduction"] == {
        "applied": [],
        "stored": None,
        "complete": None,
        "seconds": None,
    }


def test_cli_deadlock_only_is_not_for_queries(capsys) -> None:  # type: ignore[no-untyped-def]
    model = str(ROOT / "models" / "mutex_inhibitor.pnl")
    assert main(["verify", model, "--deadlock-only", "--query", "EF deadlock"]) == 2
    assert "--deadlock-only" in capsys.readouterr().err


def test_cli_deadlock_query_with_witness(capsys, tmp_path) -> None:  # type: ignore[no-untyped-def]
    model = str(CORPUS / "mcc" / "Philosophers-PT-000005" / "model.pnml")
    if not Path(model).is_file():
        pytest.skip("corpus not present")
    assert main(["verify", model, "--query", "EF deadlock", "--format", "json"]) == 0
    (res,) = json.loads(capsys.readouterr().out)["queries"]
    assert res["status"] == "holds" and "STUBBORN_SETS" in res["techniques"]
    steps = tmp_path / "w.txt"
    steps.write_text(",".join(res["witness"]))
    assert main(["verify", model, "--replay", str(steps)]) == 0
    capsys.readouterr()
    argv = ["verify", model, "--query", "AG not deadlock", "--no-reduction", "--format", "json"]
    assert main(argv) == 1
    (res,) = json.loads(capsys.readouterr().out)["queries"]
    assert res["status"] == "violated" and "STUBBORN_SETS" not in res["techniques"]


def test_full_expansion_when_the_reduction_does_not_pay() -> None:
    """A net whose stubborn sets are always everything enabled (one shared resource):
    after the probe the reducer stops computing them, the space is still right."""
    b = NetBuilder("ring")
    b.place("lock", 1)
    for i in range(12):
        b.place(f"idle{i}", 1)
        b.place(f"busy{i}")
        b.transition(f"enter{i}", pre={f"idle{i}": 1, "lock": 1}, post={f"busy{i}": 1})
        b.transition(f"leave{i}", pre={f"busy{i}": 1}, post={f"idle{i}": 1, "lock": 1})
    cn = compile_net(b.build())
    full, red = explore(cn), explore_reduced(cn)
    assert red.n_states == full.n_states and red.complete and red.dead.size == 0
    assert QueryOptions().reduction


def test_nets_without_transitions_or_places() -> None:
    b = NetBuilder("e")
    b.place("A", 1)
    r = verify(b.build(), Options(deadlock_only=True))
    assert r.deadlock_free.status == "violated" and r.deadlock_free.witness == []
    b = NetBuilder("f")
    b.transition("T")
    r = verify(b.build(), Options(deadlock_only=True))
    assert r.deadlock_free.status == "holds" and r.reduced is not None
    assert r.reduced.n_states == 1
