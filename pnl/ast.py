"""AST of a ``.pnl`` module: plain frozen dataclasses, each with a span.

Produced by :mod:`pnl.parser`, consumed by :mod:`pnl.elaborate`.  Integer
expressions (weights, markings, delays, parameters) and marking predicates
(properties) share one expression type; what a name means (parameter or
place) is decided by the elaborator from the context.  The kind of a delay, a
port, an arc statement, a host place or a property is an enum member (the IR's own
:class:`~pnl.ir.TimingKind`, :class:`~pnl.ir.HostRole` and
:class:`~pnl.ir.PropertyKind` where it has one), whose ``value`` is the word of the
source.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from pnl.ir import HostRole, PropertyKind, TimingKind
from pnl.span import Source, Span

# ----------------------------------------------------------------- expressions


@dataclass(frozen=True, slots=True)
class Num:
    value: int | float
    span: Span


@dataclass(frozen=True, slots=True)
class Str:
    value: str
    span: Span


@dataclass(frozen=True, slots=True)
class Ref:
    """A possibly qualified name: ``A``, ``cm.HALT_X1``."""

    parts: tuple[str, ...]
    span: Span

    @property
    def text(self) -> str:
        return ".".join(self.parts)


@dataclass(frozen=True, slots=True)
class BinOp:
    op: str  # + - * /
    left: Expr
    right: Expr
    span: Span


@dataclass(frozen=True, slots=True)
class Neg:
    operand: Expr
    span: Span


Expr = Num | Str | Ref | BinOp | Neg


@dataclass(frozen=True, slots=True)
class Cmp:
    left: Expr
    op: str
    right: Expr
    span: Span


@dataclass(frozen=True, slots=True)
class BAnd:
    items: tuple[BExpr, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class BOr:
    items: tuple[BExpr, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class BNot:
    item: BExpr
    span: Span


@dataclass(frozen=True, slots=True)
class BConst:
    value: bool
    span: Span


@dataclass(frozen=True, slots=True)
class Mutex:
    """``mutex(a, b, ...)``: at most one token in all of them together."""

    refs: tuple[Ref, ...]
    span: Span


BExpr = Cmp | BAnd | BOr | BNot | BConst | Mutex


@dataclass(frozen=True, slots=True)
class Fireable:
    """``fireable(T1, T2, ...)``: some of the transitions is enabled."""

    refs: tuple[Ref, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Deadlock:
    """``deadlock``: no transition is enabled."""

    span: Span


@dataclass(frozen=True, slots=True)
class Temporal:
    """A connective or temporal operator of a ``ctl``/``ltl`` formula.

    ``op`` is ``not``, ``and``, ``or``, ``->``, ``<->`` (connectives), ``A``, ``E``
    (path quantifiers), ``X``, ``F``, ``G`` (one argument) or ``U``, ``R``, ``W`` (two);
    the two-letter forms (``AG``) are parsed as two nodes.  ``op_span`` is the operator's
    own text (for diagnostics), ``span`` the whole formula.
    """

    op: str
    args: tuple[TExpr, ...]
    span: Span
    op_span: Span


TExpr = Temporal | Fireable | Deadlock | Cmp | BConst | Mutex

# ----------------------------------------------------------------- declarations


@dataclass(frozen=True, slots=True)
class Arc:
    weight: Expr | None  # None = 1
    ref: Ref
    span: Span


@dataclass(frozen=True, slots=True)
class Delay:
    kind: TimingKind  # FIXED | EXPONENTIAL | UNIFORM (never IMMEDIATE)
    first: Expr | None  # fixed part / uniform low
    second: Expr | None  # exponential mean / uniform high
    span: Span


@dataclass(frozen=True, slots=True)
class HostCallNode:
    name: str
    args: tuple[Expr, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class Binding:
    name: str
    value: Expr
    span: Span


@dataclass(frozen=True, slots=True)
class Refinement:
    subnet: str
    bindings: tuple[Binding, ...]
    span: Span


class OptKind(enum.Enum):
    """The options a transition declaration may carry after its arcs."""

    INHIBIT = "inhibit"
    READ = "read"
    DELAY = "delay"
    PRIORITY = "priority"
    GUARD = "guard"
    ACTION = "action"


@dataclass(frozen=True, slots=True)
class ArcsOption:
    """``inhibit ...`` or ``read ...``: more arcs of the transition."""

    kind: OptKind  # INHIBIT or READ
    arcs: tuple[Arc, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class DelayOption:
    delay: Delay
    span: Span
    kind: OptKind = OptKind.DELAY


@dataclass(frozen=True, slots=True)
class PriorityOption:
    value: Expr
    span: Span
    kind: OptKind = OptKind.PRIORITY


@dataclass(frozen=True, slots=True)
class CallOption:
    """``guard f(...)`` or ``action f(...)``: a call to the host."""

    kind: OptKind  # GUARD or ACTION
    call: HostCallNode
    span: Span


TransOption = ArcsOption | DelayOption | PriorityOption | CallOption


class PortKind(enum.Enum):
    """The direction of a subnet's port; ``value`` is the word of the source."""

    IN = "in"  # the subnet takes tokens from it, never puts any
    OUT = "out"  # the subnet puts tokens into it, never takes any
    SHARED = "shared"  # both


@dataclass(frozen=True, slots=True)
class PortDecl:
    kind: PortKind
    name: str
    span: Span


@dataclass(frozen=True, slots=True)
class PlaceDecl:
    name: str
    initial: Expr | None
    capacity: Expr | None
    host: HostRole  # NONE without a `host in` / `host out` option
    span: Span


@dataclass(frozen=True, slots=True)
class TransDecl:
    name: str
    inputs: tuple[Arc, ...]
    outputs: tuple[Arc, ...]
    refinement: Refinement | None
    options: tuple[TransOption, ...]
    span: Span
    has_arcs: bool = True  # False for `transition T;` (arcs given by `arc` statements)


class ArcKind(enum.Enum):
    """The arrow of an ``arc`` statement; ``value`` is its text in the source."""

    NORMAL = "->"
    INHIBIT = "-o"
    READ = "--"


@dataclass(frozen=True, slots=True)
class ArcDecl:
    """``arc SRC KIND DST;`` with KIND ``->`` (normal), ``-o`` (inhibitor), ``--`` (read)."""

    source: Arc
    kind: ArcKind
    target: Arc
    span: Span


@dataclass(frozen=True, slots=True)
class InstDecl:
    name: str
    subnet: str
    bindings: tuple[Binding, ...]
    span: Span
    subnet_span: Span


@dataclass(frozen=True, slots=True)
class PropDecl:
    name: str
    kind: PropertyKind  # DEADLOCK_FREE | BOUND | INVARIANT | REACHABLE | CTL | LTL
    expr: BExpr | None
    span: Span
    formula: TExpr | None = None  # the formula of a ctl / ltl property


@dataclass(frozen=True, slots=True)
class FinalDecl:
    name: str
    expr: BExpr
    span: Span


Member = PortDecl | PlaceDecl | TransDecl | ArcDecl | InstDecl | PropDecl | FinalDecl


@dataclass(frozen=True, slots=True)
class Param:
    name: str
    default: Expr | None
    span: Span


@dataclass(frozen=True, slots=True)
class NetDecl:
    """A ``net`` (root, no parameters) or a ``subnet`` definition."""

    name: str
    is_root: bool
    params: tuple[Param, ...]
    members: tuple[Member, ...]
    span: Span


@dataclass(frozen=True, slots=True)
class ImportDecl:
    target: str  # a path ("x.pnl") or a stdlib module name ("mutex")
    is_path: bool
    span: Span


@dataclass(frozen=True)
class Module:
    source: Source
    imports: tuple[ImportDecl, ...]
    nets: tuple[NetDecl, ...]
