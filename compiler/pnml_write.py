"""Write a :class:`~pnl.ir.Net` as PNML (ISO/IEC 15909-2 P/T net, one page).

Places carry their name and initial marking, arcs their weight as ``<inscription>``.
Inhibitor arcs are written the way TAPAAL writes them (``type="inhibitor"``), read arcs with
``type="read"`` (understood by :mod:`pnl.compiler.pnml_read`; other tools may not know it).
What P/T PNML cannot express — capacities, host connections, timing, priorities, guards,
actions, properties, final markings — is listed in the returned notes and kept in a
``<toolspecific tool="pnl">`` element so that ``pnlc import`` restores capacities, host roles,
timing and priorities (guards and actions are kept for reference only).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1, capacity=2)
>>> _ = b.transition("T", pre={"A": 1})
>>> text, notes = write_pnml(b.build())
>>> notes
['capacity of 1 place(s) (kept in <toolspecific tool="pnl">)']
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from pnl.ir import HostRole, Net

PNML_NS = "http://www.pnml.org/version-2009/grammar/pnml"
PTNET = "http://www.pnml.org/version-2009/grammar/ptnet"


def _label(parent: ET.Element, tag: str, text: str) -> None:
    el = ET.SubElement(parent, tag)
    ET.SubElement(el, "text").text = text


def write_pnml(net: Net) -> tuple[str, list[str]]:
    """The PNML text of ``net`` and the notes on what P/T PNML could not express."""
    root = ET.Element("pnml", xmlns=PNML_NS)
    n_el = ET.SubElement(root, "net", id=net.name or "net", type=PTNET)
    _label(n_el, "name", net.name)
    page = ET.SubElement(n_el, "page", id="page0")
    pid = [f"p{p.index}" for p in net.places]
    tid = [f"t{t.index}" for t in net.transitions]
    counts = {"capacity": 0, "host": 0, "timing": 0, "priority": 0, "guard": 0, "action": 0}
    for p in net.places:
        el = ET.SubElement(page, "place", id=pid[p.index])
        _label(el, "name", p.name)
        if p.initial:
            _label(el, "initialMarking", str(p.initial))
        attrs: dict[str, str] = {}
        if p.capacity is not None:
            attrs["capacity"] = str(p.capacity)
            counts["capacity"] += 1
        if p.host is not HostRole.NONE:
            attrs["host"] = p.host.value
            counts["host"] += 1
        if attrs:
            ET.SubElement(el, "toolspecific", attrib={"tool": "pnl", "version": "1", **attrs})
    for t in net.transitions:
        el = ET.SubElement(page, "transition", id=tid[t.index])
        _label(el, "name", t.name)
        attrs = {}
        if not t.timing.is_immediate:
            attrs["timing"] = str(t.timing)
            counts["timing"] += 1
        if t.priority:
            attrs["priority"] = str(t.priority)
            counts["priority"] += 1
        if t.guard is not None:
            attrs["guard"] = str(t.guard)
            counts["guard"] += 1
        if t.action is not None:
            attrs["action"] = str(t.action)
            counts["action"] += 1
        if attrs:
            ET.SubElement(el, "toolspecific", attrib={"tool": "pnl", "version": "1", **attrs})
    k = 0
    for t in net.transitions:
        for arcs, kind, outgoing in (
            (t.pre, "normal", False),
            (t.post, "normal", True),
            (t.inhibit, "inhibitor", False),
            (t.read, "read", False),
        ):
            for q, w in arcs:
                src, dst = (tid[t.index], pid[q]) if outgoing else (pid[q], tid[t.index])
                attrs = {"id": f"a{k}", "source": src, "target": dst}
                if kind != "normal":
                    attrs["type"] = kind
                el = ET.SubElement(page, "arc", attrib=attrs)
                k += 1
                if w != 1:
                    _label(el, "inscription", str(w))
    notes: list[str] = []
    what = {
        "capacity": "capacity of {} place(s)",
        "host": "host connection of {} place(s)",
        "timing": "timing of {} transition(s)",
        "priority": "priority of {} transition(s)",
        "guard": "host guard of {} transition(s)",
        "action": "host action of {} transition(s)",
    }
    for key, fmt in what.items():
        if counts[key]:
            kept = "for reference only" if key in ("guard", "action") else "kept in"
            notes.append(
                fmt.format(counts[key])
                + f' ({kept} <toolspecific tool="pnl">)'.replace("only <", "only, in <")
            )
    if any(t.read for t in net.transitions):
        notes.append('read arcs written as type="read" (not standard P/T PNML)')
    if net.properties:
        notes.append(f"{len(net.properties)} propert(y/ies) not written")
    if net.finals:
        notes.append(f"{len(net.finals)} final marking(s) not written")
    ET.indent(root)
    text = '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode")
    return text + "\n", notes
