"""Elaboration: resolved definitions -> one flat :class:`~pnl.ir.Net`.

Instances and substitution transitions are expanded depth-first at the point
of their declaration (an instance referenced before its declaration, e.g.
``halt = cm.HALT_X1``, is expanded on first use), so the *declared order* of
the flat net is the order of the elaboration.  Names are qualified by the
instance path: ``arm1.MOVING.X_MOTION``.

Checked here, with every error of the stage collected: parameter values and
arithmetic, weights (positive integers), markings and capacities, timing
bounds, recursive subnets, references into instances
(``cm.HALT_X1``), port bindings, linearity of property expressions.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from pnl import ast
from pnl.diagnostics import Diagnostics
from pnl.formula import mutex_predicate, to_formula, with_logic
from pnl.ir import (
    IMMEDIATE,
    And,
    BoolConst,
    Compare,
    Final,
    HostCall,
    Instance,
    Net,
    Not,
    Or,
    Place,
    Predicate,
    Property,
    PropertyKind,
    Timing,
    TimingKind,
    Transition,
)
from pnl.limits import MAX_INSTANCE_DEPTH, MAX_INT, in_range, too_big
from pnl.resolve import DeclKind, Definition
from pnl.temporal import All, Exists, Finally, Formula, Globally
from pnl.temporal import Atom as TAtom
from pnl.temporal import Deadlock as TDeadlock
from pnl.temporal import Not as TNot
from pnl.temporal import Or as TOr

Value = int | float | str


@dataclass
class Scope:
    """One elaborated instance (or the root net)."""

    d: Definition
    path: tuple[str, ...]
    env: dict[str, Value]
    stack: tuple[str, ...]
    names: dict[str, int] = field(default_factory=dict)  # place/port -> place index
    tnames: dict[str, int] = field(default_factory=dict)  # transition -> transition index
    pending: dict[str, ast.InstDecl | ast.TransDecl] = field(default_factory=dict)
    children: dict[str, Scope | None] = field(default_factory=dict)
    in_progress: set[str] = field(default_factory=set)

    def qualify(self, name: str) -> str:
        return ".".join((*self.path, name))


class _Lin:
    """A linear form ``sum(coef * m[p]) + const`` during normalisation."""

    __slots__ = ("terms", "const")

    def __init__(self, terms: dict[int, int] | None = None, const: int = 0) -> None:
        self.terms = terms or {}
        self.const = const

    def scaled(self, k: int) -> _Lin:
        return _Lin({p: c * k for p, c in self.terms.items()}, self.const * k)

    def plus(self, other: _Lin, sign: int = 1) -> _Lin:
        terms = dict(self.terms)
        for p, c in other.terms.items():
            terms[p] = terms.get(p, 0) + sign * c
        return _Lin(terms, self.const + sign * other.const)

    def add(self, other: _Lin, sign: int = 1) -> None:
        """``self += sign * other`` in place (a long sum stays linear in its length)."""
        for p, c in other.terms.items():
            self.terms[p] = self.terms.get(p, 0) + sign * c
        self.const += sign * other.const


class Elaborator:
    """Expands the root definition into a flat net."""

    def __init__(self, defs: dict[str, Definition], diags: Diagnostics) -> None:
        self.defs = defs
        self.diags = diags
        self.places: list[Place] = []
        self.transitions: list[Transition] = []
        self.properties: list[Property] = []
        self.finals: list[Final] = []
        self.instances: list[Instance] = []

    def run(self, root: Definition) -> Net:
        self._scope(root, (), {}, {}, (root.name,))
        no_deadlock = deadlock_free_formula([f.predicate for f in self.finals])
        properties = [
            replace(p, formula=no_deadlock) if p.kind is PropertyKind.DEADLOCK_FREE else p
            for p in self.properties
        ]
        return Net(
            root.name,
            tuple(self.places),
            tuple(self.transitions),
            tuple(properties),
            tuple(self.finals),
            tuple(self.instances),
            root.decl.span,
        )

    # ------------------------------------------------------------ scopes
    def _scope(
        self,
        d: Definition,
        path: tuple[str, ...],
        env: dict[str, Value],
        ports: dict[str, int],
        stack: tuple[str, ...],
    ) -> Scope:
        scope = Scope(d, path, env, stack, names=dict(ports))
        for m in d.decl.members:
            if isinstance(m, ast.PlaceDecl):
                self._place(scope, m)
            elif isinstance(m, ast.InstDecl) or (
                isinstance(m, ast.TransDecl) and m.refinement is not None
            ):
                scope.pending[m.name] = m
        for m in d.decl.members:
            if isinstance(m, ast.InstDecl):
                self._child(scope, m.name)
            elif isinstance(m, ast.TransDecl):
                if m.refinement is not None:
                    self._child(scope, m.name)
                else:
                    self._transition(scope, m)
        for m in d.decl.members:
            if isinstance(m, ast.PropDecl):
                self._property(scope, m)
            elif isinstance(m, ast.FinalDecl):
                pred = self._pred(scope, m.expr)
                if pred is not None:
                    self.finals.append(Final(scope.qualify(m.name), pred, m.span))
        return scope

    def _child(self, scope: Scope, name: str) -> Scope | None:
        if name in scope.children:
            return scope.children[name]
        member = scope.pending.get(name)
        if member is None:
            return None
        if name in scope.in_progress:
            self.diags.error(member.span, f"instance '{name}' depends on itself through its ports")
            return None
        scope.in_progress.add(name)
        try:
            child = self._expand(scope, member)
        finally:
            scope.in_progress.discard(name)
        scope.children[name] = child
        return child

    def _expand(self, scope: Scope, member: ast.InstDecl | ast.TransDecl) -> Scope | None:
        if isinstance(member, ast.InstDecl):
            subnet, bindings, span = member.subnet, member.bindings, member.span
        else:
            assert member.refinement is not None
            subnet = member.refinement.subnet
            bindings, span = member.refinement.bindings, member.refinement.span
        target = self.defs.get(subnet)
        if target is None or target.decl.is_root:
            return None  # reported by the resolver
        if subnet in scope.stack:
            chain = " -> ".join((*scope.stack[scope.stack.index(subnet) :], subnet))
            self.diags.error(span, f"recursive subnet '{subnet}': {chain}")
            return None
        if len(scope.stack) > MAX_INSTANCE_DEPTH:
            self.diags.error(
                span,
                f"instances nested more than {MAX_INSTANCE_DEPTH} levels deep (see pnl.limits)",
            )
            return None
        env: dict[str, Value] = {}
        ports: dict[str, int] = {}
        given = {b.name: b for b in bindings}
        ok = True
        for b in bindings:
            kind = target.kinds.get(b.name)
            if kind is DeclKind.PARAM:
                v = self._const(scope, b.value)
                if v is None:
                    ok = False
                else:
                    env[b.name] = v
            elif kind is DeclKind.PORT and isinstance(b.value, ast.Ref):
                ix = self._resolve(scope, b.value)
                if ix is None:
                    ok = False
                else:
                    ports[b.name] = ix
        # defaults are evaluated in the instance's own environment, in order
        child_probe = Scope(target, (*scope.path, member.name), env, scope.stack)
        for p in target.decl.params:
            if p.name not in given and p.default is not None:
                v = self._const(child_probe, p.default)
                if v is None:
                    ok = False
                else:
                    env[p.name] = v
        if isinstance(member, ast.TransDecl):
            for direction, arcs in (
                (ast.PortKind.IN, member.inputs),
                (ast.PortKind.OUT, member.outputs),
            ):
                pds = target.ports_of_kind(direction)
                if len(pds) != len(arcs):
                    return None  # reported by the resolver
                for pd, arc in zip(pds, arcs, strict=True):
                    ix = self._resolve(scope, arc.ref)
                    if ix is None:
                        ok = False
                    else:
                        ports[pd.name] = ix
        if not ok or any(p not in ports for p in target.ports):
            return None
        if any(p.name not in env for p in target.decl.params):
            return None
        path = (*scope.path, member.name)
        self.instances.append(Instance(path, subnet, member.span))
        return self._scope(target, path, env, ports, (*scope.stack, subnet))

    # ------------------------------------------------------------ resolution
    def _resolve(self, scope: Scope, ref: ast.Ref) -> int | None:
        """The place index ``ref`` names in ``scope`` (None after reporting)."""
        return self._lookup(scope, ref, "place")

    def _resolve_transition(self, scope: Scope, ref: ast.Ref) -> int | None:
        """The transition index ``ref`` names in ``scope`` (None after reporting)."""
        return self._lookup(scope, ref, "transition")

    def _lookup(self, scope: Scope, ref: ast.Ref, what: str) -> int | None:
        """The index of the ``what`` (``place`` or ``transition``) that ``ref`` names in
        ``scope``, through the instances its qualifiers name (expanded on first use).

        ``None`` if there is none; a name inside an instance is reported here, a local
        name was reported by the resolver.
        """
        here = scope
        for depth, head in enumerate(ref.parts[:-1]):
            if head not in here.pending:
                if depth:
                    self._not_in_instance(ref, here, f"has no instance '{head}'")
                return None
            child = self._child(here, head)
            if child is None:
                return None
            here = child
        name = ref.parts[-1]
        table = here.names if what == "place" else here.tnames
        if name in table:
            return table[name]
        if len(ref.parts) > 1:
            kind = here.d.kinds.get(name)
            self._not_in_instance(
                ref,
                here,
                f"has no {what} '{name}'" if kind is None else f"'{name}' is not a {what}",
            )
        return None

    def _not_in_instance(self, ref: ast.Ref, scope: Scope, what: str) -> None:
        self.diags.error(
            ref.span,
            f"in '{ref.text}': instance '{'.'.join(scope.path)}' of {scope.d.name} {what}",
        )

    # ------------------------------------------------------------ values
    def _const(self, scope: Scope, e: ast.Expr) -> Value | None:
        if isinstance(e, ast.Num):
            return e.value
        if isinstance(e, ast.Str):
            return e.value
        if isinstance(e, ast.Ref):
            if len(e.parts) == 1 and e.parts[0] in scope.env:
                return scope.env[e.parts[0]]
            if len(e.parts) == 1 and scope.d.kinds.get(e.parts[0]) is DeclKind.PARAM:
                self.diags.error(e.span, f"parameter '{e.text}' is used before it has a value")
            return None
        if isinstance(e, ast.Neg):
            outer, negs = e, 0
            while isinstance(e, ast.Neg):  # minus signs in a row: no recursion
                e, negs = e.operand, negs + 1
            v = self._const(scope, e)
            if v is None:
                return None
            if isinstance(v, str):
                self.diags.error(outer.span, "cannot negate a string")
                return None
            return -v if negs % 2 else v
        assert isinstance(e, ast.BinOp)
        if e.op in "+-":
            return self._sum(scope, e)
        left, right = self._const(scope, e.left), self._const(scope, e.right)
        return self._apply(e, left, right)

    def _sum(self, scope: Scope, e: ast.BinOp) -> Value | None:
        """A sum or difference of any length, folded left to right without recursion."""
        chain: list[ast.BinOp] = []
        node: ast.Expr = e
        while isinstance(node, ast.BinOp) and node.op in "+-":
            chain.append(node)
            node = node.left
        acc = self._const(scope, node)
        for b in reversed(chain):
            acc = self._apply(b, acc, self._const(scope, b.right))
        return acc

    def _apply(self, e: ast.BinOp, left: Value | None, right: Value | None) -> Value | None:
        if left is None or right is None:
            return None
        if isinstance(left, str) or isinstance(right, str):
            self.diags.error(e.span, f"operator '{e.op}' needs numbers, not strings")
            return None
        try:
            if e.op == "+":
                return left + right
            if e.op == "-":
                return left - right
            if e.op == "*":
                return left * right
            if right == 0:
                self.diags.error(e.span, "division by zero")
                return None
            if isinstance(left, int) and isinstance(right, int):
                return left // right
            return left / right
        except OverflowError:
            self.diags.error(e.span, f"operator '{e.op}': the result is too large")
            return None

    def _int(self, scope: Scope, e: ast.Expr, what: str, minimum: int | None = None) -> int | None:
        v = self._const(scope, e)
        if v is None:
            return None
        if not isinstance(v, int):
            self.diags.error(e.span, f"{what} must be an integer, got {v!r}")
            return None
        if not in_range(v):
            self.diags.error(e.span, too_big(v, what))
            return None
        if minimum is not None and v < minimum:
            if minimum == 1:
                self.diags.error(e.span, f"{what} must be a positive integer, got {v}")
            else:
                self.diags.error(e.span, f"{what} must be at least {minimum}, got {v}")
            return None
        return v

    # ------------------------------------------------------------ places
    def _place(self, scope: Scope, p: ast.PlaceDecl) -> None:
        initial = 0 if p.initial is None else self._int(scope, p.initial, "initial marking", 0)
        capacity = None
        if p.capacity is not None:
            capacity = self._int(scope, p.capacity, "capacity", 1)
            if capacity is not None and initial is not None and initial > capacity:
                self.diags.error(
                    p.span,
                    f"place {p.name} starts with {initial} tokens, more than its capacity "
                    f"{capacity}",
                )
        ix = len(self.places)
        self.places.append(
            Place(
                ix,
                scope.qualify(p.name),
                scope.path,
                p.name,
                initial or 0,
                capacity,
                p.host,
                p.span,
            )
        )
        scope.names[p.name] = ix

    # ------------------------------------------------------------ transitions
    def _arcs(self, scope: Scope, arcs: list[ast.Arc], role: str) -> tuple[tuple[int, int], ...]:
        merged: dict[int, int] = {}
        for arc in arcs:
            ix = self._resolve(scope, arc.ref)
            w = 1 if arc.weight is None else self._int(scope, arc.weight, "arc weight", 1)
            if ix is None or w is None:
                continue
            if role in ("inhibit", "read") and ix in merged:
                self.diags.error(arc.span, f"two {role} arcs from '{arc.ref.text}'")
                continue
            merged[ix] = merged.get(ix, 0) + w
            if not in_range(merged[ix]):
                self.diags.error(arc.span, too_big(merged[ix], f"the total weight of {role} arcs"))
        return tuple(sorted(merged.items()))

    def _timing(self, scope: Scope, d: ast.Delay) -> Timing | None:
        if d.kind is TimingKind.FIXED:
            assert d.first is not None
            v = self._int(scope, d.first, "delay", 0)
            return None if v is None else Timing(TimingKind.FIXED, delay=v)
        if d.kind is TimingKind.UNIFORM:
            assert d.first is not None and d.second is not None
            lo = self._int(scope, d.first, "uniform lower bound", 0)
            hi = self._int(scope, d.second, "uniform upper bound", 0)
            if lo is None or hi is None:
                return None
            if lo > hi:
                self.diags.error(d.span, f"uniform({lo}, {hi}): the lower bound exceeds the upper")
                return None
            return Timing(TimingKind.UNIFORM, low=lo, high=hi)
        fixed = 0 if d.first is None else self._int(scope, d.first, "delay", 0)
        assert d.second is not None
        mean = self._const(scope, d.second)
        if isinstance(mean, str) or (mean is not None and not mean > 0):
            self.diags.error(d.second.span, f"the exponential mean must be positive, got {mean!r}")
            return None
        if mean is not None and not mean <= MAX_INT:
            self.diags.error(d.second.span, too_big(mean, "the exponential mean"))
            return None
        if fixed is None or mean is None:
            return None
        return Timing(TimingKind.EXPONENTIAL, delay=fixed, mean=float(mean))

    def _call(self, scope: Scope, c: ast.HostCallNode) -> HostCall | None:
        args: list[int | str] = []
        for a in c.args:
            v = self._const(scope, a)
            if v is None:
                return None
            if isinstance(v, float):
                self.diags.error(a.span, "host call arguments are integers or strings")
                return None
            if isinstance(v, int) and not in_range(v):
                self.diags.error(a.span, too_big(v, "host call argument"))
                return None
            args.append(v)
        return HostCall(c.name, tuple(args))

    def _transition(self, scope: Scope, t: ast.TransDecl) -> None:
        groups: dict[str, list[ast.Arc]] = {
            "input": list(t.inputs),
            "output": list(t.outputs),
            "inhibit": [],
            "read": [],
        }
        timing: Timing | None = IMMEDIATE
        priority: int | None = 0
        guard = action = None
        for opt in t.options:
            if isinstance(opt, ast.ArcsOption):
                groups[opt.kind.value].extend(opt.arcs)
            elif isinstance(opt, ast.DelayOption):
                timing = self._timing(scope, opt.delay)
            elif isinstance(opt, ast.PriorityOption):
                priority = self._int(scope, opt.value, "priority")
            elif opt.kind is ast.OptKind.GUARD:
                guard = self._call(scope, opt.call)
            else:
                action = self._call(scope, opt.call)
        for role, arc in scope.d.extra_arcs.get(t.name, ()):
            groups[role].append(arc)
        pre = self._arcs(scope, groups["input"], "input")
        post = self._arcs(scope, groups["output"], "output")
        inhibit = self._arcs(scope, groups["inhibit"], "inhibit")
        read = self._arcs(scope, groups["read"], "read")
        if timing is None or priority is None:
            return
        ix = len(self.transitions)
        scope.tnames[t.name] = ix
        self.transitions.append(
            Transition(
                ix,
                scope.qualify(t.name),
                scope.path,
                t.name,
                pre,
                post,
                inhibit,
                read,
                timing,
                priority,
                guard,
                action,
                t.span,
            )
        )

    # ------------------------------------------------------------ properties
    def _property(self, scope: Scope, p: ast.PropDecl) -> None:
        name = scope.qualify(p.name)
        if p.kind is PropertyKind.DEADLOCK_FREE:  # its formula names the finals: filled in by run()
            self.properties.append(Property(name, PropertyKind.DEADLOCK_FREE, None, p.span))
            return
        if p.formula is not None:
            f = to_formula(
                p.formula,
                lambda a: self._pred(scope, a),
                lambda r: self._resolve_transition(scope, r),
            )
            if f is not None:
                formula = with_logic(f, p.kind.value)
                self.properties.append(Property(name, p.kind, None, p.span, formula))
            return
        assert p.expr is not None
        pred = self._pred(scope, p.expr)
        if pred is None:
            return
        if p.kind is PropertyKind.BOUND:
            bound = _as_upper_bound(pred)
            if bound is None:
                self.diags.error(
                    p.expr.span,
                    "a bound property has the form 'bound EXPR <= k' (EXPR over places)",
                )
                return
            pred = bound
        atom = TAtom(pred)
        formula = Exists(Finally(atom)) if p.kind is PropertyKind.REACHABLE else All(Globally(atom))
        self.properties.append(Property(name, p.kind, pred, p.span, formula))

    def _pred(self, scope: Scope, e: ast.BExpr) -> Predicate | None:
        if isinstance(e, ast.BConst):
            return BoolConst(e.value)
        if isinstance(e, ast.Mutex):
            return mutex_predicate(e, lambda r: self._resolve(scope, r))
        if isinstance(e, ast.BNot):
            inner = self._pred(scope, e.item)
            return None if inner is None else Not(inner)
        if isinstance(e, ast.BAnd | ast.BOr):
            items = [self._pred(scope, i) for i in e.items]
            if any(i is None for i in items):
                return None
            clean = tuple(i for i in items if i is not None)
            return And(clean) if isinstance(e, ast.BAnd) else Or(clean)
        left, right = self._lin(scope, e.left), self._lin(scope, e.right)
        if left is None or right is None:
            return None
        diff = left.plus(right, -1)
        terms_t = tuple(sorted((p, c) for p, c in diff.terms.items() if c != 0))
        bad = [c for _, c in terms_t if not in_range(c)] + [
            c for c in (diff.const,) if not in_range(c)
        ]
        if bad:
            self.diags.error(e.span, too_big(bad[0], "a coefficient or constant of the property"))
            return None
        return Compare(terms_t, e.op, -diff.const)

    def _lin(self, scope: Scope, e: ast.Expr) -> _Lin | None:
        if isinstance(e, ast.Num):
            if not isinstance(e.value, int):
                self.diags.error(e.span, "marking expressions use integers only")
                return None
            return _Lin(const=e.value)
        if isinstance(e, ast.Str):
            return None  # reported by the resolver
        if isinstance(e, ast.Ref):
            if len(e.parts) == 1 and e.parts[0] in scope.env:
                v = scope.env[e.parts[0]]
                if not isinstance(v, int):
                    self.diags.error(e.span, f"parameter '{e.text}' is not an integer")
                    return None
                return _Lin(const=v)
            ix = self._resolve(scope, e)
            return None if ix is None else _Lin({ix: 1})
        if isinstance(e, ast.Neg):
            negs = 0
            while isinstance(e, ast.Neg):  # minus signs in a row: no recursion
                e, negs = e.operand, negs + 1
            inner = self._lin(scope, e)
            return None if inner is None else inner.scaled(-1 if negs % 2 else 1)
        assert isinstance(e, ast.BinOp)
        if e.op in "+-":
            chain: list[ast.BinOp] = []
            node: ast.Expr = e
            while isinstance(node, ast.BinOp) and node.op in "+-":  # a sum: no recursion
                chain.append(node)
                node = node.left
            acc = self._lin(scope, node)
            for b in reversed(chain):
                right_lin = self._lin(scope, b.right)
                if acc is None or right_lin is None:
                    acc = None
                    continue
                acc.add(right_lin, 1 if b.op == "+" else -1)
            return acc
        left, right = self._lin(scope, e.left), self._lin(scope, e.right)
        if left is None or right is None:
            return None
        if e.op == "*":
            if not left.terms:
                return right.scaled(left.const)
            if not right.terms:
                return left.scaled(right.const)
        self.diags.error(
            e.span, "marking expressions must be linear: multiply places by constants only"
        )
        return None


def _as_upper_bound(pred: Predicate) -> Compare | None:
    """Normalise ``E <= k`` / ``E < k`` / ``k >= E`` to ``E <= k``; else None."""
    if not isinstance(pred, Compare) or not pred.terms:
        return None
    if pred.op == "<=":
        return pred
    if pred.op == "<":
        return Compare(pred.terms, "<=", pred.const - 1)
    if pred.op in (">=", ">"):
        neg = tuple((p, -c) for p, c in pred.terms)
        if all(c > 0 for _, c in neg):
            k = -pred.const if pred.op == ">=" else -pred.const - 1
            return Compare(neg, "<=", k)
    return None


def deadlock_free_formula(finals: list[Predicate]) -> Formula:
    """``deadlock_free`` as a formula: ``A G (not deadlock or F1 or F2 ...)`` over the
    predicates of the declared finals (``A G not deadlock`` without finals)."""
    if not finals:
        return All(Globally(TNot(TDeadlock())))
    return All(Globally(TOr((TNot(TDeadlock()), *(TAtom(f) for f in finals)))))


def elaborate(defs: dict[str, Definition], root: str, diags: Diagnostics) -> Net:
    """Elaborate definition ``root``; raises ``PnlError`` with all errors of the stage."""
    net = Elaborator(defs, diags).run(defs[root])
    diags.raise_if_errors()
    return net


__all__ = ["Elaborator", "elaborate"]
