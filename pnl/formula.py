"""Temporal formulas from text: the checks and the translation shared by ``.pnl`` properties
(``property NAME: ctl ...;``) and queries given as text (:func:`parse_query`).

The parser (:func:`pnl.parser.parse_formula`, the grammar's ``query`` start symbol) gives an
AST (:class:`pnl.ast.Temporal` and the marking atoms); this module

* checks the logic on the AST, so that a misplaced operator is reported at its own text
  (:func:`check_logic`): in CTL every ``X F G U R W`` stands directly under ``A`` or ``E``
  and every ``A``/``E`` directly over one of them; in LTL no quantifier appears except one
  leading ``A`` (implicit when absent);
* translates the AST into a :class:`pnl.temporal.Formula` (:func:`to_formula`), given how
  to turn marking atoms into :mod:`pnl.ir` predicates and names into transition indices
  (the elaborator resolves them in a subnet's scope, :func:`parse_query` in a flat net).

``p -> q`` becomes ``not p or q``, ``p <-> q`` becomes ``(p and q) or (not p and not q)``,
``AG p`` becomes ``A G p`` (each two-letter form is its two operators).

>>> from pnl.ir import BoolConst, Compare, Net
>>> from pnl.build import NetBuilder
>>> b = NetBuilder("N")
>>> _ = b.place("idle", 1), b.place("busy", 0)
>>> _ = b.transition("WORK", {"idle": 1}, {"busy": 1})
>>> net = b.build()
>>> q = parse_query("AG EF idle == 1", net)
>>> q.logic, q.id
('ctl', 'AG EF idle == 1')
>>> q = parse_query("G (busy > 0 -> F fireable(WORK))", net)
>>> q.logic, formula_text(q.formula, net.place_names, ["WORK"])
('ltl', 'A G (not busy > 0 or F fireable(WORK))')
"""

from __future__ import annotations

import difflib
from collections.abc import Callable

from pnl import ast
from pnl.diagnostics import Diagnostics
from pnl.ir import BoolConst, Compare, Net, Predicate, Property, PropertyKind
from pnl.parser import parse_formula
from pnl.span import Source, Span
from pnl.temporal import (
    All,
    And,
    Atom,
    Const,
    Deadlock,
    Exists,
    Finally,
    Fireable,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Query,
    Release,
    Until,
    WeakUntil,
    formula_text,
    is_ctl,
    is_ltl,
)

TEMPORAL_OPS = frozenset("XFGURW")
QUANTIFIERS = frozenset("AE")
LOGICS = ("ctl", "ltl")

MarkingAtom = ast.Cmp | ast.BConst | ast.Mutex  # atoms that are pnl.ir predicates


# ---------------------------------------------------------------- walking the AST


def atoms(e: ast.TExpr) -> list[ast.TExpr]:
    """The marking atoms and ``fireable``/``deadlock`` atoms of ``e``, left to right."""
    if isinstance(e, ast.Temporal):
        return [a for x in e.args for a in atoms(x)]
    return [e]


def check_logic(e: ast.TExpr, logic: str, diags: Diagnostics) -> None:
    """Report (into ``diags``) every operator that is misplaced for ``logic`` (ctl or ltl)."""
    if logic == "ctl":
        _check_ctl(e, False, diags)
        return
    body = e.args[0] if isinstance(e, ast.Temporal) and e.op == "A" else e
    for q in _quantifiers(body):
        diags.error(
            q.op_span,
            f"path quantifier '{q.op}' inside an LTL formula (only one leading 'A' is allowed; "
            "write the property as ctl)",
        )


def _quantifiers(e: ast.TExpr) -> list[ast.Temporal]:
    if not isinstance(e, ast.Temporal):
        return []
    here = [e] if e.op in QUANTIFIERS else []
    return here + [q for x in e.args for q in _quantifiers(x)]


def _check_ctl(e: ast.TExpr, under_quant: bool, diags: Diagnostics) -> None:
    if not isinstance(e, ast.Temporal):
        return
    if e.op in QUANTIFIERS:
        inner = e.args[0]
        if under_quant:
            diags.error(e.op_span, f"'{e.op}' right after a path quantifier (not CTL)")
        if not (isinstance(inner, ast.Temporal) and inner.op in TEMPORAL_OPS):
            diags.error(
                e.op_span,
                f"'{e.op}' must be followed by a temporal operator (X, F, G, [.. U ..], "
                "[.. R ..], [.. W ..]) in CTL",
            )
            _check_ctl(inner, False, diags)
            return
        _check_ctl(inner, True, diags)
        return
    if e.op in TEMPORAL_OPS:
        if not under_quant:
            diags.error(
                e.op_span,
                f"temporal operator '{e.op}' without a path quantifier: CTL needs "
                f"A {e.op} or E {e.op} (or write the property as ltl)",
            )
    elif under_quant:
        diags.error(e.op_span, f"'{e.op}' right after a path quantifier (not CTL)")
    for x in e.args:
        _check_ctl(x, False, diags)


# ---------------------------------------------------------------- AST -> formula


def mutex_predicate(e: ast.Mutex, place: Callable[[ast.Ref], int | None]) -> Compare | None:
    """``mutex(a, b, ...)`` as ``a + b + ... <= 1`` over the place indices ``place`` gives
    its names (a place named twice counts twice); ``None`` if a name failed (``place``
    reports it; every name is looked up).

    >>> from pnl.span import NO_SPAN as S
    >>> refs = tuple(ast.Ref((n,), S) for n in "bab")
    >>> mutex_predicate(ast.Mutex(refs, S), lambda r: "ab".index(r.text))
    Compare(terms=((0, 1), (1, 2)), op='<=', const=1)
    """
    ixs = [place(r) for r in e.refs]
    terms: dict[int, int] = {}
    for i in ixs:
        if i is None:
            return None
        terms[i] = terms.get(i, 0) + 1
    return Compare(tuple(sorted(terms.items())), "<=", 1)


def to_formula(
    e: ast.TExpr,
    atom: Callable[[MarkingAtom], Predicate | None],
    transition: Callable[[ast.Ref], int | None],
) -> Formula | None:
    """The formula of ``e``; ``None`` if an atom or a name failed (already reported)."""
    if isinstance(e, ast.Deadlock):
        return Deadlock()
    if isinstance(e, ast.Fireable):
        ixs = [transition(r) for r in e.refs]
        if any(i is None for i in ixs):
            return None
        return Fireable(tuple(sorted({i for i in ixs if i is not None})))
    if not isinstance(e, ast.Temporal):
        pred = atom(e)
        if pred is None:
            return None
        if isinstance(pred, BoolConst):
            return Const(pred.value)
        return Atom(pred)
    args = [to_formula(x, atom, transition) for x in e.args]
    if any(a is None for a in args):
        return None
    a = [x for x in args if x is not None]
    return _BUILD[e.op](a)


_BUILD: dict[str, Callable[[list[Formula]], Formula]] = {
    "not": lambda a: Not(a[0]),
    "and": lambda a: And(tuple(a)),
    "or": lambda a: Or(tuple(a)),
    "->": lambda a: Or((Not(a[0]), a[1])),
    "<->": lambda a: Or((And((a[0], a[1])), And((Not(a[0]), Not(a[1]))))),
    "A": lambda a: All(a[0]),
    "E": lambda a: Exists(a[0]),
    "X": lambda a: Next(a[0]),
    "F": lambda a: Finally(a[0]),
    "G": lambda a: Globally(a[0]),
    "U": lambda a: Until(a[0], a[1]),
    "R": lambda a: Release(a[0], a[1]),
    "W": lambda a: WeakUntil(a[0], a[1]),
}


def with_logic(f: Formula, logic: str) -> Formula:
    """An LTL formula gets its implicit leading ``A``; a CTL formula stays as it is."""
    if logic == "ltl" and not isinstance(f, All):
        return All(f)
    return f


def infer_logic(e: ast.TExpr) -> str:
    """``"ctl"`` if ``e`` is CTL (a state formula included), else ``"ltl"`` if it has no path
    quantifier besides a leading ``A``, else ``"ctl"`` (whose errors then say what is wrong)."""
    probe = Diagnostics()
    check_logic(e, "ctl", probe)
    if not probe:
        return "ctl"
    body = e.args[0] if isinstance(e, ast.Temporal) and e.op == "A" else e
    return "ctl" if _quantifiers(body) else "ltl"


# ---------------------------------------------------------------- flat nets (queries)


class _FlatNames:
    """Names of a flat net, as ``--query`` text writes them (qualified: ``arm1.motion.X``)."""

    def __init__(self, net: Net, diags: Diagnostics) -> None:
        self.net = net
        self.diags = diags

    def _unknown(self, ref: ast.Ref, what: str, names: list[str]) -> None:
        close = difflib.get_close_matches(ref.text, names, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        self.diags.error(ref.span, f"unknown {what} '{ref.text}' in net {self.net.name}{hint}")

    def place(self, ref: ast.Ref) -> int | None:
        try:
            return self.net.place_index(ref.text)
        except KeyError:
            self._unknown(ref, "place", list(self.net.place_names))
            return None

    def transition(self, ref: ast.Ref) -> int | None:
        try:
            return self.net.transition_index(ref.text)
        except KeyError:
            self._unknown(ref, "transition", [t.name for t in self.net.transitions])
            return None

    def linear(self, e: ast.Expr) -> tuple[dict[int, int], int] | None:
        """``e`` as (coefficient per place, constant); ``None`` after reporting."""
        if isinstance(e, ast.Num):
            if isinstance(e.value, int):
                return {}, e.value
            self.diags.error(e.span, "marking expressions use integers only")
            return None
        if isinstance(e, ast.Str):  # a quoted name: "P-wait_0_1"
            e = ast.Ref((e.value,), e.span)
        if isinstance(e, ast.Ref):
            ix = self.place(e)
            return None if ix is None else ({ix: 1}, 0)
        if isinstance(e, ast.Neg):
            inner = self.linear(e.operand)
            return None if inner is None else _scaled(inner, -1)
        left, right = self.linear(e.left), self.linear(e.right)
        if left is None or right is None:
            return None
        if e.op in "+-":
            return _plus(left, _scaled(right, 1 if e.op == "+" else -1))
        if e.op == "*" and not left[0]:
            return _scaled(right, left[1])
        if e.op == "*" and not right[0]:
            return _scaled(left, right[1])
        self.diags.error(
            e.span, "marking expressions must be linear: multiply places by constants only"
        )
        return None

    def atom(self, e: MarkingAtom) -> Predicate | None:
        if isinstance(e, ast.BConst):
            return BoolConst(e.value)
        if isinstance(e, ast.Mutex):
            return mutex_predicate(e, self.place)
        left, right = self.linear(e.left), self.linear(e.right)
        if left is None or right is None:
            return None
        coefs, const = _plus(left, _scaled(right, -1))
        return Compare(tuple(sorted((p, c) for p, c in coefs.items() if c)), e.op, -const)


def _scaled(lin: tuple[dict[int, int], int], k: int) -> tuple[dict[int, int], int]:
    return {p: c * k for p, c in lin[0].items()}, lin[1] * k


def _plus(
    a: tuple[dict[int, int], int], b: tuple[dict[int, int], int]
) -> tuple[dict[int, int], int]:
    terms = dict(a[0])
    for p, c in b[0].items():
        terms[p] = terms.get(p, 0) + c
    return terms, a[1] + b[1]


_PROPERTY_LOGIC = {
    PropertyKind.CTL: "ctl",
    PropertyKind.LTL: "ltl",
    PropertyKind.INVARIANT: "reachability",
    PropertyKind.REACHABLE: "reachability",
    PropertyKind.BOUND: "reachability",
    PropertyKind.DEADLOCK_FREE: "reachability",
}


def property_query(prop: Property) -> Query:
    """A model's property as a :class:`~pnl.temporal.Query` (id: its qualified name).

    The four old forms are ``A G p`` / ``E F p`` of a state formula (logic
    ``"reachability"``); ``ctl`` and ``ltl`` properties keep their logic.  A property built
    by hand without its formula gets the one its kind and predicate give (``deadlock_free``:
    ``A G not deadlock``, as without declared finals).  Raises ``ValueError`` for a ``ctl`` or
    ``ltl`` property without a formula.

    >>> import pnl
    >>> net = pnl.loads("net N { place a = 1; property s: invariant a <= 1; }")
    >>> q = property_query(net.properties[0])
    >>> q.id, q.logic, formula_text(q.formula, net.place_names, [])
    ('s', 'reachability', 'A G a <= 1')
    """
    formula = prop.formula
    if formula is None:
        if prop.kind is PropertyKind.DEADLOCK_FREE:
            formula = All(Globally(Not(Deadlock())))
        elif prop.predicate is not None and prop.kind is PropertyKind.REACHABLE:
            formula = Exists(Finally(Atom(prop.predicate)))
        elif prop.predicate is not None and prop.kind in (
            PropertyKind.INVARIANT,
            PropertyKind.BOUND,
        ):
            formula = All(Globally(Atom(prop.predicate)))
        else:
            raise ValueError(f"property {prop.name} has no formula")
    return Query(prop.name, formula, _PROPERTY_LOGIC[prop.kind], None, prop.origin)


def formula_from_text(text: str, net: Net, *, source_name: str = "<formula>") -> Formula:
    """The formula written in ``text`` over the flat ``net``, of any shape (no logic is
    checked; :func:`parse_query` checks one).  The inverse of
    :func:`~pnl.temporal.formula_text` on the trees the parser builds.

    >>> from pnl.build import NetBuilder
    >>> b = NetBuilder("N")
    >>> _ = b.place("F", 1)
    >>> net = b.build()
    >>> f = formula_from_text("F F > 0 and G (F > 0)", net)
    >>> formula_text(f, ["F"], [])
    'F F > 0 and G F > 0'
    """
    source = Source(source_name, text)
    e = parse_formula(source)
    diags = Diagnostics({source_name: source})
    names = _FlatNames(net, diags)
    f = to_formula(e, names.atom, names.transition)
    diags.raise_if_errors()
    assert f is not None
    return f


def parse_query(
    text: str,
    net: Net,
    *,
    logic: str | None = None,
    source_name: str = "--query",
    query_id: str | None = None,
) -> Query:
    """One formula given as text (``pnlc verify --query``), asked of the flat ``net``.

    Names are the net's qualified names (``arm1.motion.X``).  ``logic`` ``"ctl"`` or
    ``"ltl"`` demands that logic (LTL: an implicit leading ``A``); ``None`` takes CTL when
    the formula is CTL (a state formula included), else LTL when it has no path quantifier
    but a leading ``A``.  The query's id is ``query_id``, else the text.  Raises
    :class:`~pnl.diagnostics.PnlError` located in ``text`` (``--query:1:7: error: ...``,
    with a caret) on a syntax error, an unknown name, a non-linear expression or an operator
    misplaced for the logic; all of them at once after the syntax.
    """
    if logic is not None and logic not in LOGICS:
        raise ValueError(f"logic must be one of {LOGICS}, not {logic!r}")
    source = Source(source_name, text)
    e = parse_formula(source)
    diags = Diagnostics({source_name: source})
    check_logic(e, logic or infer_logic(e), diags)
    logic = logic or infer_logic(e)
    names = _FlatNames(net, diags)
    f = to_formula(e, names.atom, names.transition)
    diags.raise_if_errors()
    assert f is not None
    f = with_logic(f, logic)
    assert is_ctl(f) if logic == "ctl" else is_ltl(f)
    span = Span(source_name, 1, 1, *source.position(len(text)))
    return Query(query_id if query_id is not None else text, f, logic, None, span)


__all__ = [
    "LOGICS",
    "atoms",
    "check_logic",
    "formula_from_text",
    "formula_text",
    "infer_logic",
    "mutex_predicate",
    "parse_query",
    "property_query",
    "to_formula",
    "with_logic",
]
