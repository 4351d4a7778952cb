"""Shared test builders: random nets and the plain reference exploration on ``pnl.firing``.

Every engine of pnl (the explorer, coverability, the state equation, the runtime, the C
back end) is tested against :mod:`pnl.firing`, the one Python definition of the firing
rule; these are the generators and the reference search the tests share.
"""

from __future__ import annotations

import random
from collections import deque

from hypothesis import strategies as st

from pnl.build import NetBuilder
from pnl.firing import capacities, fire, is_enabled
from pnl.ir import IMMEDIATE, HostCall, HostRole, Net, Timing, TimingKind

Marking = tuple[int, ...]


@st.composite
def untimed_nets(
    draw: st.DrawFn,
    capacities: bool = False,
    max_places: int = 6,
    inhibitors: bool = True,
    reads: bool = True,
    max_transitions: int = 5,
    *,
    min_places: int = 2,
    min_transitions: int = 1,
    capacity_choices: tuple[int | None, ...] = (None, None, 2, 3),
    initial_up_to_capacity: bool = False,
    sources: bool = False,
    max_post_arcs: int = 3,
    max_post_weight: int = 3,
    max_inhibit_weight: int = 4,
    max_read_weight: int = 1,
    reads_above_pre: bool = False,
) -> Net:
    """Random untimed nets with weights, inhibitor and read arcs (as asked) and capacities
    (if asked, drawn from ``capacity_choices``): ``min_places`` to ``max_places`` places,
    ``min_transitions`` to ``max_transitions`` transitions.  Initial markings are 0 to 2, or
    up to the capacity with ``initial_up_to_capacity``; every transition has an input unless
    ``sources``; ``reads_above_pre`` keeps only read arcs heavier than the input arc."""
    n_p = draw(st.integers(min_places, max_places))
    b = NetBuilder("r")
    for p in range(n_p):
        cap = draw(st.sampled_from(capacity_choices)) if capacities else None
        top = cap if initial_up_to_capacity and cap is not None else 2
        b.place(f"p{p}", draw(st.integers(0, top)), capacity=cap)
    places = st.integers(0, n_p - 1)
    for t in range(draw(st.integers(min_transitions, max_transitions))):
        pre = draw(
            st.dictionaries(places, st.integers(1, 2), min_size=int(not sources), max_size=2)
        )
        post = draw(
            st.dictionaries(places, st.integers(1, max_post_weight), max_size=max_post_arcs)
        )
        inh = {}
        if inhibitors:
            inh = draw(st.dictionaries(places, st.integers(1, max_inhibit_weight), max_size=1))
        read = {}
        if reads:
            read = draw(st.dictionaries(places, st.integers(1, max_read_weight), max_size=1))
        if reads_above_pre:
            read = {p: w for p, w in read.items() if w > pre.get(p, 0)}
        b.transition(
            f"t{t}",
            pre={f"p{p}": w for p, w in pre.items()},
            post={f"p{p}": w for p, w in post.items()},
            inhibit={f"p{p}": w for p, w in inh.items()},
            read={f"p{p}": w for p, w in read.items()},
        )
    return b.build()


def reference_space(net: Net, limit: int = 10**6) -> tuple[set[Marking], int, int] | None:
    """The complete reachability set of a bounded net by breadth-first search on
    :mod:`pnl.firing`: (markings, edges, dead markings); ``None`` past ``limit`` markings."""
    caps = capacities(net)
    m0 = net.initial_marking()
    seen = {m0}
    todo = deque([m0])
    edges = dead = 0
    while todo:
        m = todo.popleft()
        enabled = [t for t in net.transitions if is_enabled(t, m, caps)]
        edges += len(enabled)
        dead += not enabled
        for t in enabled:
            m2 = fire(t, m)
            if m2 not in seen:
                seen.add(m2)
                todo.append(m2)
                if len(seen) > limit:
                    return None
    return seen, edges, dead


def random_model(seed: int) -> Net:
    """Timed, prioritised, guarded, host-connected little models (their abstraction has
    busy places, room places and host moves)."""
    rnd = random.Random(seed)
    b = NetBuilder(f"m{seed}")
    n_p = rnd.randint(2, 4)
    names = [f"P{i}" for i in range(n_p)]
    for name in names:
        cap = rnd.choice([None, None, 1, 2])
        host = rnd.choice([HostRole.NONE] * 4 + [HostRole.INPUT, HostRole.OUTPUT])
        b.place(name, rnd.randint(0, cap if cap is not None else 2), cap, host)
    for k in range(rnd.randint(2, 4)):
        pre = {p: rnd.randint(1, 2) for p in rnd.sample(names, rnd.randint(1, 2))}
        post = {p: rnd.randint(1, 2) for p in rnd.sample(names, rnd.randint(0, 2))}
        free = [p for p in names if p not in pre]
        inhibit = {
            p: rnd.randint(1, 2) for p in rnd.sample(free, min(len(free), rnd.randint(0, 1)))
        }
        timing = rnd.choice([Timing(TimingKind.IMMEDIATE), Timing(TimingKind.FIXED, delay=1)])
        guard = HostCall("ok") if rnd.random() < 0.2 else None
        b.transition(
            f"T{k}", pre, post, inhibit, None, timing, priority=rnd.randint(0, 1), guard=guard
        )
    return b.build()


def philosophers(n: int, timed: bool = True, name: str | None = None) -> Net:
    """``n`` philosophers taking both forks at once (no deadlock), with or without time
    (hunger ``1 + exp(2)``, eating ``uniform(1, 3)``)."""
    hunger = Timing(TimingKind.EXPONENTIAL, delay=1, mean=2.0) if timed else IMMEDIATE
    release = Timing(TimingKind.UNIFORM, low=1, high=3) if timed else IMMEDIATE
    b = NetBuilder(name or f"philosophers{n}")
    for i in range(n):
        b.place(f"fork{i}", initial=1)
        b.place(f"think{i}", initial=1)
        b.place(f"hungry{i}")
        b.place(f"eat{i}")
    for i in range(n):
        left, right = f"fork{i}", f"fork{(i + 1) % n}"
        b.transition(f"hunger{i}", pre={f"think{i}": 1}, post={f"hungry{i}": 1}, timing=hunger)
        b.transition(f"take{i}", pre={f"hungry{i}": 1, left: 1, right: 1}, post={f"eat{i}": 1})
        b.transition(
            f"release{i}",
            pre={f"eat{i}": 1},
            post={f"think{i}": 1, left: 1, right: 1},
            timing=release,
        )
    return b.build()


def philosophers_left_right(n: int) -> Net:
    """``n`` philosophers taking the left fork, then the right one: one deadlock, every
    philosopher holding a left fork, at depth ``n``."""
    b = NetBuilder(f"philosophers-{n}")
    for i in range(n):
        b.place(f"fork{i}", 1)
    for i in range(n):
        b.place(f"think{i}", 1)
        b.place(f"left{i}")
        b.place(f"eat{i}")
    for i in range(n):
        lf, rf = f"fork{i}", f"fork{(i + 1) % n}"
        b.transition(f"take_left{i}", pre={f"think{i}": 1, lf: 1}, post={f"left{i}": 1})
        b.transition(f"take_right{i}", pre={f"left{i}": 1, rf: 1}, post={f"eat{i}": 1})
        b.transition(f"put_down{i}", pre={f"eat{i}": 1}, post={f"think{i}": 1, lf: 1, rf: 1})
    return b.build()
