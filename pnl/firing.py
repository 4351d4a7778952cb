"""The firing rule, defined once.

A transition ``t`` is *enabled* in marking ``m`` (ignoring its host guard and
its timing) when

* ``m[p] >= w`` for every input arc ``(p, w)`` and every read arc ``(p, w)``,
* ``m[p] <  w`` for every inhibitor arc ``(p, w)``, and
* every output place with a capacity ``c`` would stay within it:
  ``m[p] - pre(p) + post(p) + pending[p] <= c``, where ``pending`` counts the
  tokens already promised to ``p`` by transitions in progress (timed runs).

Firing is split the way the paper describes it: :func:`start` consumes the
input tokens, :func:`finish` produces the output tokens once the
transition's time has passed.  :func:`fire` is both at once (the untimed,
atomic semantics used by the verifier).

>>> from pnl.ir import Net, Place, Transition, HostRole, IMMEDIATE
>>> from pnl.span import NO_SPAN
>>> a = Place(0, "A", (), "A", 1, None, HostRole.NONE, NO_SPAN)
>>> b = Place(1, "B", (), "B", 0, None, HostRole.NONE, NO_SPAN)
>>> t = Transition(0, "T", (), "T", ((0, 1),), ((1, 2),), (), (), IMMEDIATE, 0, None, None,
...                NO_SPAN)
>>> net = Net("n", (a, b), (t,))
>>> m = net.initial_marking()
>>> is_enabled(net.transitions[0], m)
True
>>> fire(net.transitions[0], m)
(0, 2)
"""

from __future__ import annotations

from collections.abc import Sequence

from pnl.ir import Marking, Net, Transition


def is_enabled(
    t: Transition,
    m: Sequence[int],
    capacities: Sequence[int | None] | None = None,
    pending: Sequence[int] | None = None,
) -> bool:
    """Is ``t`` enabled in ``m``?  ``capacities[p]`` is ``None`` for unlimited places."""
    for p, w in t.pre:
        if m[p] < w:
            return False
    for p, w in t.read:
        if m[p] < w:
            return False
    for p, w in t.inhibit:
        if m[p] >= w:
            return False
    if capacities is not None:
        for p, w in t.post:
            cap = capacities[p]
            if cap is not None:
                consumed = 0
                for q, v in t.pre:
                    if q == p:
                        consumed = v
                        break
                extra = pending[p] if pending is not None else 0
                if m[p] - consumed + w + extra > cap:
                    return False
    return True


def start(t: Transition, m: Sequence[int]) -> Marking:
    """The marking after ``t`` has taken its input tokens."""
    out = list(m)
    for p, w in t.pre:
        out[p] -= w
    return tuple(out)


def finish(t: Transition, m: Sequence[int]) -> Marking:
    """The marking after ``t`` has delivered its output tokens."""
    out = list(m)
    for p, w in t.post:
        out[p] += w
    return tuple(out)


def fire(t: Transition, m: Sequence[int]) -> Marking:
    """Atomic firing: ``start`` then ``finish``."""
    out = list(m)
    for p, w in t.pre:
        out[p] -= w
    for p, w in t.post:
        out[p] += w
    return tuple(out)


def capacities(net: Net) -> tuple[int | None, ...]:
    """The capacity vector of ``net`` (``None`` = unlimited)."""
    return tuple(p.capacity for p in net.places)


def enabled_transitions(net: Net, m: Sequence[int]) -> list[int]:
    """Indices of all transitions enabled in ``m`` (guards and timing ignored)."""
    caps = capacities(net)
    use_caps = caps if any(c is not None for c in caps) else None
    return [t.index for t in net.transitions if is_enabled(t, m, use_caps)]


def effect(t: Transition, n_places: int) -> tuple[int, ...]:
    """The change vector ``post - pre`` of ``t``."""
    out = [0] * n_places
    for p, w in t.pre:
        out[p] -= w
    for p, w in t.post:
        out[p] += w
    return tuple(out)


def replay(net: Net, names: Sequence[str]) -> list[Marking]:
    """Fire the transitions named ``names`` from the initial marking (atomic rule).

    Returns the markings visited (initial first).  Raises ``ValueError`` naming
    the first step that is not enabled; this is how witnesses are checked.
    """
    caps = capacities(net)
    m = net.initial_marking()
    seen = [m]
    for i, name in enumerate(names):
        t = net.transition(name)
        if not is_enabled(t, m, caps):
            raise ValueError(f"step {i + 1}: {name} is not enabled in {net.marking_text(m)}")
        m = fire(t, m)
        seen.append(m)
    return seen
