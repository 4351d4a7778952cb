"""Name resolution: one pass over every ``net``/``subnet`` definition.

For each definition it builds a namespace (parameters, ports, places,
transitions, instances share one namespace) and checks every local name use:
undefined or duplicate names, arcs between two places or two transitions,
inhibitor or read arcs that start at a transition, a port used against its
direction, unknown subnets, bindings that name no port or parameter.
Cross-instance references (``cm.HALT_X1``) are checked by the elaborator,
which knows the instance's subnet.

All errors of the pass are collected and raised together.
"""

from __future__ import annotations

import difflib
import enum
from dataclasses import dataclass, field

from pnl import ast
from pnl.diagnostics import Diagnostics
from pnl.formula import atoms, check_logic
from pnl.span import Span


class DeclKind(enum.Enum):
    """What a name declared in a net or subnet is; ``value`` is how diagnostics call it.

    Parameters, ports, places, transitions and instances (``instance`` declarations and
    substitution transitions) share one namespace per definition.
    """

    PARAM = "a parameter"
    PORT = "a port"
    PLACE = "a place"
    TRANSITION = "a transition"
    INSTANCE = "an instance"


# the arcs an `arc SRC KIND T;` statement adds to transition T
_ARC_ROLE = {ast.ArcKind.NORMAL: "input", ast.ArcKind.INHIBIT: "inhibit", ast.ArcKind.READ: "read"}


@dataclass
class Definition:
    """A resolved subnet (or root net) definition."""

    decl: ast.NetDecl
    kinds: dict[str, DeclKind] = field(default_factory=dict)
    spans: dict[str, Span] = field(default_factory=dict)
    ports: dict[str, ast.PortDecl] = field(default_factory=dict)
    params: dict[str, ast.Param] = field(default_factory=dict)
    # arcs contributed by `arc` statements, per transition name
    extra_arcs: dict[str, list[tuple[str, ast.Arc]]] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return self.decl.name

    def ports_of_kind(self, kind: ast.PortKind) -> list[ast.PortDecl]:
        return [p for p in self.ports.values() if p.kind is kind]


def _suggest(name: str, candidates: list[str]) -> str:
    close = difflib.get_close_matches(name, candidates, n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


class Resolver:
    """Resolves all definitions of a program; see the module docstring."""

    def __init__(self, definitions: dict[str, ast.NetDecl], diags: Diagnostics) -> None:
        self.decls = definitions
        self.diags = diags
        self.defs: dict[str, Definition] = {}

    def run(self) -> dict[str, Definition]:
        for name, decl in self.decls.items():
            self.defs[name] = self._declare(decl)
        for d in self.defs.values():
            self._check(d)
        return self.defs

    # -- pass 1: the namespace
    def _declare(self, decl: ast.NetDecl) -> Definition:
        d = Definition(decl)

        def add(name: str, kind: DeclKind, span: Span) -> None:
            if name in d.kinds:
                first = d.spans[name]
                self.diags.error(
                    span,
                    f"duplicate name '{name}' in {decl.name}: already declared as "
                    f"{d.kinds[name].value} at line {first.line}",
                )
                return
            d.kinds[name] = kind
            d.spans[name] = span

        for p in decl.params:
            add(p.name, DeclKind.PARAM, p.span)
            d.params[p.name] = p
        for m in decl.members:
            if isinstance(m, ast.PortDecl):
                if decl.is_root:
                    self.diags.error(m.span, f"the root net {decl.name} cannot have ports")
                add(m.name, DeclKind.PORT, m.span)
                d.ports.setdefault(m.name, m)
            elif isinstance(m, ast.PlaceDecl):
                add(m.name, DeclKind.PLACE, m.span)
            elif isinstance(m, ast.TransDecl):
                kind = DeclKind.INSTANCE if m.refinement is not None else DeclKind.TRANSITION
                add(m.name, kind, m.span)
            elif isinstance(m, ast.InstDecl):
                add(m.name, DeclKind.INSTANCE, m.span)
        return d

    # -- pass 2: uses
    def _check(self, d: Definition) -> None:
        seen_props: dict[str, Span] = {}
        for m in d.decl.members:
            if isinstance(m, ast.TransDecl):
                self._check_transition(d, m)
            elif isinstance(m, ast.ArcDecl):
                self._check_arc_decl(d, m)
            elif isinstance(m, ast.InstDecl):
                self._check_instance(d, m.subnet, m.subnet_span, m.bindings, m.span, None)
            elif isinstance(m, ast.PropDecl | ast.FinalDecl):
                if m.name in seen_props:
                    self.diags.error(
                        m.span,
                        f"duplicate property name '{m.name}' "
                        f"(first at line {seen_props[m.name].line})",
                    )
                seen_props.setdefault(m.name, m.span)
                if m.expr is not None:
                    self._check_bexpr(d, m.expr)
                if isinstance(m, ast.PropDecl) and m.formula is not None:
                    self._check_formula(d, m.formula, m.kind.value)

    def _kind(self, d: Definition, ref: ast.Ref) -> DeclKind | None:
        return d.kinds.get(ref.parts[0])

    def _head_verdict(
        self, d: Definition, ref: ast.Ref, what: str, kinds: tuple[DeclKind, ...]
    ) -> bool | None:
        """What the first name of ``ref`` (which should name a ``what``) decides alone.

        ``False`` after reporting a first name ``d`` does not declare (suggesting a name
        of one of ``kinds``) or a qualified name whose first name is no instance; ``True``
        for a qualified name through an instance (the elaborator checks the rest); ``None``
        for one declared local name, whose kind the caller judges.
        """
        head = ref.parts[0]
        kind = d.kinds.get(head)
        if kind is None:
            cands = [n for n, k in d.kinds.items() if k in kinds]
            self.diags.error(ref.span, f"undefined {what} '{head}'{_suggest(head, cands)}")
            return False
        if len(ref.parts) > 1:
            if kind is not DeclKind.INSTANCE:
                self.diags.error(
                    ref.span, f"'{head}' is {kind.value}, not an instance: '{ref.text}'"
                )
                return False
            return True  # checked by the elaborator
        return None

    def place_ref(self, d: Definition, ref: ast.Ref, role: str) -> bool:
        """Check that ``ref`` can name a place in ``d``; report and return False if not."""
        verdict = self._head_verdict(
            d, ref, "place", (DeclKind.PLACE, DeclKind.PORT, DeclKind.INSTANCE)
        )
        if verdict is not None:
            return verdict
        head = ref.parts[0]
        kind = d.kinds[head]
        if kind in (DeclKind.PLACE, DeclKind.PORT):
            return True
        if kind is DeclKind.TRANSITION:
            self.diags.error(ref.span, f"arc between two transitions: '{head}' is a transition")
        elif kind is DeclKind.INSTANCE:
            self.diags.error(
                ref.span, f"'{head}' is an instance, not a place (name one of its places)"
            )
        else:
            self.diags.error(ref.span, f"'{head}' is a parameter, not a place ({role})")
        return False

    def _check_port_use(self, d: Definition, arc: ast.Arc, role: str) -> None:
        head = arc.ref.parts[0]
        if len(arc.ref.parts) != 1 or d.kinds.get(head) is not DeclKind.PORT:
            return
        port = d.ports[head]
        if port.kind is ast.PortKind.IN and role == "output":
            self.diags.error(
                arc.ref.span,
                f"port mismatch: '{head}' is an in port of {d.name}; the subnet may not put "
                "tokens into it (make it 'shared')",
            )
        if port.kind is ast.PortKind.OUT and role == "input":
            self.diags.error(
                arc.ref.span,
                f"port mismatch: '{head}' is an out port of {d.name}; the subnet may not take "
                "tokens from it (make it 'shared')",
            )

    def _check_arcs(self, d: Definition, arcs: tuple[ast.Arc, ...], role: str) -> None:
        for arc in arcs:
            if self.place_ref(d, arc.ref, role):
                self._check_port_use(d, arc, role)
            if arc.weight is not None:
                self._check_int_expr(d, arc.weight)

    def _check_transition(self, d: Definition, t: ast.TransDecl) -> None:
        self._check_arcs(d, t.inputs, "input")
        self._check_arcs(d, t.outputs, "output")
        seen: dict[ast.OptKind, Span] = {}
        for opt in t.options:
            word = opt.kind.value
            if opt.kind in seen and not isinstance(opt, ast.ArcsOption):
                self.diags.error(opt.span, f"duplicate '{word}' on transition {t.name}")
            seen.setdefault(opt.kind, opt.span)
            if t.refinement is not None:
                self.diags.error(
                    opt.span,
                    f"substitution transition {t.name} cannot have '{word}': its subnet "
                    "defines the behaviour",
                )
                continue
            if isinstance(opt, ast.ArcsOption):
                self._check_arcs(d, opt.arcs, word)
            elif isinstance(opt, ast.DelayOption):
                for e in (opt.delay.first, opt.delay.second):
                    if e is not None:
                        self._check_int_expr(d, e)
            elif isinstance(opt, ast.PriorityOption):
                self._check_int_expr(d, opt.value)
            else:
                for a in opt.call.args:
                    self._check_int_expr(d, a)
        if t.refinement is not None:
            r = t.refinement
            if not t.has_arcs:
                self.diags.error(t.span, f"substitution transition {t.name} needs its arcs")
            for arc in (*t.inputs, *t.outputs):
                if arc.weight is not None:
                    self.diags.error(arc.span, "arcs of a substitution transition carry no weight")
            self._check_instance(d, r.subnet, r.span, r.bindings, t.span, t)

    def _check_arc_decl(self, d: Definition, a: ast.ArcDecl) -> None:
        src, dst = a.source.ref, a.target.ref
        sk = self._kind(d, src) if len(src.parts) == 1 else DeclKind.PLACE
        tk = self._kind(d, dst) if len(dst.parts) == 1 else DeclKind.PLACE
        for ref, kind in ((src, sk), (dst, tk)):
            if kind is None:
                cands = list(d.kinds)
                head = ref.parts[0]
                self.diags.error(ref.span, f"undefined name '{head}'{_suggest(head, cands)}")
        if sk is None or tk is None:
            return
        placeish = (DeclKind.PLACE, DeclKind.PORT)
        if a.source.weight is not None and a.target.weight is not None:
            self.diags.error(a.span, "give the arc weight on one side only")
        if a.kind is not ast.ArcKind.NORMAL:
            what = "an inhibitor" if a.kind is ast.ArcKind.INHIBIT else "a read"
            if sk is DeclKind.TRANSITION:
                self.diags.error(
                    src.span,
                    f"{what} arc must go from a place to a transition; '{src.text}' is a "
                    "transition",
                )
                return
            if tk in placeish:
                self.diags.error(a.span, f"{what} arc must end at a transition, not a place")
                return
        if sk in placeish and tk in placeish:
            self.diags.error(
                a.span, f"arc between two places: '{src.text}' and '{dst.text}' are places"
            )
            return
        if sk is DeclKind.TRANSITION and tk is DeclKind.TRANSITION:
            self.diags.error(
                a.span,
                f"arc between two transitions: '{src.text}' and '{dst.text}' are transitions",
            )
            return
        for ref, kind in ((src, sk), (dst, tk)):
            if kind not in (DeclKind.PLACE, DeclKind.PORT, DeclKind.TRANSITION):
                self.diags.error(ref.span, f"'{ref.text}' is {kind.value}, not a node")
                return
        if tk is DeclKind.TRANSITION:
            role = _ARC_ROLE[a.kind]
            tname, arc = dst.text, ast.Arc(a.source.weight or a.target.weight, src, a.span)
        else:
            role, tname = "output", src.text
            arc = ast.Arc(a.source.weight or a.target.weight, dst, a.span)
        self._check_port_use(d, arc, role)
        if arc.weight is not None:
            self._check_int_expr(d, arc.weight)
        d.extra_arcs.setdefault(tname, []).append((role, arc))

    def _check_instance(
        self,
        d: Definition,
        subnet: str,
        subnet_span: Span,
        bindings: tuple[ast.Binding, ...],
        span: Span,
        subst: ast.TransDecl | None,
    ) -> None:
        target = self.defs.get(subnet)
        if target is None:
            cands = [n for n, x in self.defs.items() if not x.decl.is_root]
            self.diags.error(subnet_span, f"undefined subnet '{subnet}'{_suggest(subnet, cands)}")
            return
        if target.decl.is_root:
            self.diags.error(subnet_span, f"'{subnet}' is a net, not a subnet")
            return
        bound: dict[str, Span] = {}
        for b in bindings:
            if b.name in bound:
                self.diags.error(b.span, f"'{b.name}' is bound twice")
                continue
            bound[b.name] = b.span
            kind = target.kinds.get(b.name)
            if kind is DeclKind.PARAM:
                self._check_int_expr(d, b.value)
            elif kind is DeclKind.PORT:
                port_kind = target.ports[b.name].kind
                if subst is not None and port_kind is not ast.PortKind.SHARED:
                    self.diags.error(
                        b.span,
                        f"port mismatch: '{b.name}' is an {port_kind.value} port; a "
                        f"substitution transition binds it to its own "
                        f"{'input' if port_kind is ast.PortKind.IN else 'output'} places",
                    )
                elif not isinstance(b.value, ast.Ref):
                    self.diags.error(b.value.span, f"port '{b.name}' must be bound to a place")
                else:
                    self.place_ref(d, b.value, "port binding")
            else:
                cands = [n for n, k in target.kinds.items() if k in (DeclKind.PARAM, DeclKind.PORT)]
                self.diags.error(
                    b.span,
                    f"port mismatch: subnet {subnet} has no port or parameter "
                    f"'{b.name}'{_suggest(b.name, cands)}",
                )
        for p in target.params.values():
            if p.default is None and p.name not in bound:
                self.diags.error(span, f"missing parameter '{p.name}' of subnet {subnet}")
        if subst is None:
            for port in target.ports.values():
                if port.name not in bound:
                    self.diags.error(
                        span,
                        f"port mismatch: instance of {subnet} does not bind port '{port.name}'",
                    )
            return
        for direction, arcs, word in (
            (ast.PortKind.IN, subst.inputs, "input"),
            (ast.PortKind.OUT, subst.outputs, "output"),
        ):
            ports = target.ports_of_kind(direction)
            if len(ports) != len(arcs):
                names = ", ".join(p.name for p in ports) or "none"
                self.diags.error(
                    span,
                    f"port mismatch: subnet {subnet} has {len(ports)} {direction.value} "
                    f"port(s) ({names}) but substitution transition {subst.name} has "
                    f"{len(arcs)} {word} place(s)",
                )
        for port in target.ports_of_kind(ast.PortKind.SHARED):
            if port.name not in bound:
                self.diags.error(
                    span, f"port mismatch: {subst.name} does not bind shared port '{port.name}'"
                )

    def _check_int_expr(self, d: Definition, top: ast.Expr) -> None:
        for e in _leaves(top):
            if not isinstance(e, ast.Ref):
                continue
            if len(e.parts) > 1 or d.kinds.get(e.parts[0]) is not DeclKind.PARAM:
                kind = d.kinds.get(e.parts[0])
                if kind is None:
                    cands = list(d.params)
                    self.diags.error(
                        e.span, f"undefined parameter '{e.text}'{_suggest(e.text, cands)}"
                    )
                else:
                    self.diags.error(
                        e.span, f"'{e.text}' is {kind.value}; a constant is needed here"
                    )

    def _check_bexpr(self, d: Definition, e: ast.BExpr) -> None:
        if isinstance(e, ast.Cmp):
            self._check_lin(d, e.left)
            self._check_lin(d, e.right)
        elif isinstance(e, ast.BAnd | ast.BOr):
            for i in e.items:
                self._check_bexpr(d, i)
        elif isinstance(e, ast.BNot):
            self._check_bexpr(d, e.item)
        elif isinstance(e, ast.Mutex):
            for r in e.refs:
                self.place_ref(d, r, "property")

    def _check_formula(self, d: Definition, e: ast.TExpr, logic: str) -> None:
        """Names in a ``ctl``/``ltl`` formula, and operators misplaced for its logic."""
        check_logic(e, logic, self.diags)
        for a in atoms(e):
            if isinstance(a, ast.Fireable):
                for r in a.refs:
                    self.transition_ref(d, r)
            elif not isinstance(a, ast.Deadlock | ast.Temporal):
                self._check_bexpr(d, a)

    def transition_ref(self, d: Definition, ref: ast.Ref) -> bool:
        """Check that ``ref`` can name a transition in ``d``; report and return False if not."""
        verdict = self._head_verdict(d, ref, "transition", (DeclKind.TRANSITION, DeclKind.INSTANCE))
        if verdict is not None:
            return verdict
        head = ref.parts[0]
        kind = d.kinds[head]
        if kind is DeclKind.TRANSITION:
            return True
        if kind is DeclKind.INSTANCE:
            self.diags.error(
                ref.span, f"'{head}' is an instance, not a transition (name one of its transitions)"
            )
        else:
            self.diags.error(ref.span, f"'{head}' is {kind.value}, not a transition")
        return False

    def _check_lin(self, d: Definition, top: ast.Expr) -> None:
        for e in _leaves(top):
            if isinstance(e, ast.Ref):
                if len(e.parts) == 1 and d.kinds.get(e.parts[0]) is DeclKind.PARAM:
                    continue
                self.place_ref(d, e, "property")
            elif isinstance(e, ast.Str):
                self.diags.error(e.span, "a string cannot appear in a marking expression")


def _leaves(e: ast.Expr) -> list[ast.Expr]:
    """The numbers, names and strings of an expression, left to right (no recursion:
    expressions can be long).

    >>> from pnl.span import NO_SPAN as S
    >>> [x.value for x in _leaves(ast.BinOp("+", ast.Num(1, S), ast.Neg(ast.Num(2, S), S), S))]
    [1, 2]
    """
    out: list[ast.Expr] = []
    stack = [e]
    while stack:
        x = stack.pop()
        if isinstance(x, ast.BinOp):
            stack.append(x.right)
            stack.append(x.left)
        elif isinstance(x, ast.Neg):
            stack.append(x.operand)
        else:
            out.append(x)
    return out
