"""Structural reductions (pnl.compiler.analysis.reduce) against full explorations of the original.

Random nets (weights, inhibitor and read arcs, capacities, chains that the agglomerations
fuse): every reachable marking of the reduced net, reached by a shortest path, lifts to a
firing sequence that replays on the original and ends in a marking with the same projection
onto the kept places, the same enabled kept transitions and (deadlock, bisimulation) the same
deadness; every reachable marking of the original has a reduced one with its projection (and
a dead one when it is dead).  So ``E F`` of every predicate over the kept places (random
linear ones below) and ``E F deadlock`` agree both ways.  MCC corpus: the deadlock verdict of
the reduced net is the published one, a lifted deadlock witness replays and ends dead, and the
reduction figures (places and transitions before and after, rules applied) are a golden
file.  Every model, the two-million-state tier included: reduced, the largest has 117,137
markings (Railroad-PT-010, from 2,038,166).
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from builders import Shape, nets, shortest_paths
from conftest import CORPUS
from hypothesis import HealthCheck, assume, given, note, settings
from hypothesis import strategies as st

from pnl.build import NetBuilder
from pnl.compiler.analysis.reduce import Preserve, Reduction, reduce, reduce_for_query
from pnl.compiler.analysis.statespace import Budget, compile_net, explore
from pnl.compiler.formats.pnml_read import load_pnml
from pnl.firing import capacities, enabled_transitions, is_enabled, replay
from pnl.ir import Compare, Net
from pnl.temporal import And, Atom, Deadlock, Exists, Finally, Fireable, Query

Marking = tuple[int, ...]
ROOT = Path(__file__).resolve().parent.parent


NETS = nets(
    Shape(
        capacities=(None, None, None, None, 2, 3),
        initial=(0, 0, 1, 1, 2),
        transitions=(1, 6),
        pre=(0, 2),
        pre_weights=(1, 1, 1, 2),
        post=(0, 2),
        post_weights=(1, 1, 1, 2, 3),
        inhibit_weights=(1, 2, 3),
        read_weights=(1, 1, 1, 2),
        chains=2,
        multiple=True,
    )
)
"""Random nets with chains of places and transitions, weights, inhibitor and read arcs
and capacities (inhibitor and read arcs on the chains' places too), maybe a multiple of a
transition."""


def describe(net: Net) -> str:
    """A net on a few lines, for failure reports."""
    names = net.place_names

    def arcs(a: tuple[tuple[int, int], ...]) -> str:
        return "{" + ", ".join(f"{names[p]}: {w}" for p, w in a) + "}"

    lines = [
        ", ".join(
            f"{p.name}={p.initial}" + (f"/{p.capacity}" if p.capacity else "") for p in net.places
        )
    ]
    for t in net.transitions:
        lines.append(
            f"{t.name}: {arcs(t.pre)} -> {arcs(t.post)}"
            + (f" inh {arcs(t.inhibit)}" if t.inhibit else "")
            + (f" read {arcs(t.read)}" if t.read else "")
        )
    return "\n".join(lines)


def view(net: Net, m: Marking, keep: list[str], kept: list[str]) -> tuple[object, ...]:
    """What the query reads in ``m``: the kept places, the enabled kept transitions, dead."""
    caps = capacities(net)
    return (
        tuple(m[net.place_index(p)] for p in keep),
        tuple(is_enabled(net.transition(t), m, caps) for t in kept),
        not enabled_transitions(net, m),
    )


def check(
    r: Reduction, keep: list[str], kept: list[str], orig: dict[Marking, list[str]] | None = None
) -> None:
    """The contract of ``r.preserve``, on the complete state spaces of both nets."""
    orig = orig or shortest_paths(r.original)
    red = shortest_paths(r.net, 20_000)
    assert orig is not None and red is not None
    with_dead = r.preserve != "reachability"
    reduced_views = set()
    for m, path in red.items():
        v = view(r.net, m, keep, kept)
        reduced_views.add(v)
        lifted = replay(r.original, r.lift(path))[-1]  # raises if a step is not enabled
        v0 = view(r.original, lifted, keep, kept)
        assert v0[:2] == v[:2]
        if with_dead:
            assert v0[2] == v[2], (path, r.lift(path))
    for m in orig:
        a, b, dead = view(r.original, m, keep, kept)
        if r.preserve == "bisimulation":
            assert (a, b, dead) in reduced_views
        elif r.preserve == "deadlock" and dead:
            assert (a, b, True) in reduced_views
        else:
            assert (a, b, True) in reduced_views or (a, b, False) in reduced_views


preserves = st.sampled_from(["deadlock", "reachability", "bisimulation"])


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(NETS, preserves, st.data())
def test_random_nets_keep_their_answers(net: Net, preserve: Preserve, data: st.DataObject) -> None:
    """A random kept set, then each place kept alone (a place the rules touch is thereby
    observed)."""
    orig = shortest_paths(net)
    assume(orig is not None)
    note(describe(net))
    keep = data.draw(st.lists(st.sampled_from(net.place_names), unique=True, max_size=2))
    names = [t.name for t in net.transitions]
    kept = data.draw(st.lists(st.sampled_from(names), unique=True, max_size=1))
    for k in (keep, *([p] for p in net.place_names)):
        r = reduce(net, frozenset(k), frozenset(kept), preserve)
        note(f"keep {k}, kept {kept}: {r.summary()}\n{describe(r.net)}")
        assert len(r.net.places) <= len(net.places)
        check(r, k, kept, orig)


@settings(max_examples=300, deadline=None)
@given(NETS, st.data())
def test_a_random_linear_predicate_is_reached_alike(net: Net, data: st.DataObject) -> None:
    """``E F (sum c_i * p_i >= k)`` and ``E F (deadlock and ...)`` through
    :func:`reduce_for_query`, with the lifted witness satisfying it on the original."""
    orig = shortest_paths(net)
    assume(orig is not None)
    assert orig is not None
    places = data.draw(st.lists(st.integers(0, len(net.places) - 1), unique=True, min_size=1))
    terms = tuple(sorted((p, data.draw(st.sampled_from([-1, 1, 2]))) for p in places))
    pred = Compare(
        terms, data.draw(st.sampled_from([">=", "==", "<="])), data.draw(st.integers(0, 3))
    )
    dead = data.draw(st.booleans())
    atom = Atom(pred)
    q = Query("q", Exists(Finally(And((Deadlock(), atom)) if dead else atom)), "reachability")
    r = reduce_for_query(net, q)
    assert r.preserve == ("deadlock" if dead else "reachability")
    red = shortest_paths(r.net, 20_000)
    assert red is not None
    rpred = r.translate(atom)
    assert isinstance(rpred, Atom) and isinstance(rpred.pred, Compare)

    def sat(n: Net, m: Marking, p: Compare) -> bool:
        from pnl.ir import evaluate

        return evaluate(p, m) and (not dead or not enabled_transitions(n, m))

    want = any(sat(net, m, pred) for m in orig)
    hits = [path for m, path in red.items() if sat(r.net, m, rpred.pred)]
    assert bool(hits) == want
    if hits:
        assert sat(net, replay(net, r.lift(hits[0]))[-1], pred)


def small(
    marking: dict[str, int],
    *transitions: tuple[str, dict[str, int], dict[str, int], dict[str, int]],
    capacity: dict[str, int] | None = None,
) -> Net:
    """A net from ``{place: m0}`` and ``(name, pre, post, inhibit)`` rows."""
    b = NetBuilder("s")
    for p, m in marking.items():
        b.place(p, m, capacity=(capacity or {}).get(p))
    for name, pre, post, inhibit in transitions:
        b.transition(name, pre=pre, post=post, inhibit=inhibit)
    return b.build()


# Nets on which a rule with one side condition left out gives a wrong answer.
SIDE_CONDITIONS = {
    "post-agglomeration: producers put multiples": (
        small(
            {"a": 2, "p": 0, "z": 0, "y": 0},
            ("u", {"a": 1}, {"p": 1}, {}),
            ("t", {"p": 2}, {"z": 1}, {}),
            ("h", {"a": 1}, {}, {}),
            ("x", {"z": 1}, {"y": 1}, {}),
        ),
        "reachability",
        ["y"],
    ),
    "post-agglomeration: outputs not inhibitor-tested": (
        small(
            {"a": 1, "p": 0, "x": 0, "z": 0, "y": 0},
            ("u", {"a": 1}, {"p": 1, "x": 1}, {}),
            ("t", {"p": 1}, {"z": 1}, {}),
            ("v", {"x": 1}, {"y": 1}, {"z": 1}),
        ),
        "deadlock",
        ["y"],
    ),
    "pre-agglomeration: not for deadlocks": (  # u, h: t waits forever, a dead marking
        small(
            {"a": 1, "b": 1, "p": 0, "o": 0, "z": 0},
            ("u", {"a": 1}, {"p": 1}, {}),
            ("t", {"p": 1, "o": 1}, {"z": 1}, {}),
            ("y", {"a": 1}, {"a": 1}, {}),
            ("g", {"b": 1}, {"o": 1}, {}),
            ("h", {"b": 1}, {}, {}),
        ),
        "deadlock",
        ["z"],
    ),
    "pre-agglomeration: t takes one token": (
        small(
            {"a": 1, "p": 0, "z": 0},
            ("u", {"a": 1}, {"p": 1}, {}),
            ("t", {"p": 2}, {"z": 1}, {}),
            ("h", {"a": 1}, {}, {}),
        ),
        "reachability",
        ["z"],
    ),
    "pre-agglomeration: inputs of u not kept": (
        small(
            {"a": 1, "d": 1, "o": 1, "p": 0, "z": 0},
            ("u", {"a": 1}, {"p": 1}, {}),
            ("t", {"p": 1, "o": 1}, {"z": 1}, {}),
            ("y", {"a": 1, "d": 1}, {"a": 1}, {}),
        ),
        "reachability",
        ["a", "z"],
    ),
    "constant-place: its tests pass at m0": (  # over its capacity: t never fires
        small({"p": 3, "z": 0}, ("t", {"p": 1}, {"p": 1, "z": 1}, {}), capacity={"p": 2}),
        "reachability",
        ["z"],
    ),
    "multiple-transition: plain only": (
        small(
            {"a": 2, "b": 0},
            ("t1", {"a": 1}, {"b": 1}, {"b": 1}),
            ("t2", {"a": 2}, {"b": 2}, {"b": 1}),
        ),
        "reachability",
        ["b"],
    ),
    "pre-agglomeration: inputs of u not inhibitor-tested": (
        small(
            {"a": 1, "p": 0, "o0": 1, "o": 0, "z": 0},
            ("u", {"a": 1}, {"p": 1}, {}),
            ("t", {"p": 1, "o": 1}, {"z": 1}, {}),
            ("w", {"o0": 1}, {"o": 1}, {"a": 1}),
        ),
        "reachability",
        ["z"],
    ),
    "identity-transition: not for deadlocks": (
        small({"a": 1}, ("y", {"a": 1}, {"a": 1}, {})),
        "deadlock",
        [],
    ),
}


@pytest.mark.parametrize("case", list(SIDE_CONDITIONS))
def test_side_conditions_on_their_counterexamples(case: str) -> None:
    net, preserve, keep = SIDE_CONDITIONS[case]
    check(reduce(net, frozenset(keep), preserve=preserve), keep, [])  # type: ignore[arg-type]


def test_fireable_transitions_are_kept_unchanged() -> None:
    b = NetBuilder("f")
    for p in ("a", "b", "c"):
        b.place(p, 1 if p == "a" else 0)
    b.transition("T", pre={"a": 1}, post={"b": 1})
    b.transition("U", pre={"b": 1}, post={"c": 1})
    q = Query("q", Exists(Finally(Fireable((1,)))), "reachability")
    r = reduce_for_query(b.build(), q)
    assert r.net.transition("U").pre == ((r.net.place_index("b"), 1),)
    assert (
        reduce_for_query(b.build(), Query("d", Exists(Finally(Deadlock())), "x")).net.places == ()
    )


# ---------------------------------------------------------------- the MCC corpus


def _rows() -> list[dict[str, str]]:
    with (CORPUS / "mcc" / "ANSWERS.tsv").open() as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


MCC = _rows()


def corpus_figures(row: dict[str, str]) -> tuple[str, Reduction]:
    net = load_pnml(str(CORPUS / "mcc" / row["model"] / "model.pnml"))
    r = reduce(net, preserve="deadlock")
    return f"{row['model']}: {r.summary()}", r


@pytest.mark.parametrize("row", MCC, ids=[r["model"] for r in MCC])
def test_mcc_deadlock_after_reduction(row: dict[str, str]) -> None:
    _, r = corpus_figures(row)
    deadlock = row["ReachabilityDeadlock"] == "TRUE"
    if not r.net.places:  # one marking; the explorer needs a place
        assert (not r.net.transitions) == deadlock
        steps: list[str] = []
    else:
        ss = explore(compile_net(r.net), Budget(max_states=200_000, keep_edges=False))
        assert ss.complete
        assert ss.n_states <= int(row["states"])
        assert (len(ss.dead) > 0) == deadlock
        steps = [r.net.transitions[t].name for t in ss.path(int(ss.dead[0]))] if deadlock else []
    if deadlock:
        m = replay(r.original, r.lift(steps))[-1]
        assert not enabled_transitions(r.original, m)


def test_mcc_reduction_figures(golden) -> None:  # type: ignore[no-untyped-def]
    text = "".join(corpus_figures(row)[0] + "\n" for row in MCC)
    golden(ROOT / "tests" / "golden" / "reduce" / "mcc_deadlock.txt", text)
