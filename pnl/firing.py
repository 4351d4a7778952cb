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

from collections.abc import Collection, Sequence
from dataclasses import dataclass

from pnl.ir import Marking, Net, Timing, TimingKind, Transition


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


Arcs = tuple[tuple[int, int], ...]


def zero_time(timing: Timing) -> bool:
    """Does every firing with ``timing`` take no time: immediate, or a fixed delay of 0?
    (A zero-time transition without an action starts and finishes in one step.)"""
    return timing.kind is TimingKind.IMMEDIATE or (
        timing.kind is TimingKind.FIXED and timing.delay == 0
    )


@dataclass(frozen=True, slots=True)
class Rule:
    """The firing rule of one transition, derived from its arcs once for every engine.

    ``t`` is enabled in ``m`` (``pending``: the tokens promised by firings in progress, 0
    when untimed) exactly when

    * ``m[p] >= w`` for every ``(p, w)`` in ``need`` (the larger of the input and the read
      weight on ``p``),
    * ``m[p] < w`` for every ``(p, w)`` in ``inhibit``, and
    * ``m[p] + pending[p] <= limit`` for every ``(p, limit)`` in ``room``: the output places
      with a capacity ``c``, ``limit = c + pre(p) - post(p)`` (empty when uncapped).

    Firing it atomically adds ``d`` to ``m[p]`` for every ``(p, d)`` in ``change`` (``post -
    pre``, the places it changes).  ``zero_time``: see :func:`zero_time`.  Every tuple is
    sorted by place.

    >>> from pnl.build import NetBuilder
    >>> b = NetBuilder("n")
    >>> a, c = b.place("A", 2), b.place("B", capacity=3)
    >>> t = b.transition("T", pre={"A": 1, "B": 1}, post={"B": 2}, read={"A": 2})
    >>> r = rule(b.build().transitions[0], (None, 3))
    >>> r.need, r.room, r.change, r.zero_time
    (((0, 2), (1, 1)), ((1, 2),), ((0, -1), (1, 1)), True)
    >>> r.enabled((2, 1)), r.enabled((2, 3)), r.enabled((2, 2), pending=(0, 1))
    (True, False, False)
    """

    need: Arcs
    inhibit: Arcs
    room: Arcs
    change: Arcs
    zero_time: bool

    def enabled(self, m: Sequence[int], pending: Sequence[int] | None = None) -> bool:
        """Is the transition enabled in ``m`` (guards and timing ignored)?"""
        if any(m[p] < w for p, w in self.need) or any(m[p] >= w for p, w in self.inhibit):
            return False
        if pending is None:
            return all(m[p] <= lim for p, lim in self.room)
        return all(m[p] + pending[p] <= lim for p, lim in self.room)


def rule(t: Transition, capacities: Sequence[int | None] | None = None) -> Rule:
    """The :class:`Rule` of ``t``; ``capacities[p]`` is ``None`` for unlimited places, and
    ``capacities=None`` drops the capacity check (``room`` empty)."""
    pre = dict(t.pre)
    if t.read:
        need = dict(pre)
        for p, w in t.read:
            need[p] = max(need.get(p, 0), w)
        needs = tuple(sorted(need.items()))
    else:
        needs = t.pre  # arcs are sorted by place, one per place
    room: Arcs = ()
    if capacities is not None:
        room = tuple(
            (p, cap + pre.get(p, 0) - w) for p, w in t.post if (cap := capacities[p]) is not None
        )
    change = dict(t.post)
    for p, w in t.pre:
        change[p] = change.get(p, 0) - w
    return Rule(
        needs,
        t.inhibit,
        room,
        tuple(sorted((p, d) for p, d in change.items() if d)),
        zero_time(t.timing),
    )


def rules(net: Net, uncapped: Collection[int] = ()) -> tuple[Rule, ...]:
    """The :class:`Rule` of every transition of ``net``, in index order; the transitions in
    ``uncapped`` skip the capacity check (the finishing steps of an abstraction)."""
    caps = capacities(net)
    return tuple(rule(t, None if t.index in uncapped else caps) for t in net.transitions)


NOT_ENABLED = "not enabled"
UNKNOWN_STEP = "unknown step"


class UnknownStep(ValueError):
    """A replayed step that names no transition of the net (an input error, unlike a step
    that is not enabled)."""


@dataclass(frozen=True, slots=True)
class Replay:
    """What firing a sequence of named steps from the initial marking did.

    ``markings``: the markings visited, initial first, one per step that fired (only the
    first ``keep`` places of each when :func:`replay_sequence` was asked to).  ``failed``:
    the 0-based index of the first step that could not fire (``None`` when all did),
    ``reason`` why (:data:`NOT_ENABLED` or :data:`UNKNOWN_STEP`) and ``detail`` the sentence
    that says so (``step K: ...``, with the whole marking it was tried in).
    """

    steps: tuple[str, ...]
    markings: tuple[Marking, ...]
    failed: int | None = None
    reason: str | None = None
    detail: str = ""

    @property
    def ok(self) -> bool:
        """Did every step fire?"""
        return self.failed is None

    @property
    def failed_step(self) -> int | None:
        """The 1-based number of the failing step (``None`` when ok)."""
        return None if self.failed is None else self.failed + 1

    def checked(self) -> list[Marking]:
        """The markings visited; raises :class:`UnknownStep` (a ``ValueError``) or
        ``ValueError`` with :attr:`detail` when a step failed."""
        if self.reason == UNKNOWN_STEP:
            raise UnknownStep(self.detail)
        if self.failed is not None:
            raise ValueError(self.detail)
        return list(self.markings)


def replay_sequence(
    net: Net,
    names: Sequence[str],
    uncapped: frozenset[int] = frozenset(),
    keep: int | None = None,
) -> Replay:
    """Fire the transitions named ``names`` from the initial marking (atomic rule,
    capacities respected except by the transitions in ``uncapped``), stopping at the first
    step that names nothing or is not enabled.  ``keep``: record only the first ``keep``
    places of each marking (the model's places of an abstraction).

    >>> from pnl.build import NetBuilder
    >>> b = NetBuilder("n")
    >>> a, c, t = b.place("A", 1), b.place("B"), b.transition("T", pre={"A": 1}, post={"B": 1})
    >>> r = replay_sequence(b.build(), ["T", "T"])
    >>> r.ok, r.failed, r.reason, r.markings
    (False, 1, 'not enabled', ((1, 0), (0, 1)))
    >>> r.detail
    'step 2: T is not enabled in {B: 1}'
    """
    caps = capacities(net)
    index = {t.name: t.index for t in net.transitions}
    m = net.initial_marking()
    seen = [m[:keep]]
    for k, name in enumerate(names):
        if name not in index:
            why = f"step {k + 1}: no such step {name!r}"
            return Replay(tuple(names), tuple(seen), k, UNKNOWN_STEP, why)
        t = net.transitions[index[name]]
        if not is_enabled(t, m, None if t.index in uncapped else caps):
            why = f"step {k + 1}: {name} is not enabled in {net.marking_text(m)}"
            return Replay(tuple(names), tuple(seen), k, NOT_ENABLED, why)
        m = fire(t, m)
        seen.append(m[:keep])
    return Replay(tuple(names), tuple(seen))


def replay(net: Net, names: Sequence[str]) -> list[Marking]:
    """Fire the transitions named ``names`` from the initial marking (atomic rule).

    Returns the markings visited (initial first).  Raises ``ValueError`` naming the first
    step that is not enabled (:class:`UnknownStep`, a ``ValueError``, at a name that is no
    transition); this is how witnesses are checked.  :func:`replay_sequence` says the same
    without raising.
    """
    return replay_sequence(net, names).checked()
