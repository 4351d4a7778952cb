"""Read the Model Checking Contest's property files into :class:`~pnl.temporal.Query` lists.

The MCC asks its questions in XML (``property-set`` / ``property`` / ``id`` / ``formula``),
one file per examination: ReachabilityCardinality, ReachabilityFireability, UpperBounds,
CTLCardinality, CTLFireability, LTLCardinality, LTLFireability.  This module reads

* the quantifiers ``all-paths`` / ``exists-path``, the temporal operators ``globally``,
  ``finally``, ``next`` and ``until`` (with ``before`` / ``reach``);
* ``negation``, ``conjunction``, ``disjunction``, ``true``, ``false``, ``deadlock``;
* ``integer-le`` (and TAPAAL's ``integer-lt``/``-ge``/``-gt``/``-eq``/``-ne``) between
  ``tokens-count`` (one or more ``place``, summed) and ``integer-constant``, either side, as one
  linear :class:`~pnl.ir.Compare`;
* ``is-fireable`` (one or more ``transition``: some of them is enabled);
* ``place-bound`` (UpperBounds): a :class:`Query` with ``formula=None``, ``logic="bound"`` and
  ``bound`` the place indices, in file order.

Place and transition names in the file are PNML ids.  :func:`read_properties` maps them
through ``ids`` (PNML id -> name in the Net, as returned by
:func:`pnl.compiler.formats.pnml_read.read_pnml_ids`); without ``ids`` an id must be the node's
name in
the Net, which holds for every net of the contest (their names are their ids).

The logic of a query comes from the examination, named by the file's stem or by the property
id (``…-CTLCardinality-…``): Reachability* -> ``"reachability"`` (the formula must be ``E F p``
or ``A G p`` with ``p`` a state formula), CTL* -> ``"ctl"`` (:func:`~pnl.temporal.is_ctl`),
LTL* -> ``"ltl"`` (``all-paths`` over a quantifier-free path formula; directly nested
``all-paths`` collapse, as ``A A φ`` is ``A φ``), UpperBounds -> ``"bound"``.  A file of no
known examination (e.g. TAPAAL's ``query.xml``) gets its logic from the formula's shape.

The XML is read with :mod:`defusedxml` (no DTDs, entities or external references).  Every
problem — malformed XML, an unknown element, a wrong number of children, a bad integer, an id
that is not in the net, a formula outside its examination's logic — is a
:class:`~pnl.diagnostics.PnlError` located at ``file:line:col``, all of a file at once.

>>> from pnl.compiler.formats.pnml_read import loads_pnml
>>> net = loads_pnml('''<pnml><net id="n"><page id="g"><place id="p"/><place id="q"/>
... <transition id="t"/></page></net></pnml>''')
>>> qs = loads_properties('''<property-set xmlns="http://mcc.lip6.fr/"><property>
... <id>M-ReachabilityCardinality-00</id><formula><exists-path><finally><integer-le>
... <integer-constant>2</integer-constant><tokens-count><place>p</place><place>q</place>
... </tokens-count></integer-le></finally></exists-path></formula></property></property-set>''',
... net)
>>> qs[0].id, qs[0].logic
('M-ReachabilityCardinality-00', 'reachability')
>>> from pnl.temporal import formula_text
>>> formula_text(qs[0].formula, net.place_names, [t.name for t in net.transitions])
'E F p + q >= 2'
"""

from __future__ import annotations

import re
import xml.sax
import xml.sax.handler
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import defusedxml.sax as DSAX
from defusedxml import DefusedXmlException

from pnl.diagnostics import Diagnostic, Diagnostics, PnlError
from pnl.ir import Compare, Net
from pnl.span import Source, Span
from pnl.temporal import (
    FALSE,
    TRUE,
    All,
    And,
    Atom,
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
    Until,
    is_ctl,
    is_ltl,
    reachability,
)

EXAMINATIONS = (
    "ReachabilityCardinality",
    "ReachabilityFireability",
    "UpperBounds",
    "CTLCardinality",
    "CTLFireability",
    "LTLCardinality",
    "LTLFireability",
)

_EXAM_LOGIC = {
    "ReachabilityCardinality": "reachability",
    "ReachabilityFireability": "reachability",
    "UpperBounds": "bound",
    "CTLCardinality": "ctl",
    "CTLFireability": "ctl",
    "LTLCardinality": "ltl",
    "LTLFireability": "ltl",
}

_COMPARE = {
    "integer-le": "<=",
    "integer-lt": "<",
    "integer-ge": ">=",
    "integer-gt": ">",
    "integer-eq": "==",
    "integer-ne": "!=",
}
_FLIP = {"<=": ">=", "<": ">", ">=": "<=", ">": "<", "==": "==", "!=": "!="}
_INT = re.compile(r"^\s*-?\d+\s*$")


# ---------------------------------------------------------------- XML with positions


@dataclass
class _Node:
    """One XML element: local tag name, text, children, and where it starts."""

    tag: str
    line: int
    col: int
    children: list[_Node] = field(default_factory=list)
    text: str = ""


class _Builder(xml.sax.handler.ContentHandler):
    def __init__(self) -> None:
        super().__init__()
        self.stack: list[_Node] = []
        self.root: _Node | None = None
        self._loc: xml.sax.xmlreader.Locator | None = None

    def setDocumentLocator(self, locator: xml.sax.xmlreader.Locator) -> None:  # noqa: N802
        self._loc = locator

    def startElement(self, name: str, attrs: object) -> None:  # noqa: N802
        line = self._loc.getLineNumber() if self._loc else 1
        col = self._loc.getColumnNumber() if self._loc else 0
        node = _Node(name.rsplit(":", 1)[-1], line or 1, (col or 0) + 1)
        if self.stack:
            self.stack[-1].children.append(node)
        else:
            self.root = node
        self.stack.append(node)

    def endElement(self, name: str) -> None:  # noqa: N802
        node = self.stack.pop()
        node.text = node.text.strip()

    def characters(self, content: str) -> None:
        if self.stack:
            self.stack[-1].text += content


def _parse_xml(data: bytes, file: str) -> _Node:
    builder = _Builder()
    try:
        DSAX.parseString(data, builder, forbid_dtd=True)
    except DefusedXmlException as e:
        raise PnlError(
            [Diagnostic(Span(file, 1, 1, 1, 2), f"refused unsafe XML ({type(e).__name__})")]
        ) from e
    except xml.sax.SAXParseException as e:
        line, col = e.getLineNumber() or 1, (e.getColumnNumber() or 0) + 1
        raise PnlError(
            [Diagnostic(Span(file, line, col, line, col + 1), f"malformed XML: {e.getMessage()}")],
            _sources(data, file),
        ) from e
    assert builder.root is not None
    return builder.root


def _sources(data: bytes, file: str) -> dict[str, Source]:
    return {file: Source(file, data.decode("utf-8", errors="replace"))}


# ---------------------------------------------------------------- formulas


class _Reader:
    """Turns the ``<formula>`` trees of one file into formulas, collecting every error."""

    def __init__(self, file: str, net: Net, ids: Mapping[str, str] | None) -> None:
        self.file = file
        self.net = net
        self.ids = ids
        self.diags = Diagnostics()

    def span(self, n: _Node) -> Span:
        return Span(self.file, n.line, n.col, n.line, n.col + 1 + len(n.tag))

    def error(self, n: _Node, msg: str) -> None:
        self.diags.error(self.span(n), msg)

    def arity(self, n: _Node, k: int) -> bool:
        if len(n.children) != k:
            self.error(n, f"<{n.tag}> needs {k} child element(s), has {len(n.children)}")
            return False
        return True

    def one(self, n: _Node) -> Formula:
        return self.formula(n.children[0]) if self.arity(n, 1) else TRUE

    def name(self, n: _Node, kind: str) -> int | None:
        pnml_id = n.text
        name = self.ids.get(pnml_id) if self.ids is not None else pnml_id
        lookup = self.net.place_index if kind == "place" else self.net.transition_index
        try:
            return lookup(name) if name is not None else lookup("\0")
        except KeyError:
            self.error(n, f"unknown {kind} {pnml_id!r} (no such PNML id in {self.net.name})")
            return None

    def names(self, n: _Node, kind: str) -> list[int]:
        out: list[int] = []
        if not n.children:
            self.error(n, f"<{n.tag}> needs at least one <{kind}>")
        for c in n.children:
            if c.tag != kind:
                self.error(c, f"unexpected <{c.tag}> in <{n.tag}> (expected <{kind}>)")
                continue
            i = self.name(c, kind)
            if i is not None:
                out.append(i)
        return out

    def side(self, n: _Node) -> tuple[dict[int, int], int]:
        """A ``tokens-count`` (coefficients per place) or an ``integer-constant``."""
        if n.tag == "tokens-count":
            coefs: dict[int, int] = {}
            for p in self.names(n, "place"):
                coefs[p] = coefs.get(p, 0) + 1
            return coefs, 0
        if n.tag == "integer-constant":
            if not _INT.match(n.text):
                self.error(n, f"<integer-constant> is not an integer: {n.text!r}")
                return {}, 0
            return {}, int(n.text)
        self.error(
            n,
            f"unexpected <{n.tag}> in a comparison (expected <tokens-count> or <integer-constant>)",
        )
        return {}, 0

    def compare(self, n: _Node) -> Formula:
        if not self.arity(n, 2):
            return TRUE
        (lt, lc), (rt, rc) = self.side(n.children[0]), self.side(n.children[1])
        op = _COMPARE[n.tag]
        if not lt and rt:  # `3 <= p` reads better as `p >= 3`
            (lt, lc), (rt, rc), op = (rt, rc), (lt, lc), _FLIP[op]
        coefs = dict(lt)
        for p, c in rt.items():
            coefs[p] = coefs.get(p, 0) - c
        terms = tuple(sorted((p, c) for p, c in coefs.items() if c != 0))
        return Atom(Compare(terms, op, rc - lc))

    def formula(self, n: _Node) -> Formula:
        tag = n.tag
        handler = _HANDLERS.get(tag)
        if handler is not None:
            return handler(self, n)
        if tag in _COMPARE:
            return self.compare(n)
        if tag == "place-bound":
            self.error(n, "<place-bound> must be the whole formula of an UpperBounds property")
        else:
            self.error(n, f"unknown element <{tag}> in a formula")
        return TRUE


def _until(r: _Reader, n: _Node) -> Formula:
    parts: dict[str, Formula] = {}
    for c in n.children:
        if c.tag not in ("before", "reach") or c.tag in parts:
            r.error(c, f"unexpected <{c.tag}> in <until> (expected one <before> and one <reach>)")
            continue
        parts[c.tag] = r.one(c)
    if set(parts) != {"before", "reach"}:
        if len(parts) == len(n.children):
            r.error(n, "<until> needs a <before> and a <reach>")
        return TRUE
    return Until(parts["before"], parts["reach"])


def _nary(make: Callable[[tuple[Formula, ...]], Formula]) -> Callable[[_Reader, _Node], Formula]:
    def build(r: _Reader, n: _Node) -> Formula:
        if not n.children:
            r.error(n, f"<{n.tag}> needs at least one child element")
        return make(tuple(r.formula(c) for c in n.children))

    return build


def _unary(make: Callable[[Formula], Formula]) -> Callable[[_Reader, _Node], Formula]:
    return lambda r, n: make(r.one(n))


def _leaf(value: Formula) -> Callable[[_Reader, _Node], Formula]:
    def build(r: _Reader, n: _Node) -> Formula:
        if n.children:
            r.error(n.children[0], f"<{n.tag}> takes no child elements")
        return value

    return build


_HANDLERS: dict[str, Callable[[_Reader, _Node], Formula]] = {
    "all-paths": _unary(All),
    "exists-path": _unary(Exists),
    "globally": _unary(Globally),
    "finally": _unary(Finally),
    "next": _unary(Next),
    "until": _until,
    "negation": _unary(Not),
    "conjunction": _nary(And),
    "disjunction": _nary(Or),
    "is-fireable": lambda r, n: Fireable(tuple(sorted(set(r.names(n, "transition"))))),
    "deadlock": _leaf(Deadlock()),
    "true": _leaf(TRUE),
    "false": _leaf(FALSE),
}


# ---------------------------------------------------------------- properties


def examination(path: str | Path, property_id: str = "") -> str | None:
    """The MCC examination a property file answers: its stem, else named in the id.

    >>> examination("mcc/Kanban-PT-00005/CTLCardinality.xml")
    'CTLCardinality'
    >>> examination("query.xml", "Kanban-PT-00005-LTLFireability-03")
    'LTLFireability'
    >>> examination("query.xml", "FMS2.TRUE-1") is None
    True
    """
    stem = Path(path).stem
    if stem in _EXAM_LOGIC:
        return stem
    for exam in EXAMINATIONS:
        if f"-{exam}-" in property_id:
            return exam
    return None


def _collapse_all(f: Formula) -> Formula:
    while isinstance(f, All) and isinstance(f.path, All):
        f = f.path
    return f


def _logic(r: _Reader, n: _Node, f: Formula, exam: str | None) -> str | None:
    """The logic of formula ``f`` (read from ``n``) for ``exam``; an error if it does not fit."""
    want = _EXAM_LOGIC.get(exam or "")
    if want == "reachability" or (want is None and reachability(f) is not None):
        if reachability(f) is None:
            r.error(n, f"a {exam} formula must be E F or A G of a state formula")
            return None
        return "reachability"
    if want == "ctl" or (want is None and is_ctl(f)):
        if not is_ctl(f):
            r.error(n, "not a CTL formula (every temporal operator needs a path quantifier)")
            return None
        return "ctl"
    if want == "ltl" or want is None:
        if not is_ltl(f):
            r.error(n, "not an LTL formula (one <all-paths> over a formula without quantifiers)")
            return None
        return "ltl"
    r.error(n, f"an {exam} property needs a <place-bound> formula")
    return None


def _property(r: _Reader, p: _Node, exam_of_file: str | None) -> Query | None:
    ids = [c for c in p.children if c.tag == "id"]
    forms = [c for c in p.children if c.tag == "formula"]
    for c in p.children:
        if c.tag not in ("id", "description", "formula"):
            r.error(c, f"unknown element <{c.tag}> in <property>")
    if len(ids) != 1 or not ids[0].text or len(forms) != 1:
        r.error(p, "a <property> needs one non-empty <id> and one <formula>")
        return None
    pid = ids[0].text
    exam = exam_of_file or examination("", pid)
    form = forms[0]
    if not r.arity(form, 1):
        return None
    top = form.children[0]
    origin = r.span(p)
    if top.tag == "place-bound":
        if exam is not None and _EXAM_LOGIC[exam] != "bound":
            r.error(top, f"<place-bound> in a {exam} property")
        return Query(pid, None, "bound", tuple(r.names(top, "place")), origin)
    if exam == "UpperBounds":
        r.error(top, "an UpperBounds property needs a <place-bound> formula")
        return None
    before = len(r.diags.items)
    f = _collapse_all(r.formula(top))
    if len(r.diags.items) > before:
        return None
    logic = _logic(r, top, f, exam)
    return None if logic is None else Query(pid, f, logic, None, origin)


def loads_properties(
    data: str | bytes,
    net: Net,
    ids: Mapping[str, str] | None = None,
    file: str = "<properties>",
) -> list[Query]:
    """The queries of an MCC property-set given as text (see :func:`read_properties`)."""
    raw = data.encode() if isinstance(data, str) else data
    root = _parse_xml(raw, file)
    r = _Reader(file, net, ids)
    if root.tag != "property-set":
        r.error(root, f"not an MCC property file: the root is <{root.tag}>, not <property-set>")
        r.diags.sources = _sources(raw, file)
        r.diags.raise_if_errors()
    exam = examination(file)
    out: list[Query] = []
    seen: set[str] = set()
    for p in root.children:
        if p.tag != "property":
            r.error(p, f"unknown element <{p.tag}> in <property-set>")
            continue
        q = _property(r, p, exam)
        if q is not None:
            if q.id in seen:
                r.error(p, f"duplicate property id {q.id!r}")
            seen.add(q.id)
            out.append(q)
    if r.diags:
        r.diags.sources = _sources(raw, file)  # the line index only when it is needed
        r.diags.raise_if_errors()
    return out


def read_properties(
    path: str | Path, net: Net, ids: Mapping[str, str] | None = None
) -> list[Query]:
    """The queries of the MCC property file at ``path``, in file order, asked of ``net``.

    ``ids`` maps PNML ids to the Net's names (from
    :func:`pnl.compiler.formats.pnml_read.read_pnml_ids`); ``None`` means an id is the name.  Raises
    :class:`~pnl.diagnostics.PnlError` (located, all errors of the file) on bad input.
    """
    file = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise PnlError([Diagnostic(Span(file, 0, 0, 0, 0), f"cannot read: {e.strerror}")]) from e
    return loads_properties(data, net, ids, file)


_LABEL = re.compile(r"^(?P<model>.+)-(?P<exam>" + "|".join(EXAMINATIONS) + r")-(?:\d{4}-)?\d+$")


def oracle_labels(queries: Sequence[Query]) -> list[tuple[str, Query]]:
    """Each query with the name the contest's answer files give it, in that order.

    ``FORMULA <Model>-<Exam>-NN`` answers the query that comes NN-th (from 00) when the ids are
    sorted as strings, so ``…-2023-12`` … ``-2023-15`` come before ``…-2025-00`` (the corpus
    README, "How the published figures count").  Raises ``ValueError`` on an id that does not
    end in ``-<Examination>-NN`` or ``-<Examination>-YYYY-NN``.

    >>> qs = [Query(f"M-CTLCardinality-{y}-{n:02d}", None, "ctl") for y, n in
    ...       [(2025, 0), (2025, 1), (2023, 2)]]
    >>> [(label, q.id) for label, q in oracle_labels(qs)]  # doctest: +NORMALIZE_WHITESPACE
    [('M-CTLCardinality-00', 'M-CTLCardinality-2023-02'),
     ('M-CTLCardinality-01', 'M-CTLCardinality-2025-00'),
     ('M-CTLCardinality-02', 'M-CTLCardinality-2025-01')]
    """
    out: list[tuple[str, Query]] = []
    for k, q in enumerate(sorted(queries, key=lambda q: q.id)):
        m = _LABEL.match(q.id)
        if m is None:
            raise ValueError(f"property id {q.id!r} does not name an MCC examination")
        out.append((f"{m['model']}-{m['exam']}-{k:02d}", q))
    return out


def read_labelled_properties(
    path: str | Path, net: Net, ids: Mapping[str, str] | None = None
) -> list[tuple[str, Query]]:
    """:func:`read_properties` then :func:`oracle_labels`: (oracle label, query) pairs."""
    return oracle_labels(read_properties(path, net, ids))


__all__ = [
    "EXAMINATIONS",
    "examination",
    "loads_properties",
    "oracle_labels",
    "read_labelled_properties",
    "read_properties",
]
