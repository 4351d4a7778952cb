"""A model's questions as an MCC property file (the Model Checking Contest's XML format).

:func:`write_mcc_properties` writes one ``<property>`` per model property, with the property's
qualified name as ``<id>``, about the net :func:`pnl.compiler.formats.pnml_write.write_pnml` writes
(places are referred to by their PNML ids ``p0``, ``p1``, ... of that file):

* ``invariant P`` and ``bound`` (``sum <= k``): ``A G P``;
* ``reachable P``: ``E F P``;
* ``ctl`` and ``ltl`` formulas (:mod:`pnl.temporal`) as they are, ``R`` and ``W`` rewritten
  with ``U``, ``G`` and negation (MCC has neither); ``is-fireable`` names the transition that
  fires the model's (``T``, or ``T:start`` in the timed abstraction);
* the deadlock question (the model's ``deadlock_free`` properties, or one with id
  ``deadlock_free`` when the model declares none): ``A G not (deadlock and not F1 and ...)``
  over the declared final markings ``F1, ...``.  MCC's ``deadlock`` is a marking where no
  transition of the file is enabled (host moves included), which is pnl's dead marking.

Atoms use only ``integer-le`` over ``tokens-count`` (a place repeated for a coefficient > 1)
and ``integer-constant``, the subset every MCC tool reads.  A comparison with places on both
sides *and* a constant needs arithmetic this subset lacks: such a property is not written and
is returned in the ``skipped`` list instead.

>>> from pnl.build import NetBuilder
>>> from pnl.ir import Compare, Property, PropertyKind
>>> from pnl.span import NO_SPAN
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> b.properties.append(Property("one", PropertyKind.INVARIANT,
...                              Compare(((0, 1), (1, 1)), "<=", 1), NO_SPAN))
>>> xml, ids, skipped = write_mcc_properties(b.build())
>>> ids, skipped
(['one', 'deadlock_free'], [])
>>> "<tokens-count>" in xml and "<deadlock />" in xml
True
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence

from pnl import temporal as T
from pnl.compiler.analysis.abstraction import StepKind, abstract
from pnl.ir import And, BoolConst, Compare, Net, Or, Predicate, PropertyKind, predicate_text

MCC_NS = "http://mcc.lip6.fr/"


class _Unsupported(Exception):
    pass


def _const(k: int) -> ET.Element:
    el = ET.Element("integer-constant")
    el.text = str(k)
    return el


def _count(terms: list[tuple[int, int]]) -> ET.Element:
    el = ET.Element("tokens-count")
    for p, c in terms:
        for _ in range(c):
            ET.SubElement(el, "place").text = f"p{p}"
    return el


def _le(a: ET.Element, b: ET.Element) -> ET.Element:
    el = ET.Element("integer-le")
    el.extend([a, b])
    return el


def _not(x: ET.Element) -> ET.Element:
    el = ET.Element("negation")
    el.append(x)
    return el


def _nary(tag: str, items: list[ET.Element]) -> ET.Element:
    if len(items) == 1:
        return items[0]
    el = ET.Element(tag)
    el.extend(items)
    return el


def _bool(v: bool) -> ET.Element:
    t = _le(_const(0), _const(0))
    return t if v else _not(t)


def _compare(c: Compare) -> ET.Element:
    pos = [(p, k) for p, k in c.terms if k > 0]
    neg = [(p, -k) for p, k in c.terms if k < 0]
    k = c.const
    if neg and pos and k != 0:
        raise _Unsupported("places on both sides of a comparison with a constant")
    if not pos and not neg:
        return _bool(
            {"<=": 0 <= k, "<": 0 < k, ">=": 0 >= k, ">": 0 > k, "==": k == 0, "!=": k != 0}[c.op]
        )
    if not pos:  # -R op k  <=>  R op' -k
        flip = {"<=": ">=", "<": ">", ">=": "<=", ">": "<", "==": "==", "!=": "!="}
        return _compare(Compare(tuple((p, w) for p, w in neg), flip[c.op], -k))

    def lhs() -> ET.Element:
        return _count(pos)

    if neg:  # L op R

        def rhs() -> ET.Element:
            return _count(neg)

        le, ge = _le(lhs(), rhs()), _le(rhs(), lhs())
        lt, gt = _not(_le(rhs(), lhs())), _not(_le(lhs(), rhs()))
    else:  # L op k with k a constant
        if k < 0:
            return _bool(c.op in (">=", ">", "!="))
        le, ge = _le(lhs(), _const(k)), _le(_const(k), lhs())
        lt = _le(lhs(), _const(k - 1)) if k > 0 else _bool(False)
        gt = _le(_const(k + 1), lhs())
    if c.op == "<=":
        return le
    if c.op == ">=":
        return ge
    if c.op == "<":
        return lt
    if c.op == ">":
        return gt
    eq = _nary("conjunction", [le, ge])
    return eq if c.op == "==" else _not(eq)


def _pred(p: Predicate) -> ET.Element:
    if isinstance(p, Compare):
        return _compare(p)
    if isinstance(p, BoolConst):
        return _bool(p.value)
    if isinstance(p, And):
        return _nary("conjunction", [_pred(i) for i in p.items]) if p.items else _bool(True)
    if isinstance(p, Or):
        return _nary("disjunction", [_pred(i) for i in p.items]) if p.items else _bool(False)
    return _not(_pred(p.item))


def _formula(f: T.Formula, tmap: Sequence[int]) -> ET.Element:
    """A temporal formula (:mod:`pnl.temporal`); ``tmap`` maps a model transition to the PNML
    index of the transition that fires it (``T`` or ``T:start``)."""

    def go(g: T.Formula) -> ET.Element:
        if isinstance(g, T.Atom):
            return _pred(g.pred)
        if isinstance(g, T.Const):
            return _bool(g.value)
        if isinstance(g, T.Deadlock):
            return ET.Element("deadlock")
        if isinstance(g, T.Fireable):
            el = ET.Element("is-fireable")
            for t in g.transitions:
                ET.SubElement(el, "transition").text = f"t{tmap[t]}"
            return el
        if isinstance(g, T.Not):
            return _not(go(g.item))
        if isinstance(g, T.And):
            return _nary("conjunction", [go(i) for i in g.items]) if g.items else _bool(True)
        if isinstance(g, T.Or):
            return _nary("disjunction", [go(i) for i in g.items]) if g.items else _bool(False)
        if isinstance(g, T.Next | T.Finally | T.Globally):
            tag = {T.Next: "next", T.Finally: "finally", T.Globally: "globally"}[type(g)]
            el = ET.Element(tag)
            el.append(go(g.item))
            return el
        if isinstance(g, T.Until):
            el = ET.Element("until")
            ET.SubElement(el, "before").append(go(g.left))
            ET.SubElement(el, "reach").append(go(g.right))
            return el
        if isinstance(g, T.All | T.Exists):
            p, exists = g.path, isinstance(g, T.Exists)
            # MCC has no R and W: rewrite them under their quantifier (valid in CTL and LTL)
            if isinstance(p, T.Release):  # A[a R b] = not E[not a U not b], and dually
                u = T.Until(T.Not(p.left), T.Not(p.right))
                return go(T.Not(T.All(u) if exists else T.Exists(u)))
            if isinstance(p, T.WeakUntil):
                if exists:  # E[a W b] = E[a U b] or E G a
                    return go(
                        T.Or((T.Exists(T.Until(p.left, p.right)), T.Exists(T.Globally(p.left))))
                    )
                bad = T.Until(T.Not(p.right), T.And((T.Not(p.left), T.Not(p.right))))
                return go(T.Not(T.Exists(bad)))  # A[a W b] = not E[not b U (not a and not b)]
            el = ET.Element("exists-path" if exists else "all-paths")
            el.append(go(p))
            return el
        if isinstance(g, T.Release):  # inside an LTL path formula
            return go(T.Not(T.Until(T.Not(g.left), T.Not(g.right))))
        assert isinstance(g, T.WeakUntil)
        return go(T.Or((T.Until(g.left, g.right), T.Globally(g.left))))

    return go(f)


def _path(quant: str, temporal: str, body: ET.Element) -> ET.Element:
    q = ET.Element(quant)
    ET.SubElement(q, temporal).append(body)
    return q


def write_mcc_properties(
    net: Net, timed_abstraction: bool = False
) -> tuple[str, list[str], list[str]]:
    """``(xml, ids written, properties not written with the reason)``."""
    names = net.place_names
    root = ET.Element("property-set", xmlns=MCC_NS)
    ids: list[str] = []
    skipped: list[str] = []

    def add(pid: str, desc: str, formula: ET.Element) -> None:
        el = ET.SubElement(root, "property")
        ET.SubElement(el, "id").text = pid
        ET.SubElement(el, "description").text = desc
        ET.SubElement(el, "formula").append(formula)
        ids.append(pid)

    def deadlock() -> ET.Element:
        finals = [_not(_pred(f.predicate)) for f in net.finals]
        return _path(
            "all-paths", "globally", _not(_nary("conjunction", [ET.Element("deadlock")] + finals))
        )

    semantics = "timed abstraction" if timed_abstraction else "untimed net"
    a = abstract(net, untimed=not timed_abstraction)
    tmap = [0] * len(net.transitions)
    for i in reversed(range(len(a.net.transitions))):
        if a.kinds[i] in (StepKind.FIRE, StepKind.START):
            tmap[a.source[i]] = i
    saw_deadlock = False
    for prop in net.properties:
        if prop.kind is PropertyKind.DEADLOCK_FREE:
            saw_deadlock = True
            fin = ", ".join(f.name for f in net.finals) or "none"
            add(prop.name, f"deadlock_free ({semantics}; accepted finals: {fin})", deadlock())
            continue
        if prop.kind in (PropertyKind.CTL, PropertyKind.LTL):
            assert prop.formula is not None
            tnames = [t.name for t in net.transitions]
            text = T.formula_text(prop.formula, names, tnames)
            try:
                add(prop.name, f"{prop.kind.value} {text}", _formula(prop.formula, tmap))
            except _Unsupported as e:
                skipped.append(f"property {prop.name} ({prop.kind.value} {text}): {e}")
            continue
        assert prop.predicate is not None
        text = predicate_text(prop.predicate, names)
        try:
            body = _pred(prop.predicate)
        except _Unsupported as e:
            skipped.append(f"property {prop.name} ({prop.kind.value} {text}): {e}")
            continue
        if prop.kind is PropertyKind.REACHABLE:
            add(prop.name, f"reachable {text}", _path("exists-path", "finally", body))
        else:
            add(prop.name, f"{prop.kind.value} {text}", _path("all-paths", "globally", body))
    if not saw_deadlock:
        pid = "deadlock_free"
        taken = {p.name for p in net.properties}
        while pid in taken:
            pid += "_"
        fin = ", ".join(f.name for f in net.finals) or "none"
        add(pid, f"deadlock_free ({semantics}; accepted finals: {fin})", deadlock())
    ET.indent(root)
    xml = '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode")
    return xml + "\n", ids, skipped
