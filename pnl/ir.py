"""The flat Net IR: the waist of the hourglass.

Everything after the front end (verifier, interpreter, C generator, DOT,
PNML) consumes a :class:`Net` and nothing of the language.  A ``Net`` is flat:
subnets are elaborated away, every place and transition has a dense index, a
qualified name (``arm1.motion.X_MOTION``), the instance path it came from and
an ``origin`` span pointing at its ``.pnl`` declaration.

Arcs are tuples of ``(place_index, weight)`` sorted by place index, one entry
per place (the front end merges repeated arcs by adding weights), weights >= 1.

* ``pre``     tokens consumed when the transition starts
* ``post``    tokens produced when its time has passed
* ``inhibit`` the transition is disabled while ``m[p] >= weight``
* ``read``    the transition needs ``m[p] >= weight`` but consumes nothing

Time is measured in integer ticks.  The firing rule lives in
:mod:`pnl.firing`; marking predicates (properties, final markings) are
:mod:`pnl.ir` expression trees evaluated by :func:`evaluate`.

>>> from pnl.span import NO_SPAN
>>> p = Place(0, "A", (), "A", 1, None, HostRole.NONE, NO_SPAN)
>>> t = Transition(0, "T", (), "T", ((0, 1),), ((0, 1),), (), (), IMMEDIATE, 0, None, None,
...                NO_SPAN)
>>> net = Net("loop", (p,), (t,))
>>> net.initial_marking()
(1,)
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from pnl.span import NO_SPAN, Span

if TYPE_CHECKING:
    from pnl.temporal import Formula

Arcs = tuple[tuple[int, int], ...]
Marking = tuple[int, ...]


class HostRole(enum.Enum):
    """How a place is connected to the outside (the paper's hollow arrows)."""

    NONE = "none"
    INPUT = "in"  # the host puts tokens here
    OUTPUT = "out"  # the host reads / drains tokens here


class TimingKind(enum.Enum):
    IMMEDIATE = "immediate"
    FIXED = "fixed"  # exactly `delay` ticks
    EXPONENTIAL = "exponential"  # delay + floor(Exp(mean)) ticks (the paper's noise)
    UNIFORM = "uniform"  # an integer drawn uniformly from [low, high]


@dataclass(frozen=True, slots=True)
class Timing:
    """The duration of a transition, in integer ticks.

    ``FIXED``: ``delay``.  ``EXPONENTIAL``: ``delay`` plus a variation drawn
    from a negative exponential distribution with mean ``mean`` ticks, rounded
    down to whole ticks.  ``UNIFORM``: uniform on the integers ``low..high``.
    """

    kind: TimingKind
    delay: int = 0
    mean: float = 0.0
    low: int = 0
    high: int = 0

    @property
    def is_immediate(self) -> bool:
        return self.kind is TimingKind.IMMEDIATE

    def min_duration(self) -> int:
        if self.kind is TimingKind.UNIFORM:
            return self.low
        return self.delay

    def __str__(self) -> str:
        if self.kind is TimingKind.IMMEDIATE:
            return "immediate"
        if self.kind is TimingKind.FIXED:
            return f"delay {self.delay}"
        if self.kind is TimingKind.EXPONENTIAL:
            return f"delay {self.delay} + exp({self.mean!r})"
        return f"delay uniform({self.low}, {self.high})"


IMMEDIATE = Timing(TimingKind.IMMEDIATE)


@dataclass(frozen=True, slots=True)
class HostCall:
    """A named host action or guard with constant arguments, e.g. ``at_target_x(1)``."""

    name: str
    args: tuple[int | str, ...] = ()

    def __str__(self) -> str:
        if not self.args:
            return self.name
        args = ", ".join(repr(a) if isinstance(a, str) else str(a) for a in self.args)
        return f"{self.name}({args})"


@dataclass(frozen=True, slots=True)
class Place:
    index: int
    name: str  # qualified: "arm1.motion.X_MOTION"
    path: tuple[str, ...]  # instance path: ("arm1", "motion")
    local: str  # "X_MOTION"
    initial: int
    capacity: int | None
    host: HostRole
    origin: Span


@dataclass(frozen=True, slots=True)
class Transition:
    index: int
    name: str
    path: tuple[str, ...]
    local: str
    pre: Arcs
    post: Arcs
    inhibit: Arcs
    read: Arcs
    timing: Timing
    priority: int  # higher wins a conflict; ties go to the lower index (declared order)
    guard: HostCall | None  # host predicate; the transition is enabled only if it answers true
    action: HostCall | None  # host action, called when the transition starts
    origin: Span


# ---------------------------------------------------------------- predicates


@dataclass(frozen=True, slots=True)
class Compare:
    """``sum(coef * m[place]) op const`` with op one of == != < <= > >=."""

    terms: tuple[tuple[int, int], ...]  # (place_index, coefficient), sorted, coef != 0
    op: str
    const: int


@dataclass(frozen=True, slots=True)
class BoolConst:
    value: bool


@dataclass(frozen=True, slots=True)
class And:
    items: tuple[Predicate, ...]


@dataclass(frozen=True, slots=True)
class Or:
    items: tuple[Predicate, ...]


@dataclass(frozen=True, slots=True)
class Not:
    item: Predicate


Predicate = Compare | BoolConst | And | Or | Not

_OPS = {
    "==": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
}


def evaluate(pred: Predicate, marking: Sequence[int]) -> bool:
    """Truth of a marking predicate in ``marking``.

    >>> evaluate(Compare(((0, 1), (1, 1)), "<=", 1), (1, 0))
    True
    """
    if isinstance(pred, Compare):
        total = 0
        for p, c in pred.terms:
            total += c * marking[p]
        return bool(_OPS[pred.op](total, pred.const))
    if isinstance(pred, BoolConst):
        return pred.value
    if isinstance(pred, And):
        return all(evaluate(i, marking) for i in pred.items)
    if isinstance(pred, Or):
        return any(evaluate(i, marking) for i in pred.items)
    return not evaluate(pred.item, marking)


def predicate_text(pred: Predicate, place_names: Sequence[str]) -> str:
    """A stable, readable rendering of a predicate using qualified place names."""
    if isinstance(pred, Compare):
        parts: list[str] = []
        for p, c in pred.terms:
            name = place_names[p]
            term = name if abs(c) == 1 else f"{abs(c)}*{name}"
            if not parts:
                parts.append(term if c > 0 else f"-{term}")
            else:
                parts.append(f"+ {term}" if c > 0 else f"- {term}")
        lhs = " ".join(parts) if parts else "0"
        return f"{lhs} {pred.op} {pred.const}"
    if isinstance(pred, BoolConst):
        return "true" if pred.value else "false"
    if isinstance(pred, And):
        return "(" + " and ".join(predicate_text(i, place_names) for i in pred.items) + ")"
    if isinstance(pred, Or):
        return "(" + " or ".join(predicate_text(i, place_names) for i in pred.items) + ")"
    return "not " + predicate_text(pred.item, place_names)


class PropertyKind(enum.Enum):
    DEADLOCK_FREE = "deadlock_free"  # no reachable dead marking except declared finals
    BOUND = "bound"  # `predicate` is `sum <= k`, checked in every reachable marking
    INVARIANT = "invariant"  # `predicate` holds in every reachable marking
    REACHABLE = "reachable"  # `predicate` holds in some reachable marking
    CTL = "ctl"  # `formula` is a CTL formula (pnl.temporal.is_ctl), `predicate` None
    LTL = "ltl"  # `formula` is an LTL formula ``A φ`` (pnl.temporal.is_ltl), `predicate` None


@dataclass(frozen=True, slots=True)
class Property:
    """A property declared in the model.

    ``formula`` is the question as a temporal formula (:mod:`pnl.temporal`); the front end
    fills it in for every kind: ``invariant P`` is ``A G P``, ``reachable P`` is ``E F P``,
    ``bound S <= k`` is ``A G S <= k`` and ``deadlock_free`` is
    ``A G (not deadlock or F1 or ...)`` over the declared finals (``None`` when the property
    was built elsewhere, e.g. read back from compiled IR).  ``predicate`` is the marking
    predicate of BOUND, INVARIANT and REACHABLE (``None`` for DEADLOCK_FREE, CTL and LTL).
    """

    name: str  # qualified like places
    kind: PropertyKind
    predicate: Predicate | None  # None for DEADLOCK_FREE, CTL, LTL
    origin: Span
    formula: Formula | None = None


@dataclass(frozen=True, slots=True)
class Final:
    """A declared accepted terminal marking: a dead marking satisfying it is no deadlock."""

    name: str
    predicate: Predicate
    origin: Span


@dataclass(frozen=True, slots=True)
class Instance:
    """One elaborated subnet instance, for clusters in diagrams and messages."""

    path: tuple[str, ...]
    subnet: str
    origin: Span


@dataclass(frozen=True)
class Net:
    """A flat, elaborated Petri net.  Immutable; indices are dense from 0."""

    name: str
    places: tuple[Place, ...]
    transitions: tuple[Transition, ...]
    properties: tuple[Property, ...] = ()
    finals: tuple[Final, ...] = ()
    instances: tuple[Instance, ...] = ()
    origin: Span = NO_SPAN
    _place_ix: dict[str, int] = field(init=False, repr=False, compare=False)
    _trans_ix: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_place_ix", {p.name: p.index for p in self.places})
        object.__setattr__(self, "_trans_ix", {t.name: t.index for t in self.transitions})
        for i, p in enumerate(self.places):
            if p.index != i:
                raise ValueError(f"place {p.name} has index {p.index}, expected {i}")
        for i, t in enumerate(self.transitions):
            if t.index != i:
                raise ValueError(f"transition {t.name} has index {t.index}, expected {i}")

    def initial_marking(self) -> Marking:
        return tuple(p.initial for p in self.places)

    def place(self, name: str) -> Place:
        return self.places[self._place_ix[name]]

    def transition(self, name: str) -> Transition:
        return self.transitions[self._trans_ix[name]]

    def place_index(self, name: str) -> int:
        return self._place_ix[name]

    def transition_index(self, name: str) -> int:
        return self._trans_ix[name]

    @property
    def place_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.places)

    @property
    def has_inhibitors(self) -> bool:
        return any(t.inhibit for t in self.transitions)

    @property
    def is_timed(self) -> bool:
        return any(not t.timing.is_immediate for t in self.transitions)

    @property
    def has_host(self) -> bool:
        return any(p.host is not HostRole.NONE for p in self.places) or any(
            t.guard is not None or t.action is not None for t in self.transitions
        )

    def marking_text(self, marking: Sequence[int]) -> str:
        """``{A: 1, B: 2}`` listing the marked places only."""
        return (
            "{"
            + ", ".join(f"{p.name}: {marking[p.index]}" for p in self.places if marking[p.index])
            + "}"
        )

    def _repr_svg_(self) -> str | None:
        """Jupyter shows a net as its diagram (``pnlc dot``); ``None`` without graphviz.

        The drawing lives in :mod:`pnl.compiler.formats.dot`, imported only when a notebook asks.
        """
        from pnl.compiler.formats.dot import run_dot, to_dot  # a display hook, not a dependency

        try:
            return run_dot(to_dot(self), "svg").decode("utf-8")
        except RuntimeError:
            return None
