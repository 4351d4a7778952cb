"""Differential tests: the generated C and the interpreter give identical traces.

Every model in ``models/``, models of the public corpus and random nets (Hypothesis) are
run by the
interpreter (:class:`pnl.runtime.simulator.Simulator`) and by the generated C
with its generated driver, for the same seed, policy, limits and host input
schedule; the JSON Lines traces must be byte-identical.
"""

from __future__ import annotations

import difflib
from pathlib import Path

import pytest
from builders import Shape, exponential, fixed, nets, ring, uniform
from conftest import CORPUS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_c_harness import ROOT, c_program, need, run_c, run_py

import pnl
from pnl.build import NetBuilder
from pnl.compiler.c.c_conds import conditions
from pnl.compiler.c.cgen import generate_c
from pnl.compiler.c.cview import build_view
from pnl.frontend import is_library
from pnl.ir import IMMEDIATE, HostCall, HostRole, Net, Timing, TimingKind

MODELS = [p for p in sorted((ROOT / "models").rglob("*.pnl")) if not is_library(p)]


def assert_same(py: list[str], c: list[str]) -> None:
    if py != c:
        diff = "\n".join(list(difflib.unified_diff(py, c, "python", "c", lineterm=""))[:40])
        raise AssertionError(f"traces differ:\n{diff}")


def _load(path: Path) -> Net:
    return pnl.load(str(path))  # every shipped model with a root net loads


@pytest.mark.parametrize("code", ["inline", "shaped", "tables"])
@pytest.mark.parametrize("path", MODELS, ids=[str(p.relative_to(ROOT)) for p in MODELS])
def test_models_match_interpreter(path: Path, code: str) -> None:
    need("gcc")
    net = _load(path)
    exe = c_program(net, firing_code=code)
    for seed in (0, 1, 7):
        for policy in ("order", "random"):
            assert_same(
                run_py(net, seed, policy, until=400, max_firings=400),
                run_c(exe, seed, policy, until=400, max_firings=400),
            )


@pytest.mark.parametrize("code", ["inline", "shaped", "tables"])
def test_host_schedule_matches(code: str) -> None:
    """Injects and takes at given times, guards and inject-in-action all agree."""
    b = NetBuilder("hosted")
    b.place("IN", host=HostRole.INPUT)
    b.place("OUT", host=HostRole.OUTPUT)
    b.place("BUSY", initial=1)
    b.place("FEED", host=HostRole.INPUT)
    b.transition(
        "WORK",
        pre={"IN": 1, "BUSY": 1},
        post={"OUT": 1, "BUSY": 1},
        timing=Timing(TimingKind.EXPONENTIAL, delay=2, mean=1.5),
        action=HostCall("note", (3,)),
    )
    b.transition("SKIP", pre={"IN": 1}, post={"OUT": 2}, guard=HostCall("even", (1,)), priority=1)
    b.transition(
        "EAT",
        pre={"FEED": 1},
        post={"BUSY": 1},
        inhibit={"BUSY": 2},
        timing=Timing(TimingKind.UNIFORM, low=1, high=4),
    )
    net = b.build()
    schedule = [
        (0, "inject", 0, 2),
        (3, "inject", 0, 1),
        (5, "take", 1, 2),
        (9, "inject", 0, 4),
        (12, "take", 1, 10),
        (20, "inject", 3, 1),
    ]
    exe = c_program(net, schedule, firing_code=code)
    for seed in range(4):
        for policy in ("order", "random"):
            assert_same(
                run_py(net, seed, policy, 100, 200, schedule), run_c(exe, seed, policy, 100, 200)
            )


@pytest.mark.parametrize("code", ["inline", "shaped", "tables"])
def test_short_and_long_delays_interleave(code: str) -> None:
    """Delays on both sides of the calendar's 32 buckets finish at the same instants.

    Short delays (1 .. 31) go to the calendar, longer ones to the heap: firings of both that
    end at one instant must complete in start order, as the interpreter's single queue does.
    """
    b = NetBuilder("mixed")
    b.place("GO", initial=6)
    delays = (1, 2, 31, 32, 33, 63, 64, 65, 96)
    for d in delays:
        b.place(f"Q{d}")
    for d in delays:
        b.transition(
            f"T{d}", pre={"GO": 1}, post={f"Q{d}": 1}, timing=Timing(TimingKind.FIXED, delay=d)
        )
        b.transition(
            f"R{d}",
            pre={f"Q{d}": 1},
            post={"GO": 1},
            timing=Timing(TimingKind.FIXED, delay=96 - d + 1),
        )
    b.transition(
        "X",
        pre={"GO": 1},
        post={"GO": 1},
        timing=Timing(TimingKind.EXPONENTIAL, delay=1, mean=25.0),
    )
    b.transition(
        "U", pre={"GO": 1}, post={"GO": 1}, timing=Timing(TimingKind.UNIFORM, low=20, high=45)
    )
    net = b.build()
    # one priority, no guards: policy random draws the k-th enabled bit (up to 20 of them)
    assert build_view(net, firing_code=code).draw_bits
    exe = c_program(net, firing_code=code)
    for seed in range(3):
        for policy in ("order", "random"):
            assert_same(run_py(net, seed, policy, 2000, 600), run_c(exe, seed, policy, 2000, 600))


@pytest.mark.parametrize("code", ["inline", "shaped", "tables"])
def test_a_place_with_many_dependents_matches(code: str) -> None:
    """A shared place with more dependents than the inline re-checks take (the table walk)."""
    from pnl.compiler.c.c_fire import MAX_INLINE_DEPENDENTS

    b = NetBuilder("shared")
    b.place("SHARED", 2, capacity=3)
    b.place("IN", host=HostRole.INPUT, capacity=5)
    n = MAX_INLINE_DEPENDENTS + 4
    for i in range(n):
        b.place(f"W{i}", 1)
    for i in range(n):
        use = [
            dict(pre={"SHARED": 1, f"W{i}": 1}, post={f"W{i}": 1, "SHARED": 1}),
            dict(pre={f"W{i}": 1}, post={f"W{i}": 1, "SHARED": 1}),
            dict(pre={f"W{i}": 1, "IN": 1}, post={f"W{i}": 1}, inhibit={"SHARED": 3}),
            dict(pre={f"W{i}": 1}, post={f"W{i}": 1}, read={"SHARED": 2}),
            dict(pre={f"W{i}": 1, "SHARED": 2}, post={f"W{i}": 1}),
        ][i % 5]
        b.transition(f"T{i}", timing=Timing(TimingKind.FIXED, delay=1 + i % 4), **use)  # type: ignore[arg-type]
    net = b.build()
    if code == "inline":  # SHARED's re-checks go through the table walk
        text = generate_c(net, firing_code=code)["shared.c"]
        # segment 0: m[SHARED] (fell when consumed), 1: m + pending (grew when promised)
        assert "pnl_rt_fell(s, 0U, 1U);" in text
        assert "pnl_rt_rose(s, 1U, 1U);" in text
    schedule = [(t, "inject", 1, 1) for t in range(0, 60, 3)]
    exe = c_program(net, schedule, firing_code=code)
    for seed in range(3):
        for policy in ("order", "random"):
            assert_same(
                run_py(net, seed, policy, 80, 400, schedule), run_c(exe, seed, policy, 80, 400)
            )


# MCC models nobody here wrote, of 36 to 1111 transitions (one to 35 bitmap words), with
# self-loops, shared places read by dozens of transitions, and many enabled at once
CORPUS_MODELS = [
    "Philosophers-PT-000010",
    "DrinkVendingMachine-PT-02",
    "Peterson-PT-2",
    "SharedMemory-PT-000010",
    "Dekker-PT-010",
    "Railroad-PT-005",
    "TokenRing-PT-010",
]


@pytest.mark.slow
@pytest.mark.parametrize("name", CORPUS_MODELS)
def test_corpus_models_match_interpreter(name: str) -> None:
    """Every firing form against the interpreter, policy random (and order), on models of
    the corpus: untimed, so every firing is in instant 0."""
    from pnl.compiler.formats.pnml_read import load_pnml

    path = CORPUS / "mcc" / name / "model.pnml"
    net = load_pnml(str(path))
    codes = ["shaped", "tables"] + (["inline"] if len(net.transitions) <= 256 else [])
    for code in codes:
        exe = c_program(net, firing_code=code)
        for seed in range(2):
            assert_same(run_py(net, seed, "random", 10, 400), run_c(exe, seed, "random", 10, 400))
        assert_same(run_py(net, 0, "order", 10, 400), run_c(exe, 0, "order", 10, 400))


@pytest.mark.parametrize(("code", "n"), [("inline", 20), ("shaped", 100), ("tables", 100)])
def test_random_draws_among_many_enabled_match(code: str, n: int) -> None:
    """One priority, no guards, several bitmap words: policy random draws the k-th enabled
    transition by rank from the count of enabled ones (draw_ranks), with many enabled at
    once, and 40 transitions in the middle that are never enabled (a word of them empty);
    80 transitions are three words, 240 eight under one level of summary."""
    b = NetBuilder("many")
    b.place("DEAD")
    for i in range(n):
        b.place(f"P{i}", 1 + i % 3)
    for i in range(n):
        b.transition(f"T{i}", pre={f"P{i}": 1}, post={f"P{(i + 1) % n}": 1})
    for i in range(40):
        b.transition(f"D{i}", pre={"DEAD": 1, f"P{i % n}": 1})
    for i in range(n):
        b.transition(
            f"J{i}", pre={f"P{i}": 2}, post={f"P{(i + 7) % n}": 2}, inhibit={f"P{(i + 3) % n}": 4}
        )
    net = b.build()
    view = build_view(net, firing_code=code)
    assert view.draw_ranks and view.bitmap_words == (3 if n == 20 else 8)
    exe = c_program(net, firing_code=code)
    for seed in range(4):
        assert_same(run_py(net, seed, "random", 3000, 300), run_c(exe, seed, "random", 3000, 300))
    assert_same(run_py(net, 0, "order", 3000, 300), run_c(exe, 0, "order", 3000, 300))


@pytest.mark.parametrize("lanes", ["memcpy", "bytes", "off"])
def test_counts_moved_eight_at_a_time_match(lanes: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """A shared place needed by 40 transitions of two conditions each (dense runs, up to
    eight counts a chunk), under policy random: the table walk moves the counts by chunks
    of eight (cview.lanes), read with memcpy (little-endian) or byte by byte (the code for
    other byte orders, here with the byte order macro undefined), or -- with the limit of
    conditions set below every transition's, as for a net with a transition of more than
    127 -- one at a time; all as the interpreter."""
    import pnl.compiler.c.cview as cview

    if lanes == "off":
        monkeypatch.setattr(cview, "LANE_MAX", 1)
    flags = ("-O1", "-U__BYTE_ORDER__") if lanes == "bytes" else ("-O0",)
    b = NetBuilder("lanes")
    b.place("S", 3)
    for i in range(40):
        b.place(f"A{i}", 1 + i % 2)
        b.place(f"B{i}")
        b.transition(f"T{i}", pre={"S": 1, f"A{i}": 1}, post={f"B{i}": 1})
        b.transition(f"U{i}", pre={f"B{i}": 1}, post={"S": 1, f"A{i}": 1})
    net = b.build()
    for code in ("shaped", "tables"):
        view = build_view(net, firing_code=code)
        assert view.lanes is (lanes != "off") and view.cross.n_runs > 0
        exe = c_program(net, firing_code=code, flags=flags)
        for seed in range(3):
            assert_same(
                run_py(net, seed, "random", 3000, 300), run_c(exe, seed, "random", 3000, 300)
            )


@pytest.mark.parametrize(
    ("code", "copies"), [(code, k) for k in (1, 4) for code in ("inline", "shaped", "tables")]
)
def test_thresholds_crossed_by_several_tokens_match(code: str, copies: int) -> None:
    """Weights above 1 on a capacity place: changes by several tokens cross (or just miss)
    thresholds of needs, inhibitors and capacities, among them a total that grows while it
    is already above a transition's room.  One copy: the inline threshold tests; four: more
    conditions on B than they take (the table walk)."""
    b = NetBuilder("thr")
    b.place("B", 1, capacity=7)
    b.place("IN", host=HostRole.INPUT, capacity=4)
    b.place("OUT", host=HostRole.OUTPUT)
    for c in range(copies):
        for i in range(6):
            b.place(f"W{c}_{i}", 1)
        fixed = [Timing(TimingKind.FIXED, delay=d) for d in (1, 2, 3, 0)]
        for i, use in enumerate(
            [
                dict(post={"B": 1}),  # the total grows by 1, by 2 below
                dict(post={"B": 2}),
                dict(post={"B": 4}),  # room 3: crossed at a total of 4
                dict(pre={"B": 2}, post={"B": 3, "OUT": 1}),  # room 6
                dict(pre={"B": 3, "IN": 1}, inhibit={"B": 6}, read={"B": 2}),
                dict(inhibit={"B": 2}, post={"OUT": 1}),
            ]
        ):
            w = f"W{c}_{i}"
            arcs = {k: dict(v) for k, v in use.items()}
            arcs.setdefault("pre", {})[w] = 1
            arcs.setdefault("post", {})[w] = 1
            b.transition(f"T{c}_{i}", timing=fixed[(i + c) % 4], **arcs)  # type: ignore[arg-type]
    net = b.build()
    from pnl.compiler.c.c_fire import MAX_INLINE_DEPENDENTS

    on_b = sum(1 for cs in conditions(net, 255) for x in cs or () if x.place == 0)
    assert (on_b > MAX_INLINE_DEPENDENTS) == (copies > 1)
    schedule = [(t, "inject", 1, 1 + t % 2) for t in range(0, 90, 4)]
    schedule += [(t, "take", 2, 2) for t in range(2, 90, 7)]
    exe = c_program(net, schedule, firing_code=code)
    for seed in range(4):
        for policy in ("order", "random"):
            assert_same(
                run_py(net, seed, policy, 100, 500, schedule), run_c(exe, seed, policy, 100, 500)
            )


@pytest.mark.slow
@pytest.mark.parametrize(
    ("code", "n"),
    [(code, n) for n in (12, 30, 70) for code in ("inline", "shaped", "tables")]
    + [("shaped", 2100), ("tables", 2100)],
)
def test_ranks_that_differ_from_indices_match(code: str, n: int) -> None:
    """Priorities reorder the enabled bitmap: select returns ranks and the firings in flight
    hold them; ties of one priority (policy random) draw among several ranks.  With 24
    transitions the bitmap is one word; with 60, two that select scans; with 140, five
    words and their summary; with 4200, 132 words under two levels of summary."""
    b = ring("ranked", n, lambda i: 2 if i % 3 == 0 else 0, priority=lambda i: (n - i) % 4)
    for i in range(n):
        b.transition(f"J{i}", pre={f"P{i}": 1}, post={f"P{(i + 5) % n}": 1}, priority=i % 2)
    net = b.build()
    view = build_view(net, firing_code=code)
    words = {12: (1, ()), 30: (2, ()), 70: (5, (1,)), 2100: (132, (5, 1))}[n]
    assert (view.bitmap_words, tuple(lv.words for lv in view.summary_levels)) == words
    exe = c_program(net, firing_code=code)
    for seed in range(3):
        for policy in ("order", "random"):
            assert_same(run_py(net, seed, policy, 3000, 300), run_c(exe, seed, policy, 3000, 300))


def test_zeno_reported_alike() -> None:
    b = NetBuilder("zeno")
    b.place("A", initial=1)
    b.transition("LOOP", pre={"A": 1}, post={"A": 1})
    net = b.build()
    py = run_py(net, max_firings=10**6)
    c = run_c(c_program(net), max_firings=10**6)
    assert py[-1].startswith('{"event":"error"') and "zeno" in py[-1]
    assert len(py) == 100_002  # begin + 100000 firings + error
    assert_same(py, c)


# ---------------------------------------------------------------- random nets


SHAPE = Shape(
    name=("rnd",),
    place_names=("s{third}.P{i}",),
    transition_names="s{parity}.T{i}",
    places=(1, 6),
    transitions=(1, 7),
    initial=(0, 1, 2, 3),
    capacities=(None, None, None, None, 1, 2, 3, 4),
    initial_up_to_capacity=True,
    hosts=(HostRole.NONE,) * 4 + (HostRole.INPUT, HostRole.OUTPUT),
    uncapped_inputs=True,
    pre=(0, 3),
    pre_weights=(1, 2, 3),
    inhibit=(0, 3),
    inhibit_weights=(1, 2, 3),
    inhibit_odds=2,
    read=(0, 3),
    read_weights=(1, 2, 3),
    read_odds=2,
    timings=(
        IMMEDIATE,
        fixed(0, 1, 2, 3, 4, 5, 31, 32, 33),
        exponential(range(4), (0.0, 0.5, 1.0, 2.5, 7.25)),
        uniform(range(4), range(4)),
    ),
    priorities=2,
    guards=(HostCall("g", (0,)), HostCall("g", (1,))),
    guard_odds=4,
    action_odds=4,
    action_by_index=True,
)
"""Nets in two subnets, host places (inputs uncapped), capacities, weights, inhibitor and
read arcs, every timing (delays across the 32-tick wheel), priorities, guards, actions."""


@st.composite
def random_nets(draw: st.DrawFn) -> tuple[Net, list[tuple[int, str, int, int]]]:
    """A net of :data:`SHAPE` and a schedule of injections into its input places and
    takings from its output places."""
    net = draw(nets(SHAPE))
    hosts = [p.host for p in net.places]
    n_p = len(hosts)
    schedule: list[tuple[int, str, int, int]] = []
    t = 0
    for _ in range(draw(st.integers(0, 4))):
        t += draw(st.integers(0, 6))
        place = draw(st.integers(0, n_p - 1))
        if hosts[place] is HostRole.INPUT:
            schedule.append((t, "inject", place, draw(st.integers(1, 3))))
        elif hosts[place] is HostRole.OUTPUT:
            schedule.append((t, "take", place, draw(st.integers(1, 3))))
    return net, schedule


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    random_nets(),
    st.integers(0, 2**64 - 1),
    st.sampled_from(["order", "random"]),
    st.sampled_from(["inline", "shaped", "tables"]),
)
def test_random_nets_match_interpreter(
    case: tuple[Net, list[tuple[int, str, int, int]]], seed: int, policy: str, code: str
) -> None:
    need("gcc")
    net, schedule = case
    exe = c_program(net, schedule, firing_code=code)
    assert_same(run_py(net, seed, policy, 60, 150, schedule), run_c(exe, seed, policy, 60, 150))
