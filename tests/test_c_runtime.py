"""The hand-written C runtime (``runtime/c/pnl_rt.h``) on its own.

``tests/c/test_pnl_rt.c`` includes a generated net's ``.c`` (so it sees the tables and the
runtime's static functions) and checks the runtime's parts against plain reference
computations: the calendar queue and the heap against a list searched for the earliest
``(finish, seq)``, across the wrap-around of the clock; the table walk after random changes of
markings and pending tokens against a count from scratch; select and the k-th draw against a
scan of the bitmap.  Each net below gives the header a different configuration (the heap,
capacities, dense runs moved eight counts at a time, one and two summary levels, the count of
enabled transitions); the test asserts that it does.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from test_c_harness import build

from pnl.build import NetBuilder
from pnl.compiler.c.cgen import generate_c
from pnl.compiler.c.cview import build_view
from pnl.ir import Net, Timing, TimingKind

pytestmark = pytest.mark.slow  # builds and runs C under sanitizers

TEST_C = Path(__file__).parent / "c" / "test_pnl_rt.c"
SANITIZE = ("-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all")


def timed_net() -> Net:
    """Long and short delays (the heap and the calendar), capacities, inhibitor and read arcs."""
    b = NetBuilder("unit")
    for i in range(6):
        b.place(f"P{i}", initial=i % 3, capacity=5 if i % 3 == 0 else None)
    for i in range(12):
        b.transition(
            f"T{i}",
            pre={f"P{i % 6}": 1 + i % 3},
            post={f"P{(i + 1) % 6}": 1 + i % 2},
            inhibit={f"P{(i + 2) % 6}": 2 + i % 3} if i % 4 == 0 else None,
            read={f"P{(i + 3) % 6}": 1 + i % 2} if i % 3 == 1 else None,
            timing=Timing(TimingKind.EXPONENTIAL, delay=i % 2, mean=20.0)
            if i % 2
            else Timing(TimingKind.FIXED, delay=1 + i),
            priority=i % 3,
        )
    return b.build()


def dense_net(n: int = 96) -> Net:
    """One priority, no guards, several words: dense runs by chunks and ``n_enabled``."""
    b = NetBuilder("unit")
    for name in ("HUB", "A", "B", "STOP"):
        b.place(name, initial=2)
    for i in range(n):
        b.transition(
            f"T{i}",
            pre={"HUB": 1 + i % 3},
            read={"AB"[i % 2]: 1 + i % 2},
            inhibit={"STOP": 3 + i % 2},
        )
    return b.build()


def wide_net(n: int = 5000) -> Net:
    """A bitmap of 157 words: two summary levels."""
    b = NetBuilder("unit")
    for i in range(40):
        b.place(f"P{i}", initial=i % 2)
    for i in range(n):
        b.transition(f"T{i}", pre={f"P{i % 40}": 1 + i % 3}, read={f"P{(i + 7) % 40}": 1})
    return b.build()


NETS = {
    "timed": (timed_net, {"any_long": True, "any_capacity": True}),
    "dense": (dense_net, {"lanes": True, "draw_ranks": True, "summarised": False}),
    "dense-summary": (lambda: dense_net(1000), {"lanes": True, "draw_ranks": True}),
    "wide": (wide_net, {"summarised": True}),
}


@pytest.mark.parametrize("name", list(NETS))
def test_runtime_parts(name: str) -> None:
    make, expect = NETS[name]
    net = make()
    view = build_view(net, prefix="unit", max_inflight=4096)
    for attr, value in expect.items():
        assert getattr(view, attr) == value, attr
    if name == "wide":
        assert len(view.summary_levels) == 2
    if name == "dense-summary":
        assert len(view.summary_levels) == 1
    files = generate_c(net, prefix="unit", max_inflight=4096)
    files["unit_net.inc"] = files.pop("unit.c")  # included by the test, not compiled alone
    exe = build(files, TEST_C.read_text(), flags=SANITIZE)
    res = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and res.stdout == "ok\n", res.stdout + res.stderr
