"""Read P/T nets from PNML (ISO/IEC 15909-2) into a :class:`~pnl.ir.Net`.

Reads places (name, initial marking), transitions, arcs (inscription = weight), flattening
every ``<page>`` (nested pages and reference nodes included) of the first ``<net>``.
Inhibitor arcs are recognised in the dialects real tools write:

* TAPAAL / ISO-style: ``<arc ... type="inhibitor">`` (also ``"read"``/``"test"`` arcs);
* PIPE: ``<type value="inhibitor"/>`` child, values written ``Default,2``;
* ProM / pm4py: ``<arctype><text>inhibitor</text></arctype>`` (also ``reset``: rejected);
* SNAKES: ``<inscription><text>...</text></inscription>`` with ``<type>inhibitor</type>``
  or a ``<toolspecific>`` marker ``inhibitor``.

The XML is parsed with :mod:`defusedxml`, which refuses entity expansion (billion laughs)
and external entities.  Problems are reported as :class:`~pnl.diagnostics.PnlError` naming
the file and, where known, the line.  Names: the ``<name><text>`` of a node if it is unique,
else its id; the net keeps a map from names back to PNML ids (:func:`read_pnml_ids`).

``<toolspecific tool="pnl">`` data restores capacities, host roles, timing and priorities.  In
a file ``pnlc export`` wrote (the net carries ``<toolspecific tool="pnl" version="2">``) the
structural encoding of :mod:`pnl.compiler.formats.pnml_encode` is undone: complement places and the
``pnl:never`` place go with their arcs, capacity-check inhibitor arcs and host-move
transitions go, and a read-arc pair becomes the pnl arcs it stands for.

>>> net = loads_pnml('''<pnml><net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet">
... <page id="g"><place id="p"><initialMarking><text>2</text></initialMarking></place>
... <transition id="t"/><arc id="a" source="p" target="t"><inscription><text>2</text>
... </inscription></arc></page></net></pnml>''')
>>> net.initial_marking(), net.transitions[0].pre
((2,), ((0, 2),))
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import defusedxml.ElementTree as DET
from defusedxml import DefusedXmlException

from pnl.build import NetBuilder
from pnl.diagnostics import Diagnostic, PnlError
from pnl.ir import IMMEDIATE, Compare, Final, HostRole, Net, Predicate, Timing, TimingKind
from pnl.ir import And as PAnd
from pnl.limits import MAX_INT, MAX_LITERAL_DIGITS, in_range, too_big
from pnl.span import Span


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1] if "}" in tag else tag


def _child(el: ET.Element, name: str) -> ET.Element | None:
    for c in el:
        if _local(c.tag) == name:
            return c
    return None


def _text(el: ET.Element | None) -> str | None:
    """The ``<text>`` (ISO) or ``<value>`` (PIPE) content of a label element."""
    if el is None:
        return None
    for key in ("text", "value"):
        c = _child(el, key)
        if c is not None:
            return (c.text or "").strip()
    if el.text and el.text.strip():
        return el.text.strip()
    return None


def _pnl_tool(el: ET.Element) -> dict[str, str] | None:
    """The attributes of the last ``<toolspecific tool="pnl">`` child of ``el``, if any."""
    found = None
    for ts in el:
        if _local(ts.tag) == "toolspecific" and ts.get("tool") == "pnl":
            found = dict(ts.attrib)
    return found


@dataclass
class _Raw:
    places: dict[str, tuple[str | None, int]] = field(default_factory=dict)  # id -> name, m0
    transitions: dict[str, str | None] = field(default_factory=dict)
    extra: dict[str, dict[str, str]] = field(default_factory=dict)  # <toolspecific tool="pnl">
    arcs: list[tuple[str, str, str, int, str]] = field(default_factory=list)
    arc_extra: list[dict[str, str]] = field(default_factory=list)  # parallel to arcs
    net_extra: dict[str, str] = field(default_factory=dict)
    refs: dict[str, str] = field(default_factory=dict)  # reference node id -> referenced id
    finals: list[dict[str, int]] = field(default_factory=list)


_INT = re.compile(r"^\s*(?:[A-Za-z_][\w ]*,)?\s*(\d+)\s*$")


class _Reader:
    def __init__(self, file: str) -> None:
        self.file = file
        self.errors: list[Diagnostic] = []

    def err(self, msg: str) -> None:
        self.errors.append(Diagnostic(Span(self.file, 1, 1, 1, 2), msg))

    def number(self, text: str | None, what: str, default: int) -> int:
        if text is None or text == "":
            return default
        m = _INT.match(text)
        if not m:
            self.err(f"{what}: expected a non-negative integer, got {text[:40]!r}")
            return default
        digits = m.group(1).lstrip("0") or "0"
        if len(digits) > MAX_LITERAL_DIGITS or not in_range(int(digits)):
            self.err(too_big(digits, what))
            return default
        return int(digits)

    def arc_kind(self, arc: ET.Element) -> str:
        kind = arc.get("type")
        t = _child(arc, "type")
        if t is not None:
            kind = t.get("value") or _text(t) or kind
        at = _child(arc, "arctype")
        if at is not None:
            kind = _text(at) or kind
        for ts in arc:
            if _local(ts.tag) == "toolspecific":
                for c in ts.iter():
                    if _local(c.tag) in ("inhibitor", "inhibitorArc"):
                        kind = "inhibitor"
        kind = (kind or "normal").strip().lower()
        aliases = {
            "normal": "normal",
            "regular": "normal",
            "": "normal",
            "inhibitor": "inhibitor",
            "inhibitorarc": "inhibitor",
            "inhibit": "inhibitor",
            "read": "read",
            "test": "read",
            "reset": "reset",
            "transport": "transport",
        }
        if kind not in aliases:
            self.err(f"arc {arc.get('id')!r}: unknown arc type {kind!r}")
            return "normal"
        return aliases[kind]

    def walk(self, page: ET.Element, raw: _Raw) -> None:
        """The nodes and arcs of ``page`` and its sub-pages in document order, without
        recursion (pages may nest to any depth)."""
        stack = [iter(page)]
        while stack:
            el = next(stack[-1], None)
            if el is None:
                stack.pop()
                continue
            tag = _local(el.tag)
            if tag == "page":
                stack.append(iter(el))
            elif tag in ("place", "transition"):
                self.node(el, tag, raw)
            elif tag in ("referencePlace", "referenceTransition"):
                self.reference(el, tag, raw)
            elif tag == "arc":
                self.arc(el, raw)

    def node(self, el: ET.Element, tag: str, raw: _Raw) -> None:
        """A ``<place>`` or ``<transition>``: its name, initial marking (places) and pnl
        data into ``raw``; an error for a missing or duplicate id."""
        eid = el.get("id")
        if eid is None:
            self.err(f"a <{tag}> without an id")
            return
        extra = _pnl_tool(el)
        if extra is not None:
            raw.extra[eid] = extra
        name = _text(_child(el, "name"))
        if tag == "place":
            m0 = self.number(
                _text(_child(el, "initialMarking")), f"place {eid!r} initial marking", 0
            )
        if eid in raw.places or eid in raw.transitions:
            self.err(f"duplicate node id {eid!r}")
        if tag == "place":
            raw.places[eid] = (name, m0)
        else:
            raw.transitions[eid] = name

    def reference(self, el: ET.Element, tag: str, raw: _Raw) -> None:
        """A reference node: an alias of the node it names (resolved by :func:`_resolve`)."""
        eid, ref = el.get("id"), el.get("ref")
        if eid is None or ref is None:
            self.err(f"a <{tag}> without id or ref")
        else:
            raw.refs[eid] = ref

    def arc(self, el: ET.Element, raw: _Raw) -> None:
        """An ``<arc>``: appended to ``raw.arcs`` (its pnl data to ``raw.arc_extra``) unless
        it lacks an end or has a weight below 1 (an error; reset arcs may weigh 0)."""
        eid = el.get("id")
        src, dst = el.get("source"), el.get("target")
        if src is None or dst is None:
            self.err(f"arc {eid!r} without source or target")
            return
        kind = self.arc_kind(el)
        w = self.number(_text(_child(el, "inscription")), f"arc {eid!r} inscription", 1)
        if w < 1 and kind != "reset":
            self.err(f"arc {eid!r}: weight {w} must be >= 1")
            return
        raw.arcs.append((src, dst, kind, w, eid or f"{src}->{dst}"))
        raw.arc_extra.append(_pnl_tool(el) or {})

    def finals(self, net: ET.Element, raw: _Raw) -> None:
        fm = _child(net, "finalmarkings")
        if fm is None:
            return
        for mk in fm:
            if _local(mk.tag) != "marking":
                continue
            d: dict[str, int] = {}
            for pl in mk:
                ref = pl.get("idref")
                if ref is not None:
                    d[ref] = self.number(_text(pl), f"final marking of {ref!r}", 0)
            raw.finals.append(d)


_TIMING: list[tuple[re.Pattern[str], Callable[[tuple[str | Any, ...]], Timing]]] = [
    (re.compile(r"^delay (\d+)$"), lambda g: Timing(TimingKind.FIXED, delay=int(g[0]))),
    (
        re.compile(r"^delay (\d+) \+ exp\(([0-9.eE+-]+)\)$"),
        lambda g: Timing(TimingKind.EXPONENTIAL, delay=int(g[0]), mean=float(g[1])),
    ),
    (
        re.compile(r"^delay uniform\((\d+), (\d+)\)$"),
        lambda g: Timing(TimingKind.UNIFORM, low=int(g[0]), high=int(g[1])),
    ),
]


def _timing(text: str | None, reader: _Reader, tid: str) -> Timing:
    if text is None or text == "immediate":
        return IMMEDIATE
    for rx, make in _TIMING:
        m = rx.match(text)
        if m:
            numbers = [g for g in m.groups() if g is not None]
            if any(len(g) > MAX_LITERAL_DIGITS for g in numbers):
                reader.err(too_big(max(numbers, key=len), f"transition {tid!r}: timing number"))
                return IMMEDIATE
            try:
                timing = make(m.groups())
            except ValueError:
                break
            values = (timing.delay, timing.low, timing.high)
            mean = timing.mean if timing.kind is TimingKind.EXPONENTIAL else 1.0
            if not all(0 <= v <= MAX_INT for v in values) or not 0 < mean <= MAX_INT:
                reader.err(f"transition {tid!r}: timing {text!r} outside 0 .. {MAX_INT:,}")
                return IMMEDIATE
            return timing
    reader.err(f"transition {tid!r}: bad pnl timing {text!r}")
    return IMMEDIATE


def _drop_encoding(raw: _Raw) -> None:
    """Undo what ``pnlc export`` (pnl toolspecific version 2) added to encode the net for
    other tools: complement places and the ``pnl:never`` place with their arcs, capacity-check
    inhibitor arcs, host-move transitions (the host roles of the places bring them back)."""
    if raw.net_extra.get("version") != "2":
        return
    drop = {i for i, ex in raw.extra.items() if ex.get("role") in ("complement", "never")}
    drop |= {i for i in raw.transitions if "host-move" in raw.extra.get(i, {})}
    for i in drop:
        raw.places.pop(i, None)
        raw.transitions.pop(i, None)
    keep = [
        k
        for k, (src, dst, _, _, _) in enumerate(raw.arcs)
        if _resolve(src, raw) not in drop
        and _resolve(dst, raw) not in drop
        and (raw.arc_extra[k].get("role") != "capacity" or "inhibit" in raw.arc_extra[k])
    ]
    raw.arcs = [raw.arcs[k] for k in keep]
    raw.arc_extra = [raw.arc_extra[k] for k in keep]


def _resolve(ref: str, raw: _Raw) -> str:
    seen = set()
    while ref in raw.refs and ref not in seen:
        seen.add(ref)
        ref = raw.refs[ref]
    return ref


def _unique_names(ids: list[str], names: dict[str, str | None]) -> dict[str, str]:
    """Use the node's name when it is present and unique among all nodes, else its id."""
    count: dict[str, int] = {}
    for i in ids:
        n = names[i]
        if n:
            count[n] = count.get(n, 0) + 1
    out: dict[str, str] = {}
    used: set[str] = set()
    for i in ids:
        n = names[i]
        cand = n if n and count[n] == 1 else i
        while cand in used:
            cand = cand + "_"
        used.add(cand)
        out[i] = cand
    return out


def loads_pnml(text: str | bytes, file: str = "<pnml>") -> Net:
    """Parse PNML text.  Raises :class:`PnlError` on malformed or unsupported input."""
    return _parse(text, file)[0]


def load_pnml(path: str) -> Net:
    """Parse the PNML file at ``path``."""
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise PnlError([Diagnostic(Span(path, 0, 0, 0, 0), f"cannot read: {e.strerror}")]) from e
    return _parse(data, path)[0]


def read_pnml_ids(path: str) -> tuple[Net, dict[str, str]]:
    """Parse ``path``; also return the map from PNML node id to the name used in the Net."""
    return _parse(Path(path).read_bytes(), path)


def _parse(text: str | bytes, file: str) -> tuple[Net, dict[str, str]]:
    """The net of ``text`` and its map from PNML node id to net name; raises
    :class:`PnlError` with every problem found (XML and net-type problems stop at once)."""
    net_el = _pt_net(_xml_root(text, file), file)
    reader = _Reader(file)
    raw = _Raw()
    raw.net_extra = _pnl_tool(net_el) or {}
    reader.walk(net_el, raw)
    _drop_encoding(raw)
    reader.finals(net_el, raw)
    net_name = _text(_child(net_el, "name")) or net_el.get("id") or Path(file).stem
    ids = list(raw.places) + list(raw.transitions)
    all_names: dict[str, str | None] = {i: raw.places[i][0] for i in raw.places}
    all_names.update(raw.transitions)
    names = _unique_names(ids, all_names)
    b = NetBuilder(net_name)
    _add_places(b, raw, names, reader)
    arcs = _Arcs(raw, names, reader)
    for arc, aex in zip(raw.arcs, raw.arc_extra, strict=True):
        arcs.add(arc, aex)
    _add_transitions(b, raw, names, arcs, reader)
    _add_finals(b, raw, names, reader)
    if reader.errors:
        raise PnlError(reader.errors)
    return b.build(), {i: names[i] for i in ids}


def _fail(file: str, msg: str) -> PnlError:
    return PnlError([Diagnostic(Span(file, 1, 1, 1, 2), msg)])


def _xml_root(text: str | bytes, file: str) -> ET.Element:
    """The root element of ``text``, parsed safely; :class:`PnlError` (at the parser's line
    and column when it gives one) for unsafe or malformed XML."""
    try:
        root: ET.Element = DET.fromstring(text)
    except DefusedXmlException as e:
        raise _fail(file, f"refused unsafe XML ({type(e).__name__})") from e
    except ET.ParseError as e:
        line, col = e.position
        raise PnlError(
            [Diagnostic(Span(file, line, col + 1, line, col + 2), f"malformed XML: {e}")]
        ) from e
    except (LookupError, ValueError) as e:  # an unknown encoding= in the XML declaration
        raise _fail(file, f"malformed XML: {' '.join(str(e).split())}") from e
    return root


def _pt_net(root: ET.Element, file: str) -> ET.Element:
    """The first ``<net>`` of a ``<pnml>`` root; :class:`PnlError` unless it is a P/T net."""
    if _local(root.tag) != "pnml":
        raise _fail(file, "not PNML: the root is not <pnml>")
    nets = [c for c in root if _local(c.tag) == "net"]
    if not nets:
        raise _fail(file, "no <net> element")
    ntype = (nets[0].get("type") or "").lower()
    if any(k in ntype for k in ("symmetricnet", "highlevel", "hlpn", "coloured", "colored")):
        raise _fail(file, f"unsupported net type {ntype!r} (P/T only)")
    return nets[0]


def _add_places(b: NetBuilder, raw: _Raw, names: dict[str, str], reader: _Reader) -> None:
    """The places of ``raw`` with their pnl capacity and host role (errors to ``reader``)."""
    for pid, (_, m0) in raw.places.items():
        ex = raw.extra.get(pid, {})
        cap = reader.number(ex.get("capacity"), f"place {pid!r} capacity", -1)
        if cap == 0:  # as in .pnl: a capacity is at least 1
            reader.err(f"place {pid!r}: pnl capacity 0 (a capacity must be at least 1)")
        host = {"in": HostRole.INPUT, "out": HostRole.OUTPUT}.get(ex.get("host", ""))
        try:
            b.place(names[pid], m0, None if cap < 0 else cap, host or HostRole.NONE)
        except ValueError as err:
            reader.err(f"place {pid!r}: {err}")


class _Arcs:
    """The arcs of each transition of ``raw`` (by PNML id) as ``{place name: weight}`` for
    :meth:`NetBuilder.transition`: parallel input and output arcs add up, read arcs keep the
    largest weight, inhibitor arcs the smallest."""

    def __init__(self, raw: _Raw, names: dict[str, str], reader: _Reader) -> None:
        self.raw, self.names, self.reader = raw, names, reader
        self.pre: dict[str, dict[str, int]] = {t: {} for t in raw.transitions}
        self.post: dict[str, dict[str, int]] = {t: {} for t in raw.transitions}
        self.inh: dict[str, dict[str, int]] = {t: {} for t in raw.transitions}
        self.read: dict[str, dict[str, int]] = {t: {} for t in raw.transitions}

    def add(self, arc: tuple[str, str, str, int, str], aex: dict[str, str]) -> None:
        """One arc of ``raw`` with its pnl data ``aex``; an error for an arc pnl cannot
        represent (reset, transport, a non-normal output arc, not place-to-transition)."""
        raw = self.raw
        src0, dst0, kind, w, aid = arc
        src, dst = _resolve(src0, raw), _resolve(dst0, raw)
        if kind == "normal" and "post" in aex and src in raw.places and dst in raw.transitions:
            self.read_pair(self.names[src], dst, aid, aex)
            return
        if kind == "inhibitor" and aex.get("role") == "capacity":  # the net's own arc
            w = self.reader.number(aex.get("inhibit"), f"arc {aid!r} pnl inhibit", w)
        if kind == "normal" and "post" in aex and src in raw.transitions:
            return  # the output half of a read-arc pair: its tokens are in the input half
        if kind in ("reset", "transport"):
            self.reader.err(f"arc {aid!r}: {kind} arcs are not supported")
        elif src in raw.places and dst in raw.transitions:
            self.input(self.names[src], dst, kind, w)
        elif src in raw.transitions and dst in raw.places:
            if kind != "normal":
                self.reader.err(f"arc {aid!r}: a {kind} arc must go from a place to a transition")
                return
            post = self.post[src]
            pl = self.names[dst]
            post[pl] = post.get(pl, 0) + w
        else:
            self.reader.err(f"arc {aid!r} must join a place and a transition ({src0} -> {dst0})")

    def read_pair(self, pl: str, tr: str, aid: str, aex: dict[str, str]) -> None:
        """The input half of a read-arc pair ``pnlc export`` wrote: the pnl input, read and
        output weights it records."""
        c = self.reader.number(aex.get("pre"), f"arc {aid!r} pnl pre", 0)
        r = self.reader.number(aex.get("read"), f"arc {aid!r} pnl read", 0)
        v = self.reader.number(aex.get("post"), f"arc {aid!r} pnl post", 0)
        pre, read, post = self.pre[tr], self.read[tr], self.post[tr]
        if c:
            pre[pl] = pre.get(pl, 0) + c
        if r:
            read[pl] = max(read.get(pl, 0), r)
        if v:
            post[pl] = post.get(pl, 0) + v

    def input(self, pl: str, tr: str, kind: str, w: int) -> None:
        """A place-to-transition arc of ``kind`` normal, inhibitor or read."""
        if kind == "normal":
            pre = self.pre[tr]
            pre[pl] = pre.get(pl, 0) + w
        elif kind == "inhibitor":
            inh = self.inh[tr]
            inh[pl] = min(inh.get(pl, w), w)
        else:
            read = self.read[tr]
            read[pl] = max(read.get(pl, 0), w)


def _priority(text: str, reader: _Reader, tid: str) -> int:
    """A pnl priority (0 and an error unless a 32-bit-range integer of at most 10 digits)."""
    if not re.fullmatch(r"-?\d{1,10}", text) or not in_range(int(text)):
        reader.err(f"transition {tid!r}: bad pnl priority {text!r}")
        return 0
    return int(text)


def _add_transitions(
    b: NetBuilder, raw: _Raw, names: dict[str, str], arcs: _Arcs, reader: _Reader
) -> None:
    """The transitions of ``raw`` with their arcs and pnl timing and priority (errors to
    ``reader``, among them arc weights out of range)."""
    for tid in raw.transitions:
        ex = raw.extra.get(tid, {})
        timing = _timing(ex.get("timing"), reader, tid)
        prio = _priority(ex.get("priority", "0"), reader, tid)
        for role, weights in (("input", arcs.pre[tid]), ("output", arcs.post[tid])):
            heavy = [pl for pl, w in weights.items() if not in_range(w)]
            if heavy:
                reader.err(too_big(weights[heavy[0]], f"transition {tid!r}: {role} weight"))
        try:
            b.transition(
                names[tid],
                arcs.pre[tid],
                arcs.post[tid],
                arcs.inh[tid],
                arcs.read[tid],
                timing=timing,
                priority=prio,
            )
        except (ValueError, KeyError) as err:  # reported with the reader's other errors
            reader.err(f"transition {tid!r}: {err}")


def _add_finals(b: NetBuilder, raw: _Raw, names: dict[str, str], reader: _Reader) -> None:
    """Each final marking of ``raw`` as the property ``final<k>``: every place at its
    value (0 when not listed); an error for a marking naming an unknown place."""
    pix = {names[p]: i for i, p in enumerate(raw.places)}
    for k, fmk in enumerate(raw.finals):
        bad = [r for r in fmk if r not in raw.places]
        if bad:
            reader.err(f"final marking refers to unknown place(s) {', '.join(bad)}")
            continue
        terms: list[Predicate] = [
            Compare(((pix[names[pid]], 1),), "==", fmk.get(pid, 0)) for pid in raw.places
        ]
        pred: Predicate = PAnd(tuple(terms)) if len(terms) != 1 else terms[0]
        b.finals.append(Final(f"final{k}", pred, Span(reader.file, 1, 1, 1, 2)))
