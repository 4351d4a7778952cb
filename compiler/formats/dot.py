"""DOT diagrams of a Net in the paper's notation.

* places: circles with their initial tokens (dots up to four, else a number)
* immediate transitions: black bars; timed transitions: rectangles with their timing
* inhibitor arcs end in a circle (``odot``); read arcs are undirected dashed lines
* weights > 1 label their arcs
* host input places receive a hollow arrow from outside, host output places send one
* subnet instances become nested clusters (``flat=True`` draws one level)

:func:`to_dot` returns DOT text (deterministic: golden-testable);
:func:`render` writes ``.dot`` text or, for ``.svg``/``.png``/``.pdf``, runs graphviz's
``dot`` binary.

>>> import pnl
>>> text = to_dot(pnl.loads("net N { place A = 1; transition T: A -> A; }", "m.pnl"))
>>> "shape=circle" in text and "T" in text
True
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import graphviz

from pnl.fileio import write_bytes_atomic, write_text_atomic
from pnl.ir import HostRole, Net, Place, Transition

RENDER_FORMATS = ("svg", "png", "pdf")


def _node_id(kind: str, index: int) -> str:
    return f"{kind}{index}"


def _tokens(n: int) -> str:
    if n == 0:
        return ""
    if n <= 4:
        return "●" * n if n <= 2 else "●●\n" + "●" * (n - 2)
    return str(n)


def _place_node(g: graphviz.Digraph, p: Place, label_path: bool, tokens: bool) -> None:
    name = p.name if label_path else p.local
    extra = f"\ncap {p.capacity}" if p.capacity is not None else ""
    g.node(
        _node_id("p", p.index),
        label=_tokens(p.initial) if tokens else "",
        xlabel=name + extra,
        shape="circle",
        width="0.45",
        fixedsize="true",
        fontsize="11",
        tooltip=f"{p.name} ({p.origin})",
    )
    if p.host is HostRole.INPUT:
        hid = f"hin{p.index}"
        g.node(hid, label="", shape="none", width="0", height="0")
        g.edge(hid, _node_id("p", p.index), arrowhead="empty", penwidth="2.5", arrowsize="1.4")
    elif p.host is HostRole.OUTPUT:
        hid = f"hout{p.index}"
        g.node(hid, label="", shape="none", width="0", height="0")
        g.edge(_node_id("p", p.index), hid, arrowhead="empty", penwidth="2.5", arrowsize="1.4")


def _transition_node(g: graphviz.Digraph, t: Transition, label_path: bool) -> None:
    name = t.name if label_path else t.local
    notes = []
    if t.guard is not None:
        notes.append(f"[{t.guard}]")
    if t.action is not None:
        notes.append(f"/ {t.action}")
    if t.priority:
        notes.append(f"prio {t.priority}")
    tooltip = f"{t.name} ({t.origin})"
    if t.timing.is_immediate:
        g.node(
            _node_id("t", t.index),
            label="",
            xlabel="\n".join([name, *notes]),
            shape="box",
            style="filled",
            fillcolor="black",
            width="0.5",
            height="0.07",
            fixedsize="true",
            fontsize="10",
            tooltip=tooltip,
        )
    else:
        timing = str(t.timing).removeprefix("delay ")
        g.node(
            _node_id("t", t.index),
            label="\n".join([name, timing, *notes]),
            shape="box",
            fontsize="10",
            tooltip=tooltip,
        )


def _arc_edges(g: graphviz.Digraph, t: Transition) -> None:
    tid = _node_id("t", t.index)
    for p, w in t.pre:
        g.edge(_node_id("p", p), tid, label=str(w) if w > 1 else "")
    for p, w in t.post:
        g.edge(tid, _node_id("p", p), label=str(w) if w > 1 else "")
    for p, w in t.inhibit:
        g.edge(_node_id("p", p), tid, arrowhead="odot", label=str(w) if w > 1 else "")
    for p, w in t.read:
        g.edge(_node_id("p", p), tid, dir="none", style="dashed", label=str(w) if w > 1 else "")


def to_dot(net: Net, flat: bool = False, tokens: bool = True) -> str:
    """DOT source for ``net``; ``flat`` draws no clusters and labels nodes by qualified name.

    ``tokens=False`` leaves the places empty (for pages that draw the marking themselves).
    Node names are ``p<index>`` / ``t<index>``, cluster names ``cluster_<path joined by __>``.
    """
    g = graphviz.Digraph(
        net.name,
        graph_attr={
            "rankdir": "TB",
            "fontname": "Helvetica",
            "label": net.name,
            "labelloc": "t",
            "forcelabels": "true",
        },
    )
    g.attr("node", fontname="Helvetica")
    g.attr("edge", fontname="Helvetica", fontsize="10")
    by_path: dict[tuple[str, ...], list[Place | Transition]] = {}
    items: list[Place | Transition] = [*net.places, *net.transitions]
    for item in items:
        by_path.setdefault(() if flat else item.path, []).append(item)
    subnet_of = {inst.path: inst.subnet for inst in net.instances}

    def emit(graph: graphviz.Digraph, path: tuple[str, ...]) -> None:
        for item in by_path.get(path, []):
            if isinstance(item, Place):
                _place_node(graph, item, flat, tokens)
            else:
                _transition_node(graph, item, flat)
        children = sorted(
            {p[: len(path) + 1] for p in by_path if len(p) > len(path) and p[: len(path)] == path}
        )
        for child in children:
            cluster = graphviz.Digraph(name="cluster_" + "__".join(child))
            cluster.attr(
                label=f"{child[-1]}: {subnet_of.get(child, '')}",
                style="rounded",
                color="gray40",
                fontname="Helvetica",
            )
            emit(cluster, child)
            graph.subgraph(cluster)

    emit(g, ())
    for t in net.transitions:
        _arc_edges(g, t)
    source: str = g.source
    return source


def render(net: Net, output: str | Path, flat: bool = False) -> None:
    """Write the diagram to ``output``: ``.dot``/``.gv`` as text, else rendered by ``dot``."""
    out = Path(output)
    source = to_dot(net, flat)
    fmt = out.suffix.lstrip(".").lower()
    if fmt in ("dot", "gv", ""):
        write_text_atomic(out, source)
        return
    if fmt not in RENDER_FORMATS:
        raise ValueError(f"unknown output format '.{fmt}' (use .dot, .svg, .png or .pdf)")
    write_bytes_atomic(out, run_dot(source, fmt))


def run_dot(source: str, fmt: str) -> bytes:
    """Lay out DOT ``source`` with graphviz's ``dot`` into ``fmt`` (``svg``, ``png``, ``pdf``).

    Raises :class:`RuntimeError` when ``dot`` is missing or fails.
    """
    exe = shutil.which("dot")
    if exe is None:
        raise RuntimeError("graphviz's 'dot' program is not installed (needed for ." + fmt + ")")
    proc = subprocess.run(
        [exe, f"-T{fmt}"], input=source.encode(), capture_output=True, check=False
    )
    if proc.returncode != 0:
        raise RuntimeError("dot failed: " + proc.stderr.decode(errors="replace").strip())
    return proc.stdout
