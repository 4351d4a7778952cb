"""Shared test builders: random nets, the plain reference exploration on ``pnl.firing``,
the philosophers, rings, pm4py's view of a net, experiment files.

Every engine of pnl (the explorer, coverability, the state equation, the runtime, the C
back end) is tested against :mod:`pnl.firing`, the one Python definition of the firing
rule; these are the generators and the reference search the tests share.  There is one
random-net generator, :func:`random_net`: a :class:`Shape` says what the nets may hold
(every test file sets the knobs it needs), a :class:`Pick` makes the choices, either
Hypothesis (:func:`nets`, :func:`untimed_nets`: failing nets shrink) or a seed
(:func:`seeded_net`, :func:`random_model`, :func:`random_timed_net`: fixed samples that
tests count over).
"""

from __future__ import annotations

import csv
import random
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Protocol, TypeAlias, TypeVar

from conftest import CORPUS
from hypothesis import strategies as st

from pnl.build import NetBuilder
from pnl.firing import capacities, fire, is_enabled
from pnl.ir import IMMEDIATE, HostCall, HostRole, Net, Timing, TimingKind

Marking = tuple[int, ...]


T = TypeVar("T")


class Pick(Protocol):
    """Where a generator's choices come from: :class:`Drawn` (Hypothesis) or :class:`Seeded`."""

    def integer(self, lo: int, hi: int) -> int: ...

    def choice(self, options: Sequence[T]) -> T: ...

    def sample(self, options: Sequence[T], k: int) -> list[T]: ...


class Drawn:
    """Choices drawn by Hypothesis (so a failing net shrinks)."""

    def __init__(self, draw: st.DrawFn) -> None:
        self.draw = draw

    def integer(self, lo: int, hi: int) -> int:
        return self.draw(st.integers(lo, hi))

    def choice(self, options: Sequence[T]) -> T:
        return self.draw(st.sampled_from(options))

    def sample(self, options: Sequence[T], k: int) -> list[T]:
        left = list(options)  # one draw per element: never an invalid example
        return [left.pop(self.draw(st.integers(0, len(left) - 1))) for _ in range(k)]


class Seeded:
    """Choices from ``random.Random(seed)``: the same net for the same seed, in every run."""

    def __init__(self, seed: int) -> None:
        self.rnd = random.Random(seed)

    def integer(self, lo: int, hi: int) -> int:
        return self.rnd.randint(lo, hi)

    def choice(self, options: Sequence[T]) -> T:
        return self.rnd.choice(options)

    def sample(self, options: Sequence[T], k: int) -> list[T]:
        return self.rnd.sample(list(options), k)


TimingChoice: TypeAlias = Timing | Callable[[Pick], Timing]


def fixed(*delays: int) -> Callable[[Pick], Timing]:
    """A fixed delay among ``delays``."""
    return lambda pick: Timing(TimingKind.FIXED, delay=pick.choice(delays))


def exponential(delays: Sequence[int], means: Sequence[float]) -> Callable[[Pick], Timing]:
    """A delay among ``delays`` plus an exponential of a mean among ``means``."""
    return lambda pick: Timing(
        TimingKind.EXPONENTIAL, delay=pick.choice(delays), mean=pick.choice(means)
    )


def uniform(lows: Sequence[int], spans: Sequence[int]) -> Callable[[Pick], Timing]:
    """Uniform from a low among ``lows`` to that plus a span among ``spans``."""

    def make(pick: Pick) -> Timing:
        low = pick.choice(lows)
        return Timing(TimingKind.UNIFORM, low=low, high=low + pick.choice(spans))

    return make


@dataclass(frozen=True)
class Shape:
    """What a random net may hold (:func:`random_net`).  Pairs are inclusive ranges, tuples
    the choices drawn from (repeat one to make it likelier); ``*_odds`` = k gives one
    transition in k that feature (0: none).  The defaults are small untimed nets."""

    name: tuple[str, ...] = ("r",)
    place_names: tuple[str, ...] = ("p{i}",)  # fields: i, third (i // 3)
    transition_names: str = "t{i}"  # fields: i, parity (i % 2)
    places: tuple[int, int] = (2, 6)
    transitions: tuple[int, int] = (1, 5)
    initial: tuple[int, ...] = (0, 1, 2)
    capacities: tuple[int | None, ...] = (None,)
    above_initial: tuple[int, ...] = ()  # more capacity choices: initial + k (at least 1)
    initial_up_to_capacity: bool = False  # a capped place starts with 0 .. its capacity
    hosts: tuple[HostRole, ...] = (HostRole.NONE,)
    uncapped_inputs: bool = False
    pre: tuple[int, int] = (1, 2)
    pre_weights: tuple[int, ...] = (1, 2)
    post: tuple[int, int] = (0, 3)
    post_weights: tuple[int, ...] = (1, 2, 3)
    source_fallback: bool = False  # a transition drawn without inputs takes 1 token instead
    inhibit: tuple[int, int] = (0, 1)
    inhibit_weights: tuple[int, ...] = (1, 2, 3, 4)
    inhibit_odds: int = 1
    read: tuple[int, int] = (0, 1)
    read_weights: tuple[int, ...] = (1,)
    read_odds: int = 1
    disjoint: bool = False  # inhibitor, then read arcs on places not already arcs of t
    reads_above_pre: bool = False  # drop a read arc not heavier than t's input arc there
    conservative: bool = False  # k tokens taken and k given, k drawn from ``pre``
    timings: tuple[TimingChoice, ...] = (IMMEDIATE,)
    timed_sources: bool = False  # a transition without inputs is never immediate
    priorities: int = 0  # priorities 0 .. priorities
    guards: tuple[HostCall, ...] = ()
    guard_odds: int = 0
    action_odds: int = 0  # a ``feed`` action naming an input place
    action_by_index: bool = False  # ... by its index, not its name
    chains: int = 0  # up to that many chains a -> ca -> c -> cb -> z (and a stopper)
    multiple: bool = False  # maybe a multiple of one transition


def _odds(pick: Pick, k: int) -> bool:
    return k == 1 or (k > 1 and pick.integer(0, k - 1) == 0)


def _arcs(
    pick: Pick, among: Sequence[str], span: tuple[int, int], weights: tuple[int, ...]
) -> dict[str, int]:
    k = pick.integer(min(span[0], len(among)), min(span[1], len(among)))
    return {p: pick.choice(weights) for p in pick.sample(among, k)}


def _some(
    pick: Pick, among: Sequence[str], span: tuple[int, int], weights: tuple[int, ...]
) -> dict[str, int]:
    """``_arcs`` on a list that may be short: as many arcs as it has places, at most."""
    k = min(len(among), pick.integer(*span))
    return {p: pick.choice(weights) for p in pick.sample(among, k)}


def _tokens(pick: Pick, among: Sequence[str], k: int) -> dict[str, int]:
    out: dict[str, int] = {}
    for _ in range(k):
        p = pick.choice(among)
        out[p] = out.get(p, 0) + 1
    return out


def _place(pick: Pick, shape: Shape, b: NetBuilder, i: int) -> None:
    host = pick.choice(shape.hosts)
    caps, above = shape.capacities, shape.above_initial
    cap: int | None
    if above:  # the initial marking first, then a capacity maybe relative to it
        initial = pick.choice(shape.initial)
        j = pick.integer(0, len(caps) + len(above) - 1)
        cap = caps[j] if j < len(caps) else max(1, initial + above[j - len(caps)])
    else:
        uncapped = shape.uncapped_inputs and host is HostRole.INPUT
        cap = None if uncapped else pick.choice(caps)
        if shape.initial_up_to_capacity and cap is not None:
            initial = pick.integer(0, cap)
        else:
            initial = pick.choice(shape.initial)
    name = pick.choice(shape.place_names).format(i=i, third=i // 3)
    b.place(name, initial, cap, host)


def _transition(
    pick: Pick, shape: Shape, b: NetBuilder, i: int, names: list[str], everywhere: list[str]
) -> None:
    if shape.conservative:
        k = pick.integer(*shape.pre)
        pre, post = _tokens(pick, names, k), _tokens(pick, names, k)
    else:
        pre = _arcs(pick, names, shape.pre, shape.pre_weights)
        post = _arcs(pick, names, shape.post, shape.post_weights)
        if shape.source_fallback and not pre:
            pre = {pick.choice(names): 1}
    inhibit: dict[str, int] = {}
    read: dict[str, int] = {}
    free = [p for p in everywhere if p not in pre] if shape.disjoint else everywhere
    if shape.inhibit != (0, 0) and _odds(pick, shape.inhibit_odds):
        inhibit = _some(pick, free, shape.inhibit, shape.inhibit_weights)
    if shape.disjoint:
        free = [p for p in free if p not in inhibit]
    if shape.read != (0, 0) and _odds(pick, shape.read_odds):
        read = _some(pick, free, shape.read, shape.read_weights)
    if shape.reads_above_pre:
        read = {p: w for p, w in read.items() if w > pre.get(p, 0)}
    timing = pick.choice(shape.timings)
    if callable(timing):
        timing = timing(pick)
    if shape.timed_sources and not pre and timing.kind is TimingKind.IMMEDIATE:
        timing = Timing(TimingKind.FIXED, delay=1)  # no source firing without end
    guard = pick.choice(shape.guards) if _odds(pick, shape.guard_odds) else None
    action = None
    inputs = [p for p in b.places if p.host is HostRole.INPUT]
    if inputs and _odds(pick, shape.action_odds):
        fed = pick.choice(inputs)
        action = HostCall("feed", (fed.index if shape.action_by_index else fed.name,))
    priority = pick.integer(0, shape.priorities) if shape.priorities else 0
    name = shape.transition_names.format(i=i, parity=i % 2)
    b.transition(name, pre, post, inhibit, read, timing, priority, guard, action)


def _chains(pick: Pick, b: NetBuilder, n_c: int, names: list[str]) -> None:
    """Chains a -> ca -> c -> cb -> z over places ``c0`` ..: what the reductions remove."""
    for c in range(n_c):
        mid = f"c{c}"
        w = pick.choice((1, 1, 2))
        post_a = {mid: w}
        x, z = pick.choice(names), pick.choice(names)
        if pick.integer(0, 1):  # the producer has another output
            post_a[x] = 1
        b.transition(f"{mid}a", pre={pick.choice(names): 1}, post=post_a)
        pre_b = {mid: pick.choice((1, w, 2))}
        if pick.integer(0, 1):  # the consumer waits for another input too
            pre_b[pick.choice(names)] = 1
        b.transition(f"{mid}b", pre=pre_b, post={z: 1})
        if pick.integer(0, 1):  # something between the two that the consumer's output stops
            b.transition(f"{mid}v", pre={x: 1}, post={pick.choice(names): 1}, inhibit={z: 1})


def _multiple(pick: Pick, b: NetBuilder, n_t: int) -> None:
    """Maybe a transition that is a multiple of one of the first ``n_t``."""
    if not (n_t and pick.integer(0, 1)):
        return
    t = pick.integer(0, n_t - 1)
    k = pick.choice((1, 2, 2))
    tr = b.transitions[t]
    names = [p.name for p in b.places]

    def arcs(a: tuple[tuple[int, int], ...], k: int = 1) -> dict[str, int]:
        return {names[p]: k * v for p, v in a}

    b.transition(f"m{t}", arcs(tr.pre, k), arcs(tr.post, k), arcs(tr.inhibit), arcs(tr.read))


def random_net(pick: Pick, shape: Shape = Shape()) -> Net:
    """A random net of ``shape``, its choices made by ``pick`` (see :func:`nets`,
    :func:`seeded_net`)."""
    b = NetBuilder(pick.choice(shape.name))
    n_p = pick.integer(*shape.places)
    for i in range(n_p):
        _place(pick, shape, b, i)
    n_c = pick.integer(0, shape.chains) if shape.chains else 0
    for c in range(n_c):
        b.place(f"c{c}", pick.choice((0, 0, 0, 1, 2)))
    everywhere = [p.name for p in b.places]
    names = everywhere[:n_p]
    n_t = pick.integer(*shape.transitions)
    for i in range(n_t):
        _transition(pick, shape, b, i, names, everywhere)
    _chains(pick, b, n_c, names)
    if shape.multiple:
        _multiple(pick, b, n_t)
    return b.build()


@st.composite
def nets(draw: st.DrawFn, shape: Shape = Shape()) -> Net:
    """Hypothesis: random nets of ``shape``."""
    return random_net(Drawn(draw), shape)


def seeded_net(seed: int, shape: Shape = Shape(), name: str | None = None) -> Net:
    """The random net of ``shape`` for ``seed`` (for tests that count over a fixed sample)."""
    net = random_net(Seeded(seed), shape)
    return replace(net, name=name) if name is not None else net


def untimed(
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
    **more: Any,
) -> Shape:
    """Untimed nets with weights, inhibitor and read arcs (as asked) and capacities (if
    asked, drawn from ``capacity_choices``): ``min_places`` to ``max_places`` places,
    ``min_transitions`` to ``max_transitions`` transitions.  Initial markings are 0 to 2, or
    up to the capacity with ``initial_up_to_capacity``; every transition has an input unless
    ``sources``; ``reads_above_pre`` keeps only read arcs heavier than the input arc;
    ``more`` sets other :class:`Shape` fields."""
    shape = Shape(
        places=(min_places, max_places),
        transitions=(min_transitions, max_transitions),
        capacities=capacity_choices if capacities else (None,),
        initial_up_to_capacity=initial_up_to_capacity,
        pre=(int(not sources), 2),
        post=(0, max_post_arcs),
        post_weights=tuple(range(1, max_post_weight + 1)),
        inhibit=(0, int(inhibitors)),
        inhibit_weights=tuple(range(1, max_inhibit_weight + 1)),
        read=(0, int(reads)),
        read_weights=tuple(range(1, max_read_weight + 1)),
        reads_above_pre=reads_above_pre,
    )
    return replace(shape, **more)


def untimed_nets(*args: Any, **knobs: Any) -> st.SearchStrategy[Net]:
    """Hypothesis: the nets of :func:`untimed` ``(*args, **knobs)``."""
    return nets(untimed(*args, **knobs))


def _search(
    net: Net, limit: int
) -> tuple[dict[Marking, tuple[Marking, str] | None], int, int] | None:
    """Breadth-first search on :mod:`pnl.firing`: each marking's parent and the transition
    that first reached it (in search order), edges, dead markings; ``None`` past ``limit``."""
    caps = capacities(net)
    m0 = net.initial_marking()
    parent: dict[Marking, tuple[Marking, str] | None] = {m0: None}
    todo = deque([m0])
    edges = dead = 0
    while todo:
        m = todo.popleft()
        enabled = [t for t in net.transitions if is_enabled(t, m, caps)]
        edges += len(enabled)
        dead += not enabled
        for t in enabled:
            m2 = fire(t, m)
            if m2 not in parent:
                parent[m2] = (m, t.name)
                todo.append(m2)
                if len(parent) > limit:
                    return None
    return parent, edges, dead


def reference_space(net: Net, limit: int = 10**6) -> tuple[set[Marking], int, int] | None:
    """The complete reachability set of a bounded net by breadth-first search on
    :mod:`pnl.firing`: (markings, edges, dead markings); ``None`` past ``limit`` markings."""
    found = _search(net, limit)
    return None if found is None else (set(found[0]), found[1], found[2])


def shortest_paths(net: Net, limit: int = 2000) -> dict[Marking, list[str]] | None:
    """Every reachable marking with a shortest firing sequence to it (the first one in
    transition order); ``None`` past ``limit`` markings."""
    found = _search(net, limit)
    if found is None:
        return None
    paths: dict[Marking, list[str]] = {}
    for m, via in found[0].items():  # parents come first
        paths[m] = [] if via is None else [*paths[via[0]], via[1]]
    return paths


MODEL = Shape(
    place_names=("P{i}",),
    transition_names="T{i}",
    places=(2, 4),
    transitions=(2, 4),
    capacities=(None, None, 1, 2),
    initial_up_to_capacity=True,
    hosts=(HostRole.NONE,) * 4 + (HostRole.INPUT, HostRole.OUTPUT),
    post=(0, 2),
    post_weights=(1, 2),
    inhibit_weights=(1, 2),
    read=(0, 0),
    disjoint=True,
    timings=(IMMEDIATE, fixed(1)),
    priorities=1,
    guards=(HostCall("ok"),),
    guard_odds=5,
)
"""Timed, prioritised, guarded, host-connected little models (their abstraction has busy
places, room places and host moves)."""

TIMED = replace(
    MODEL,
    capacities=(None, None, 1, 2, 3),
    hosts=(HostRole.NONE,),
    pre=(0, 2),
    post=(1, 2),
    inhibit_weights=(1, 2, 3),
    read=(0, 1),
    read_weights=(1, 2),
    timings=(IMMEDIATE, fixed(1, 2, 3), exponential((0, 1, 2), (1.5,))),
    timed_sources=True,
    guard_odds=0,
)
"""Timed and prioritised nets with inhibitor and read arcs and sources (never immediate),
no host: the interpreter's runs stay inside their abstraction."""


def random_model(seed: int) -> Net:
    """The :data:`MODEL` net for ``seed``."""
    return seeded_net(seed, MODEL, f"m{seed}")


def random_timed_net(seed: int) -> Net:
    """The :data:`TIMED` net for ``seed``."""
    return seeded_net(seed, TIMED, f"r{seed}")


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


def ring(
    name: str,
    n: int,
    initial: Callable[[int], int],
    priority: Callable[[int], int] = lambda i: 0,
    guard: Callable[[int], HostCall | None] = lambda i: None,
) -> NetBuilder:
    """A ring of ``n`` places ``P{i}`` (``initial(i)`` tokens) and transitions ``T{i}``
    (fixed delay ``1 + i % 3``, ``priority(i)``, ``guard(i)``) from each place to the next,
    left open for more transitions."""
    b = NetBuilder(name)
    for i in range(n):
        b.place(f"P{i}", initial(i))
    for i in range(n):
        b.transition(
            f"T{i}",
            pre={f"P{i}": 1},
            post={f"P{(i + 1) % n}": 1},
            timing=Timing(TimingKind.FIXED, delay=1 + i % 3),
            priority=priority(i),
            guard=guard(i),
        )
    return b


def pm4py_net(net: Net) -> tuple[Any, Any]:
    """``net``'s places, transitions and weighted arcs as a pm4py ``(PetriNet, Marking)``
    (inhibitor and read arcs, capacities and timing left out)."""
    from pm4py.objects.petri_net.obj import Marking as PmMarking
    from pm4py.objects.petri_net.obj import PetriNet
    from pm4py.objects.petri_net.utils import petri_utils

    pn = PetriNet(net.name)
    places = [PetriNet.Place(p.name) for p in net.places]
    for p in places:
        pn.places.add(p)
    for t in net.transitions:
        tr = PetriNet.Transition(t.name, t.name)
        pn.transitions.add(tr)
        for p, w in t.pre:
            petri_utils.add_arc_from_to(places[p], tr, pn, weight=w)
        for p, w in t.post:
            petri_utils.add_arc_from_to(tr, places[p], pn, weight=w)
    return pn, PmMarking({places[p.index]: p.initial for p in net.places if p.initial})


def small_mcc_models(max_states: int) -> list[str]:
    """The corpus's MCC models with fewer than ``max_states`` reachable markings (by its
    answers table; none without the table)."""
    table = CORPUS / "mcc" / "ANSWERS.tsv"
    if not table.is_file():
        return []
    with table.open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    return sorted(
        r["model"] for r in rows if r["states"].isdigit() and int(r["states"]) < max_states
    )


DUAL_ARM = Path(__file__).resolve().parent.parent / "models" / "dual_arm"


def three_robots(safety_distances: str) -> str:
    """The experiment-file tables of the three dual-arm robots (models under ``{models}``),
    the third with ``safety_distance = <safety_distances>``, measured against the first."""
    return f"""
[[robots]]
name = "one-arm"
model = "{{models}}/robot1.pnl"

[[robots]]
name = "in-turns"
model = "{{models}}/robot2.pnl"

[[robots]]
name = "collision-avoidance"
model = "{{models}}/robot3.pnl"
safety_distance = {safety_distances}

[measure]
baselines = ["one-arm"]
"""


def write_experiment(
    tmp_path: Path, text: str, models: Path = DUAL_ARM, name: str = "exp.toml"
) -> Path:
    """``text`` with ``{models}`` filled in, written to ``tmp_path / name``."""
    f = tmp_path / name
    f.write_text(text.replace("{models}", str(models)))
    return f
