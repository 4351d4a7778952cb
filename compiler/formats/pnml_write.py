"""Write a :class:`~pnl.ir.Net` as PNML (ISO/IEC 15909-2 P/T net, one page) that other tools
read as the net pnl verifies.

What is written is the net the verifier explores
(:func:`pnl.compiler.analysis.abstraction.abstract`):
with ``timed_abstraction=False`` the untimed net of ``pnlc verify --untimed`` (every transition
atomic, host moves ``host:fill:P`` / ``host:drain:P`` as transitions), with ``True`` the
abstraction of ``pnlc verify`` (timed transitions split into ``T:start`` / ``T:finish``).  Read
arcs and capacities are encoded structurally (:mod:`pnl.compiler.formats.pnml_encode`), so a reader
that knows only ordinary and inhibitor arcs and ignores ``<toolspecific>`` explores the same
markings (on the model's places), edges and deadlocks.

Inhibitor arcs are written in one of the :data:`DIALECTS`.  ``<toolspecific tool="pnl"
version="2">`` elements keep what pnl needs to read the file back
(:mod:`pnl.compiler.formats.pnml_read`):
capacities and host roles of places, timing and priorities of transitions (guards and actions
for reference only), which places, transitions and arcs are encoding artefacts, and the pnl arcs
a read-arc pair stands for.  What a reader of the dialect will not see is returned as a list of
:class:`Loss`, one per element and feature.

>>> from pnl.build import NetBuilder
>>> from pnl.ir import Timing, TimingKind
>>> b = NetBuilder("n"); _ = b.place("A", 1, capacity=2)
>>> _ = b.transition("T", pre={"A": 1}, timing=Timing(TimingKind.FIXED, delay=3))
>>> text, losses = write_pnml(b.build())
>>> [str(x) for x in losses]
['transition T: timing delay 3 (not seen: it fires atomically)']
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

from pnl.compiler.analysis.abstraction import StepKind, abstract
from pnl.compiler.formats.pnml_encode import PlainArc, PlainPlace, encode
from pnl.ir import HostRole, Net, Place, Transition

PNML_NS = "http://www.pnml.org/version-2009/grammar/pnml"
PTNET = "http://www.pnml.org/version-2009/grammar/ptnet"
PNL_VERSION = "2"

#: inhibitor-arc dialects: name -> (tools that read it, how the arc is marked)
DIALECTS: dict[str, str] = {
    "tapaal": 'TAPAAL / verifypn: type="inhibitor" (the most common form)',
    "pipe": 'PIPE: <type value="inhibitor"/>, values written Default,N',
    "pm4py": "pm4py / ProM: <arctype><text>inhibitor</text></arctype> (read as a zero test)",
    "snakes": "SNAKES: <type>inhibitor</type>",
}
DEFAULT_DIALECT = "tapaal"


@dataclass(frozen=True)
class Loss:
    """One thing a reader of the exported file will not see."""

    element: str  # "transition T", "place P", "arc P -> T", "net N"
    kind: str  # timing, priority, guard, action, host, inhibitor weight, property, final
    value: str
    reader_sees: str
    kept: bool  # restored by ``pnlc import`` from <toolspecific tool="pnl">

    def __str__(self) -> str:
        return f"{self.element}: {self.kind} {self.value} (not seen: {self.reader_sees})"

    def to_json(self) -> dict[str, Any]:
        return {
            "element": self.element,
            "kind": self.kind,
            "value": self.value,
            "reader_sees": self.reader_sees,
            "kept_for_pnlc_import": self.kept,
        }


class _Writer:
    def __init__(self, dialect: str) -> None:
        if dialect not in DIALECTS:
            raise ValueError(f"unknown PNML dialect {dialect!r} (one of {', '.join(DIALECTS)})")
        self.dialect = dialect

    def label(self, parent: ET.Element, tag: str, text: str, number: bool = False) -> None:
        el = ET.SubElement(parent, tag)
        if self.dialect == "pipe":
            ET.SubElement(el, "value").text = f"Default,{text}" if number else text
        else:
            ET.SubElement(el, "text").text = text

    def arc_type(self, el: ET.Element, inhibitor: bool) -> None:
        kind = "inhibitor" if inhibitor else "normal"
        if self.dialect == "tapaal":
            el.set("type", kind)
        elif self.dialect == "pipe":
            ET.SubElement(el, "type", value=kind)
        elif inhibitor and self.dialect == "pm4py":
            ET.SubElement(ET.SubElement(el, "arctype"), "text").text = "inhibitor"
        elif inhibitor:
            ET.SubElement(el, "type").text = "inhibitor"


def _tool(parent: ET.Element, **attrs: str) -> None:
    ET.SubElement(parent, "toolspecific", attrib={"tool": "pnl", "version": PNL_VERSION, **attrs})


def write_pnml(
    net: Net, dialect: str = DEFAULT_DIALECT, timed_abstraction: bool = False
) -> tuple[str, list[Loss]]:
    """The PNML text of ``net`` and what a reader of ``dialect`` will not see."""
    w = _Writer(dialect)
    a = abstract(net, untimed=not timed_abstraction)
    e = encode(a.net, a.uncapped)
    losses: list[Loss] = []
    root = ET.Element("pnml", xmlns=PNML_NS)
    n_el = ET.SubElement(root, "net", id="net", type=PTNET)
    w.label(n_el, "name", net.name)
    semantics = "timed-abstraction" if timed_abstraction else "untimed"
    _tool(n_el, semantics=semantics)
    page = ET.SubElement(n_el, "page", id="page0")
    pid = [f"p{i}" for i in range(len(e.places))]
    tid = [f"t{t.index}" for t in a.net.transitions]
    for i, pp in enumerate(e.places):
        _write_place(w, page, pid, i, pp, a.net.places[i] if pp.role == "place" else None, net)
    for t in a.net.transitions:
        el = ET.SubElement(page, "transition", id=tid[t.index])
        w.label(el, "name", t.name)
        kind = a.kinds[t.index]
        attrs: dict[str, str] = {}
        if kind in (StepKind.FILL, StepKind.DRAIN):
            attrs["host-move"] = kind.value
        else:
            if kind is not StepKind.FIRE:
                attrs["step"] = kind.value
            if kind is not StepKind.FINISH:
                attrs.update(_source_attrs(net.transitions[a.source[t.index]], kind, losses))
        if attrs:
            _tool(el, **attrs)
    losses += _host_losses(net)
    for k, arc in enumerate(e.arcs):
        _write_arc(w, page, arc, k, pid, tid)
        if arc.kind == "inhibitor" and arc.weight > 1 and dialect == "pm4py":
            losses.append(
                Loss(
                    f"arc {e.places[arc.place].name} -o {a.net.transitions[arc.transition].name}",
                    "inhibitor weight",
                    str(arc.weight),
                    "pm4py disables the transition as soon as the place is not empty",
                    True,
                )
            )
    elsewhere = "not in PNML; --properties writes it as an MCC property file"
    for prop in net.properties:
        losses.append(Loss(f"property {prop.name}", "property", prop.kind.value, elsewhere, False))
    for f in net.finals:
        losses.append(Loss(f"final {f.name}", "final marking", "", elsewhere, False))
    ET.indent(root)
    text = '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode")
    return text + "\n", losses


def _write_place(
    w: _Writer,
    page: ET.Element,
    pid: list[str],
    i: int,
    pp: PlainPlace,
    p: Place | None,
    net: Net,
) -> None:
    """Place ``i`` of the encoded net; ``p`` is the abstraction's place it is (``None`` for
    an encoding artefact: a complement or ``pnl:never``); ``net`` is the model's net."""
    el = ET.SubElement(page, "place", id=pid[i])
    w.label(el, "name", pp.name)
    if pp.initial or w.dialect == "pipe":
        w.label(el, "initialMarking", str(pp.initial), number=True)
    if pp.role == "complement":
        assert pp.of is not None
        _tool(el, role="complement", of=pid[pp.of])
        return
    if pp.role == "never":
        _tool(el, role="never")
        return
    assert p is not None
    attrs: dict[str, str] = {}
    if p.capacity is not None:
        attrs["capacity"] = str(p.capacity)
    if p.host is not HostRole.NONE:
        attrs["host"] = p.host.value
    if i >= len(net.places):
        attrs["role"] = "abstraction"
    if attrs:
        _tool(el, **attrs)


def _source_attrs(mt: Transition, kind: StepKind, losses: list[Loss]) -> dict[str, str]:
    """The pnl attributes of the step ``kind`` (a firing or the start of a timed firing) of
    the model's transition ``mt``: its timing (of a firing), priority, guard and action;
    appends to ``losses`` what a reader of the file will not see of them."""
    elt = f"transition {mt.name}"
    attrs: dict[str, str] = {}
    timing = str(mt.timing)
    if not mt.timing.is_immediate and kind is StepKind.FIRE:
        attrs["timing"] = timing
        losses.append(Loss(elt, "timing", timing, "it fires atomically", True))
    elif not mt.timing.is_immediate:
        split = f"split into {mt.name}:start and {mt.name}:finish, with no duration"
        losses.append(Loss(elt, "timing", timing, split, False))
    if mt.priority:
        attrs["priority"] = str(mt.priority)
        losses.append(
            Loss(elt, "priority", str(mt.priority), "every enabled transition may fire", True)
        )
    if mt.guard is not None:
        attrs["guard"] = str(mt.guard)
        losses.append(
            Loss(elt, "guard", str(mt.guard), "it may fire whenever it is enabled", False)
        )
    if mt.action is not None:
        attrs["action"] = str(mt.action)
        losses.append(
            Loss(elt, "action", str(mt.action), "firing has no effect on the host", False)
        )
    return attrs


def _host_losses(net: Net) -> list[Loss]:
    """One loss per host place of ``net``: a reader sees its host as a transition that
    fills or drains it at any time."""
    losses: list[Loss] = []
    for p in net.places:
        if p.host is HostRole.INPUT:
            what, move, verb = "input", "fill", "adding a token"
        elif p.host is HostRole.OUTPUT:
            what, move, verb = "output", "drain", "taking a token"
        else:
            continue
        seen = f"the host is the transition host:{move}:{p.name}, {verb} at any time"
        losses.append(Loss(f"place {p.name}", "host", what, seen, True))
    return losses


def _write_arc(
    w: _Writer, page: ET.Element, arc: PlainArc, k: int, pid: list[str], tid: list[str]
) -> None:
    p, t = pid[arc.place], tid[arc.transition]
    src, dst = (t, p) if arc.kind == "output" else (p, t)
    el = ET.SubElement(page, "arc", id=f"a{k}", source=src, target=dst)
    w.arc_type(el, arc.kind == "inhibitor")
    if arc.weight != 1 or w.dialect == "pipe":
        w.label(el, "inscription", str(arc.weight), number=True)
    attrs = {key: str(v) for key, v in (arc.pnl or {}).items()}
    if arc.role != "arc":
        attrs["role"] = arc.role
    if attrs:
        _tool(el, **attrs)
